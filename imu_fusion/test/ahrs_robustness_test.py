#!/usr/bin/python3
"""rostest: the AHRS node on a user's worst day, from synthetic imu/data_raw + imu/mag.

A board turns continuously (yaw 0.4 rad/s, roll/pitch swinging +-0.6 rad) with exact
gyro/accelerometer/magnetometer readings plus the board's noise (config/board.yaml);
the truth is known at every stamp. Stamps advance at 100 Hz (magnetometer 50 Hz, same
instants) and are published at twice real time. On top of it (stamp times from start):
  8 s    one sample 10 ms back (out of order) and one repeated stamp: skipped, counted,
         no reset, no jump;
  12-15 s the accelerometer clipped (z pinned at the ADXL345's +-16 g full scale,
         156.6 m/s^2) while rolled and turning: error stays small, diagnostics WARN;
  28-38 s a magnet next to the magnetometer (10x field plus a body-fixed offset)
         while turning: yaw error < 5 deg, diagnostics WARN, readings counted;
  44 s   the stamps jump back 60 s (a bag loop): one reset, the first output after it
         within 2 deg of the truth (aligned from accelerometer + magnetometer, not yaw 0)
         and within 3 of its reported sigmas;
  50 s   a 1.5 s forward gap: re-aligned, not integrated; first output within 2 deg.
Never NaN. Figures are printed; the thresholds are the issue's (issue 10).
"""
import math
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import Imu, MagneticField

G = 9.80665
FIELD_ENU = np.array([0.0, 20.3e-6, -45.7e-6])  # 50 uT, 66 deg down, north = +y (ENU)
CLIP_MPS2 = 4095 * 0.038245935                  # ADXL345 full resolution, +-16 g
RATE_HZ = 100.0
SPEEDUP = 2.0
T0 = 1000.0
END_S = 56.0
OOO_S, CLIP_S, MAG_S, JUMP_S, GAP_S = 8.0, (12.0, 15.0), (28.0, 38.0), 44.0, 50.0
JUMP_BACK_S, GAP_LEN_S = 60.0, 1.5
RNG = np.random.default_rng(10)


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def conj(q):
    return np.array([q[0], -q[1], -q[2], -q[3]])


def rot(q, v):  # sensor -> ENU
    return qmul(qmul(q, np.array([0.0, *v])), conj(q))[1:]


def rot_inv(q, v):  # ENU -> sensor
    return rot(conj(q), v)


def exp_q(v):
    a = np.linalg.norm(v)
    if a < 1e-12:
        return np.array([1.0, *(v / 2)])
    return np.array([math.cos(a / 2), *(math.sin(a / 2) * v / a)])


def angle_deg(a, b):
    return math.degrees(2 * math.acos(min(1.0, abs(float(np.dot(a, b))))))


def yaw_err_deg(q_out, q_true):
    e = qmul(q_out, conj(q_true))  # world-frame error
    return math.degrees(abs(2 * math.atan2(e[3], e[0]) if e[0] >= 0 else 2 * math.atan2(-e[3], -e[0])))


def body_rate(t):
    if t < 5.0:
        return np.zeros(3)
    return np.array([0.3 * math.sin(0.5 * (t - 5)), 0.3 * math.sin(0.37 * (t - 5) + 1.0) - 0.3 * math.sin(1.0),
                     0.4 + 0.2 * math.sin(0.23 * (t - 5))])


def truth_series():
    """(t, q_true, gyro) at every sample of the run (before the stamp faults)."""
    n = int(END_S * RATE_HZ)
    q = exp_q(np.array([0.0, 0.0, math.radians(30.0)]))
    out = []
    sub = 10
    for k in range(n):
        t = k / RATE_HZ
        out.append((t, q.copy(), body_rate(t)))
        for j in range(sub):  # exact-enough integration of the body rate to the next sample
            tm = t + (j + 0.5) / (RATE_HZ * sub)
            q = qmul(q, exp_q(body_rate(tm) / (RATE_HZ * sub)))
            q /= np.linalg.norm(q)
    return out


class Robustness(unittest.TestCase):
    def test_robustness(self):
        rospy.init_node("ahrs_robustness_test")
        lock = threading.Lock()
        outs, diags, warns = [], [], []

        def on_imu(m):
            o = m.orientation
            with lock:
                outs.append((m.header.stamp.to_sec(), np.array([o.w, o.x, o.y, o.z]),
                             list(m.orientation_covariance), time.time()))

        def on_diag(m):
            for s in m.status:
                if "ahrs" in s.name:
                    with lock:
                        diags.append((time.time(), s.level, s.message, {kv.key: kv.value for kv in s.values}))

        def on_log(m):
            if m.level >= Log.WARN and m.name == "/ahrs":
                with lock:
                    warns.append((time.time(), m.msg))

        rospy.Subscriber("imu/data", Imu, on_imu, queue_size=None, tcp_nodelay=True)
        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=100)
        rospy.Subscriber("/rosout", Log, on_log, queue_size=1000)
        imu_pub = rospy.Publisher("imu/data_raw", Imu, queue_size=1000, tcp_nodelay=True)
        mag_pub = rospy.Publisher("imu/mag", MagneticField, queue_size=1000, tcp_nodelay=True)
        end = time.time() + 30
        while time.time() < end and (imu_pub.get_num_connections() == 0 or mag_pub.get_num_connections() == 0):
            time.sleep(0.05)
        time.sleep(1.0)

        series = truth_series()
        truth = {}  # stamp (ms) -> true orientation
        wall = {}   # phase -> (wall start, wall end)

        def make_imu(stamp, q, w, acc):
            m = Imu()
            m.header.stamp, m.header.frame_id = rospy.Time.from_sec(stamp), "imu_link"
            m.orientation_covariance[0] = -1.0
            m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = w
            m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = acc
            for i in (0, 4, 8):
                m.linear_acceleration_covariance[i] = 0.04 ** 2
                m.angular_velocity_covariance[i] = 0.007 ** 2
            return m

        def make_mag(stamp, f):
            m = MagneticField()
            m.header.stamp, m.header.frame_id = rospy.Time.from_sec(stamp), "imu_link"
            m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z = f
            for i in (0, 4, 8):
                m.magnetic_field_covariance[i] = 3e-7 ** 2
            return m

        rate = rospy.Rate(RATE_HZ * SPEEDUP)
        prev_imu = None
        for k, (t, q, w) in enumerate(series):
            if rospy.is_shutdown():
                break
            if GAP_S <= t < GAP_S + GAP_LEN_S:
                rate.sleep()
                continue  # nothing arrives during the gap
            stamp = T0 + t - (JUMP_BACK_S if t >= JUMP_S else 0.0)
            truth[int(round(stamp * 1000))] = q
            gyr = w + RNG.normal(0, 0.007, 3)
            acc = rot_inv(q, np.array([0.0, 0.0, G]))
            if CLIP_S[0] <= t < CLIP_S[1]:
                # A hard bump along z with a vibration along x: z pinned at full scale.
                acc = acc + np.array([5 * G * math.sin(2 * math.pi * 17 * t), 0.0, 20 * G])
                acc = np.clip(acc, -CLIP_MPS2, CLIP_MPS2)
                wall.setdefault("clip", [time.time(), 0])[1] = time.time()
            else:
                acc = acc + RNG.normal(0, 0.04, 3)
            mag = None
            if k % 2 == 0:
                mag = rot_inv(q, FIELD_ENU) + RNG.normal(0, 3e-7, 3)
                if MAG_S[0] <= t < MAG_S[1]:
                    mag = 10 * rot_inv(q, FIELD_ENU) + np.array([3e-4, -2e-4, 0.0])
                    wall.setdefault("mag", [time.time(), 0])[1] = time.time()
            m = make_imu(stamp, q, gyr, acc)
            if t >= JUMP_S and "jump" not in wall:
                wall["jump"] = [time.time(), stamp]
                if mag is not None:  # the magnetometer overtakes the IMU sample of the new time line
                    mag_pub.publish(make_mag(stamp, mag))
                    mag = None
            if t >= GAP_S + GAP_LEN_S and "gap" not in wall:
                wall["gap"] = [time.time(), stamp]
            imu_pub.publish(m)
            if mag is not None:
                mag_pub.publish(make_mag(stamp, mag))
            if abs(t - OOO_S) < 0.5 / RATE_HZ and prev_imu is not None:
                imu_pub.publish(prev_imu)  # 10 ms back
                imu_pub.publish(m)         # the same stamp again
                wall["ooo"] = [time.time(), stamp]
            prev_imu = m
            rate.sleep()
        time.sleep(3.0)  # the last diagnostics and outputs

        with lock:
            o, d, wr = list(outs), list(diags), list(warns)
        self.assertGreater(len(o), 0.8 * len(truth), "too few outputs: %d of %d" % (len(o), len(truth)))
        bad = [x for x in o if not (np.all(np.isfinite(x[1])) and np.all(np.isfinite(x[2])))]
        self.assertEqual(len(bad), 0, "non-finite outputs")

        def err(x):
            q_t = truth.get(int(round(x[0] * 1000)))
            return None if q_t is None else (angle_deg(x[1], q_t), yaw_err_deg(x[1], q_t), q_t)

        def t_of(stamp):  # stamp -> run time
            return stamp - T0 + (JUMP_BACK_S if stamp < T0 else 0.0)

        errs = [(t_of(x[0]),) + err(x)[:2] + (x,) for x in o if err(x) is not None]
        self.assertEqual(len(errs), len(o), "outputs with stamps that were never sent")

        def phase(a, b):
            return [e for e in errs if a <= e[0] < b]

        # Whole run, as a figure.
        print("outputs %d, largest error %.2f deg, RMS %.2f deg" %
              (len(errs), max(e[1] for e in errs), math.sqrt(np.mean([e[1] ** 2 for e in errs]))), flush=True)

        # Out of order: no reset, no jump.
        around = phase(OOO_S - 1.0, OOO_S + 1.0)
        steps = [angle_deg(a[3][1], b[3][1]) for a, b in zip(around, around[1:])]
        print("out of order at %.0f s: error <= %.2f deg, largest step between outputs %.3f deg" %
              (OOO_S, max(e[1] for e in around), max(steps)), flush=True)
        self.assertLess(max(steps), 1.0, "orientation jumped at the out-of-order sample")
        self.assertLess(max(e[1] for e in around), 3.0)

        # Clipped accelerometer.
        clip = phase(CLIP_S[0], CLIP_S[1] + 2.0)
        clip_err = max(e[1] for e in clip)
        print("accelerometer clipped %.0f-%.0f s: largest error %.2f deg (until 2 s after)" %
              (CLIP_S[0], CLIP_S[1], clip_err), flush=True)
        self.assertLess(clip_err, 3.0, "the clipped accelerometer tilted the estimate")

        # Magnet.
        mag = phase(MAG_S[0], MAG_S[1] + 2.0)
        yaw_e = max(e[2] for e in mag)
        print("magnet %.0f-%.0f s: largest yaw error %.2f deg, largest error %.2f deg" %
              (MAG_S[0], MAG_S[1], yaw_e, max(e[1] for e in mag)), flush=True)
        self.assertLess(yaw_e, 5.0, "the magnet turned the heading")

        # Diagnostics said so while it lasted.
        def warned(key, w0, w1):
            return [x for x in d if w0 <= x[0] <= w1 + 2.0 and x[1] == DiagnosticStatus.WARN and key in x[2]]

        self.assertTrue(warned("clipped", *wall["clip"]), "no WARN diagnostics for the clipped accelerometer: %s" %
                        [(x[1], x[2]) for x in d[-5:]])
        self.assertTrue(warned("magnetometer disturbed", *wall["mag"]), "no WARN diagnostics for the magnet")
        self.assertTrue(any(x[1] == DiagnosticStatus.OK for x in d if wall["mag"][1] + 2.0 < x[0] < wall["jump"][0]),
                        "diagnostics did not return to OK after the magnet")
        last = d[-1][3]
        print("diagnostics at the end: %s" % {k: last[k] for k in sorted(last)}, flush=True)
        self.assertGreaterEqual(int(last["skipped_out_of_order"]), 1)
        self.assertGreaterEqual(int(last["skipped_duplicate"]), 1)
        self.assertGreater(int(last["accel_clipped"]), 100)
        self.assertGreater(int(last["mag_rejected"]), 100)
        self.assertEqual(int(last["resets_time_jump"]), 1)
        self.assertEqual(int(last["resets_gap"]), 1)

        # One reset, logged once; the out-of-order sample did not reset.
        backwards = [w for _, w in wr if "backwards" in w]
        self.assertEqual(len(backwards), 1, backwards)

        # First output after the jump and after the gap: aligned, covered by its sigma.
        for name, t_start in (("jump back %.0f s" % JUMP_BACK_S, JUMP_S), ("gap %.1f s" % GAP_LEN_S,
                                                                          GAP_S + GAP_LEN_S)):
            first = [e for e in errs if e[0] >= t_start - 1e-6]
            self.assertTrue(first, name)
            t, e_deg, e_yaw, x = first[0]
            sig = [math.degrees(math.sqrt(x[2][i])) for i in (0, 4, 8)]
            q_t = truth[int(round(x[0] * 1000))]
            yaw_true = math.degrees(2 * math.atan2(q_t[3], q_t[0]))
            print("%s: first output %.3f s after, error %.2f deg (yaw %.2f), sigma tilt %.2f yaw %.2f deg; "
                  "a yaw-0 start would be off by ~%.0f deg" %
                  (name, t - t_start, e_deg, e_yaw, sig[0], sig[2], abs(math.degrees(math.atan2(
                      math.sin(math.radians(yaw_true)), math.cos(math.radians(yaw_true)))))), flush=True)
            self.assertLess(t - t_start, 0.1, "%s: no output for %.2f s" % (name, t - t_start))
            self.assertLess(e_deg, 2.0, "%s: first output %.2f deg from the truth" % (name, e_deg))
            self.assertLess(e_deg, 3.0 * math.hypot(sig[0], sig[2]), "%s: error beyond 3 sigma" % name)
            after = [e[1] for e in errs if t_start <= e[0] < t_start + 3.0]
            self.assertLess(max(after), 3.0, "%s: error after the re-alignment" % name)


if __name__ == "__main__":
    rostest.rosrun("imu_fusion", "ahrs_robustness", Robustness)
