#!/usr/bin/python3
"""rostest: the board's estimate on board/* against the virtual board's truth.

The virtual board streams its truth as cooked fields (~cooked_rate_hz 30) through the
ground phase, the take-off run and the climbing turn, and answers R3. Each board/*
message is compared with the truth of the nearest stamp: attitude, position and velocity
(ENU: the board sends X north, Y east), the fix (altitude above the ellipsoid through the
GGA's geoid separation) and the barometric altitude (MSL); stamps are those of
imu/data_raw; covariance from the HDOP the board sends.
"""
import bisect
import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PointStamped, QuaternionStamped, TwistWithCovarianceStamped, Vector3Stamped
from imu_stack_msgs.srv import SendFrame
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, NavSatFix

GEOID_SEPARATION_M = 31.5  # the virtual board's, in the .test
RUN_S = 30.0


def rotate(q, v):
    """v turned by the unit quaternion q (w, x, y, z)."""
    w, x, y, z = q
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz, v[2] + w * tz + x * ty - y * tx)


def angle_deg(a, b):
    dot = abs(sum(x * y for x, y in zip(a, b)))
    return math.degrees(2 * math.acos(min(1.0, dot)))


def median(v):
    v = sorted(v)
    return v[len(v) // 2]


class BoardTruth(unittest.TestCase):
    def test_board_estimate_is_the_truth(self):
        rospy.init_node("driver_board_truth_test")
        lock = threading.Lock()
        got = {k: [] for k in ("attitude", "euler", "euler_raw", "altitude", "fix", "position", "velocity",
                               "raw", "truth", "truth_fix")}

        def keep(name):
            def cb(m):
                with lock:
                    got[name].append(m)
            return cb

        topics = [("board/attitude", QuaternionStamped, "attitude"), ("board/euler", Vector3Stamped, "euler"),
                  ("board/euler_raw", Vector3Stamped, "euler_raw"), ("board/altitude", PointStamped, "altitude"),
                  ("board/fix", NavSatFix, "fix"), ("board/position", PointStamped, "position"),
                  ("board/velocity", TwistWithCovarianceStamped, "velocity"), ("imu/data_raw", Imu, "raw"),
                  ("virtual_board/truth", Odometry, "truth"), ("virtual_board/truth_fix", NavSatFix, "truth_fix")]
        subs = [rospy.Subscriber(t, c, keep(n), queue_size=20000) for t, c, n in topics]
        end = time.time() + 60
        while time.time() < end and not got["truth"]:
            time.sleep(0.1)
        self.assertTrue(got["truth"], "the virtual board publishes no truth")
        t0 = time.time()
        time.sleep(RUN_S * 2 / 3)
        rospy.wait_for_service("imu_board_driver/send_frame", 5)
        res = rospy.ServiceProxy("imu_board_driver/send_frame", SendFrame)("R3")
        self.assertTrue(res.success, res.message)
        time.sleep(max(0.0, RUN_S - (time.time() - t0)))
        for s in subs:
            s.unregister()
        with lock:
            got = {k: list(v) for k, v in got.items()}

        truth = sorted(got["truth"], key=lambda m: m.header.stamp.to_sec())
        truth_t = [m.header.stamp.to_sec() for m in truth]

        def truth_at(stamp):
            t = stamp.to_sec()
            i = bisect.bisect_left(truth_t, t)
            best = min((j for j in (i - 1, i) if 0 <= j < len(truth)), key=lambda j: abs(truth_t[j] - t))
            return truth[best] if abs(truth_t[best] - t) < 0.02 else None

        # Streamed estimates carry their raw sample's stamp; the R3 answer has the board
        # clock of its tick too, made a hair later than the streamed frame of that tick.
        # (Within the span this test received imu/data_raw: subscriptions connect one by one.)
        raw_stamps = set(m.header.stamp for m in got["raw"])
        r3_stamps = set(m.header.stamp for m in got["euler_raw"])
        first, last = min(raw_stamps) + rospy.Duration(0.5), max(raw_stamps) - rospy.Duration(0.5)
        for name in ("attitude", "altitude", "fix", "position", "velocity"):
            self.assertGreater(len(got[name]), 150 if name != "fix" else 100, name)
            inside = [m.header.stamp for m in got[name]
                      if first <= m.header.stamp <= last and m.header.stamp not in r3_stamps]
            self.assertGreater(len(inside), 100, name)
            strays = [s.to_sec() for s in inside if s not in raw_stamps]
            self.assertEqual(strays, [], "%s not stamped like imu/data_raw" % name)

        # Attitude: the true quaternion (6 decimals), up to the truth's stamp offset.
        errors = []
        for m in got["attitude"]:
            tr = truth_at(m.header.stamp)
            if tr is None:
                continue
            q, t = m.quaternion, tr.pose.pose.orientation
            errors.append(angle_deg((q.w, q.x, q.y, q.z), (t.w, t.x, t.y, t.z)))
            self.assertEqual(m.header.frame_id, "imu_link")
        self.assertGreater(len(errors), 100)
        rospy.loginfo("board/attitude vs truth: median %.3f, max %.3f deg (%d)", median(errors), max(errors), len(errors))
        self.assertLess(median(errors), 0.2)
        self.assertLess(max(errors), 2.0)

        # Inertial position and velocity, ENU (the truth's twist is in base_link).
        pos_err, vel_err, speeds = [], [], []
        for m in got["position"]:
            tr = truth_at(m.header.stamp)
            if tr is not None:
                p = tr.pose.pose.position
                pos_err.append(math.dist((m.point.x, m.point.y, m.point.z), (p.x, p.y, p.z)))
            self.assertEqual(m.header.frame_id, "board_world")
        for m in got["velocity"]:
            tr = truth_at(m.header.stamp)
            if tr is None:
                continue
            o = tr.pose.pose.orientation
            v = tr.twist.twist.linear
            enu = rotate((o.w, o.x, o.y, o.z), (v.x, v.y, v.z))
            lin = m.twist.twist.linear
            vel_err.append(math.dist((lin.x, lin.y, lin.z), enu))
            speeds.append(math.hypot(enu[0], enu[1]))
            self.assertEqual(m.header.frame_id, "board_world")
            self.assertEqual(list(m.twist.covariance), [0.0] * 36)
        rospy.loginfo("board/position vs truth: median %.3f m; board/velocity: median %.3f, max %.3f m/s at up to "
                      "%.1f m/s", median(pos_err), median(vel_err), max(vel_err), max(speeds))
        self.assertGreater(max(speeds), 5.0, "the flight did not start: nothing tells east from north")
        self.assertLess(median(pos_err), 0.3)
        self.assertLess(median(vel_err), 0.1)
        self.assertLess(max(vel_err), 1.0)

        # Fix: the truth's position; above the ellipsoid through the GGA's separation.
        fixes = sorted(got["truth_fix"], key=lambda m: m.header.stamp.to_sec())
        fix_t = [m.header.stamp.to_sec() for m in fixes]
        horizontal, vertical = [], []
        for m in got["fix"]:
            t = m.header.stamp.to_sec()
            i = min(range(max(0, bisect.bisect_left(fix_t, t) - 1), min(len(fixes), bisect.bisect_left(fix_t, t) + 1)),
                    key=lambda j: abs(fix_t[j] - t))
            if abs(fix_t[i] - t) > 0.02:
                continue
            f = fixes[i]
            k = math.radians(1.0) * 6371000.0
            horizontal.append(math.hypot((m.latitude - f.latitude) * k,
                                         (m.longitude - f.longitude) * k * math.cos(math.radians(f.latitude))))
            vertical.append(abs(m.altitude - f.altitude))
            self.assertEqual(m.header.frame_id, "gps")
            self.assertEqual(m.position_covariance_type, NavSatFix.COVARIANCE_TYPE_APPROXIMATED)
            # HDOP 1.0..1.8 (the virtual board's) with UERE 4 m
            self.assertTrue(8.0 - 0.2 <= m.position_covariance[0] <= 25.92 + 0.3, m.position_covariance[0])
            self.assertAlmostEqual(m.position_covariance[8], 8 * m.position_covariance[0])
        self.assertGreater(len(horizontal), 50)
        rospy.loginfo("board/fix vs truth: median %.3f m horizontal, %.3f m vertical", median(horizontal), median(vertical))
        self.assertLess(median(horizontal), 0.3)
        self.assertLess(median(vertical), 0.1)

        # Barometric altitude: the truth's MSL altitude (the ellipsoid's less the separation).
        alt_err = []
        for m in got["altitude"]:
            t = m.header.stamp.to_sec()
            j = bisect.bisect_left(fix_t, t)
            near = [fixes[i] for i in (j - 1, j) if 0 <= i < len(fixes) and abs(fix_t[i] - t) < 0.02]
            if near:
                alt_err.append(abs(m.point.z - (near[0].altitude - GEOID_SEPARATION_M)))
        self.assertGreater(len(alt_err), 50)
        self.assertLess(median(alt_err), 0.1)

        # R3: the raw angles appear, the filtered ones are the truth's roll, pitch, yaw.
        self.assertEqual(len(got["euler_raw"]), 1, "R3 answered %d times" % len(got["euler_raw"]))
        stamp = got["euler_raw"][0].header.stamp
        answer = [m for m in got["euler"] if m.header.stamp == stamp]
        self.assertEqual(len(answer), 1, "the R3 answer's board/euler")
        before = [m.header.stamp for m in got["raw"] if m.header.stamp < stamp]
        self.assertLess((stamp - max(before)).to_sec(), 1e-3, "R3 answer not on its tick's board clock")
        tr = truth_at(stamp)
        self.assertIsNotNone(tr)
        o = tr.pose.pose.orientation
        w, x, y, z = o.w, o.x, o.y, o.z
        rpy = (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)), math.asin(max(-1, min(1, 2 * (w * y - z * x)))),
               math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
        shown = (answer[0].vector.x, answer[0].vector.y, answer[0].vector.z)
        rospy.loginfo("R3: %s, truth %s (rad)", shown, rpy)
        for a, b in zip(shown, rpy):
            self.assertLess(abs(math.remainder(a - b, 2 * math.pi)), math.radians(1.0))


if __name__ == "__main__":
    rostest.rosrun("imu_board_driver", "driver_board_truth", BoardTruth)
