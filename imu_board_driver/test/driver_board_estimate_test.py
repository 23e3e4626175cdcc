#!/usr/bin/python3
"""rostest: the board's own estimate on board/*, from streamed frames and from an R3 answer.

A fake board on a pseudo-terminal streams raw and cooked fields at 50 Hz once the driver
sends S1 (every fifth frame with an impossible or incomplete group instead), relays one
GGA sentence and answers R3 with fixed Euler angles. Checked: the values (units, axes,
Euler <-> quaternion), the stamps (the raw sample's stamp, 20 ms apart), the frame ids
from the parameters, the fix's covariance from HDOP and UERE, and that every bad group
is left out and counted on diagnostics, group by group.
"""
import math
import os
import select
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, QuaternionStamped, TwistWithCovarianceStamped, Vector3Stamped
from imu_stack_msgs.srv import SendFrame
from sensor_msgs.msg import Imu, NavSatFix

PERIOD_S = 0.02
UERE_M = 2.0
GEOID_SEPARATION_M = 25.0
R3_ANSWER = "x:10,y:-20,z:300,x_c:524,y_c:-100,z_c:1571,altP:212.5,"
# An impossible or incomplete group, and the diagnostics key that counts it.
BAD_GROUPS = [
    ("q1:0,q2:0,q3:0,q4:0,", "quaternion dropped", "out of range"),
    ("vx:1,vy:nan,vz:0,", "velocity dropped", "incomplete"),
    ("latG:95,lonG:19.9,altG:200,", "fix dropped", "out of range"),
    ("x_c:0,y_c:2000,z_c:0,", "euler dropped", "out of range"),
]


def nmea(body):
    checksum = 0
    for c in body:
        checksum ^= ord(c)
    return "$%s*%02X" % (body, checksum)


def quaternion_of_yaw(yaw):
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


class FakeBoard(threading.Thread):
    """Answers the driver's commands on a pty linked at port."""

    def __init__(self, port):
        super().__init__(daemon=True)
        self.master, slave = os.openpty()
        self.slave_name = os.ttyname(slave)
        if os.path.lexists(port):
            os.unlink(port)
        os.symlink(self.slave_name, port)
        self.port = port
        self.lock = threading.Lock()
        self.streaming = False
        self.send_bad = True
        self.n = 0
        self.ts_us = 1000000
        self.sent = {}       # n -> (ts_us, yaw) of good stream frames
        self.bad_sent = {}   # diagnostics key -> count
        self.r3_ts = []
        self.stop = False

    def unlink(self):
        # A stale link would send the next run's driver to whatever pty reuses the number.
        if os.path.islink(self.port) and os.readlink(self.port) == self.slave_name:
            os.unlink(self.port)

    def write_frame(self, code, payload):
        os.write(self.master, ("$PC%s%s*\r\n" % (code, payload)).encode())

    def stream_frame(self):
        self.n += 1
        self.ts_us += int(PERIOD_S * 1e6)
        raw = "ts:%d,n:%d,ax:0,ay:0,az:256,gx:0,gy:0,gz:0," % (self.ts_us, self.n % 65536)
        if self.send_bad and self.n % 5 == 0:
            payload, key, _ = BAD_GROUPS[(self.n // 5) % len(BAD_GROUPS)]
            self.bad_sent[key] = self.bad_sent.get(key, 0) + 1
            self.write_frame("D", raw + payload)
            return
        yaw = 0.01 * self.n
        q = quaternion_of_yaw(yaw)
        cooked = "q1:%.6f,q2:%.6f,q3:%.6f,q4:%.6f," % q
        cooked += "latG:50.0647,lonG:19.945,altG:219.4,altP:212.25,"
        cooked += "hdop:150," if self.n % 2 else ""
        cooked += "px:10,py:20,pz:30,vx:1,vy:2,vz:-0.5,dx:0.02,dy:0.04,dz:-0.01,"
        self.sent[self.n % 65536] = (self.ts_us, yaw)
        self.write_frame("D", raw + cooked)

    def handle(self, command):
        if command == "S1":
            self.streaming = True
            self.write_frame("G", nmea("GPGGA,085032.00,5003.88200,N,01956.70000,E,1,08,1.50,219.4,M,%.1f,M,,"
                                       % GEOID_SEPARATION_M))
        elif command == "S0":
            self.streaming = False
        elif command == "R3":
            self.n += 1
            self.r3_ts.append(self.ts_us + 1000)
            self.write_frame("D", "ts:%d,n:%d,%s" % (self.ts_us + 1000, self.n % 65536, R3_ANSWER))

    def run(self):
        pending = b""
        next_frame = time.time()
        while not self.stop:
            ready, _, _ = select.select([self.master], [], [], 0.005)
            if ready:
                try:
                    pending += os.read(self.master, 256)
                except OSError:
                    pending = b""
                while b"*" in pending:
                    frame, _, pending = pending.partition(b"*")
                    start = frame.rfind(b"$CP")
                    if start >= 0:
                        with self.lock:
                            self.handle(frame[start + 3:].decode(errors="replace"))
            if self.streaming and time.time() >= next_frame:
                with self.lock:
                    self.stream_frame()
                next_frame += PERIOD_S
            elif not self.streaming:
                next_frame = time.time()


class BoardEstimate(unittest.TestCase):
    def test_board_estimate(self):
        rospy.init_node("driver_board_estimate_test")
        board = FakeBoard(rospy.get_param("port"))
        self.addCleanup(board.unlink)
        got = {name: [] for name in ("attitude", "euler", "euler_raw", "altitude", "fix", "position",
                                     "velocity", "increment", "imu", "raw")}
        diag = {}
        lock = threading.Lock()

        def keep(name):
            def cb(m):
                with lock:
                    got[name].append(m)
            return cb

        def on_diag(m):
            for s in m.status:
                if s.name.endswith("board estimate"):
                    with lock:
                        diag.clear()
                        diag.update({kv.key: kv.value for kv in s.values})

        subs = [rospy.Subscriber("board/attitude", QuaternionStamped, keep("attitude"), queue_size=1000),
                rospy.Subscriber("board/euler", Vector3Stamped, keep("euler"), queue_size=1000),
                rospy.Subscriber("board/euler_raw", Vector3Stamped, keep("euler_raw"), queue_size=1000),
                rospy.Subscriber("board/altitude", PointStamped, keep("altitude"), queue_size=1000),
                rospy.Subscriber("board/fix", NavSatFix, keep("fix"), queue_size=1000),
                rospy.Subscriber("board/position", PointStamped, keep("position"), queue_size=1000),
                rospy.Subscriber("board/velocity", TwistWithCovarianceStamped, keep("velocity"), queue_size=1000),
                rospy.Subscriber("board/position_increment", Vector3Stamped, keep("increment"), queue_size=1000),
                rospy.Subscriber("board/imu", Imu, keep("imu"), queue_size=1000),
                rospy.Subscriber("imu/data_raw", Imu, keep("raw"), queue_size=1000),
                rospy.Subscriber("diagnostics", DiagnosticArray, on_diag, queue_size=20)]
        # Every subscription connected before the board streams (on a loaded machine
        # the first messages would otherwise reach some topics' subscribers and not others).
        end = time.time() + 30
        while time.time() < end and not all(s.get_num_connections() > 0 for s in subs):
            time.sleep(0.05)
        self.assertTrue(all(s.get_num_connections() > 0 for s in subs),
                        [s.name for s in subs if s.get_num_connections() == 0])
        board.start()

        end = time.time() + 20
        while time.time() < end and len(got["raw"]) < 150:
            time.sleep(0.05)
        self.assertGreaterEqual(len(got["raw"]), 150, "the driver did not stream from the fake board")

        # R3 through the driver's service: its answer on board/euler and board/euler_raw.
        rospy.wait_for_service("imu_board_driver/send_frame", 5)
        res = rospy.ServiceProxy("imu_board_driver/send_frame", SendFrame)("R3")
        self.assertTrue(res.success, res.message)
        time.sleep(0.5)
        with board.lock:
            board.send_bad = False
            bad_sent = dict(board.bad_sent)
        time.sleep(0.5)
        with board.lock:
            board.streaming = False  # the line quiet: every topic has had every frame
        time.sleep(2.5)  # diagnostics published after the last frame
        with lock:
            got = {k: list(v) for k, v in got.items()}
            counters = dict(diag)
        board.stop = True
        for s in subs:
            s.unregister()
        board.unlink()

        # --- R3: Euler angles in rad, the quaternion of R = Rz(yaw) Ry(pitch) Rx(roll).
        r3 = [m for m in got["euler"] if abs(m.vector.x - 0.524) < 1e-9]
        self.assertEqual(len(r3), 1, "R3 answer not on board/euler exactly once")
        self.assertAlmostEqual(r3[0].vector.y, -0.100, places=9)
        self.assertAlmostEqual(r3[0].vector.z, 1.571, places=9)
        self.assertEqual(r3[0].header.frame_id, "test_imu")
        raw_r3 = [m for m in got["euler_raw"] if abs(m.vector.z - 0.300) < 1e-9]
        self.assertEqual(len(raw_r3), 1)
        self.assertAlmostEqual(raw_r3[0].vector.x, 0.010, places=9)
        self.assertAlmostEqual(raw_r3[0].vector.y, -0.020, places=9)
        att_r3 = [m for m in got["attitude"] if m.header.stamp == r3[0].header.stamp]
        self.assertEqual(len(att_r3), 1)
        q = att_r3[0].quaternion
        r, p, y = 0.524, -0.100, 1.571
        cr, sr, cp, sp, cy, sy = (math.cos(r / 2), math.sin(r / 2), math.cos(p / 2), math.sin(p / 2),
                                  math.cos(y / 2), math.sin(y / 2))
        expected = (cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
                    cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr)
        for a, b in zip((q.w, q.x, q.y, q.z), expected):
            self.assertAlmostEqual(a, b, places=9)
        alt_r3 = [m for m in got["altitude"] if m.header.stamp == r3[0].header.stamp]
        self.assertEqual(len(alt_r3), 1)
        self.assertAlmostEqual(alt_r3[0].point.z, 212.5, places=9)
        # Its stamp on the board clock: 1 ms after the stream frame before it.
        before = [m.header.stamp for m in got["raw"] if m.header.stamp < r3[0].header.stamp]
        self.assertTrue(before)
        # (the stamp mapper may re-anchor between two frames on a loaded machine: a bound)
        self.assertGreater((r3[0].header.stamp - max(before)).to_sec(), 0.0)
        self.assertLess((r3[0].header.stamp - max(before)).to_sec(), 0.005)

        # --- Stream: every good frame's estimate, stamped like its raw sample.
        raw_stamps = set(m.header.stamp for m in got["raw"])
        stream_att = [m for m in got["attitude"] if m.header.stamp != r3[0].header.stamp]
        self.assertGreater(len(stream_att), 100)
        for m in stream_att:
            self.assertIn(m.header.stamp, raw_stamps)
            self.assertEqual(m.header.frame_id, "test_imu")
            q = m.quaternion
            self.assertAlmostEqual(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, places=9)
            self.assertAlmostEqual(q.x, 0.0)
            self.assertAlmostEqual(q.y, 0.0)
        stamps = sorted(m.header.stamp.to_sec() for m in stream_att)
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        self.assertTrue(all(g > 0 for g in gaps))
        # Four good frames in five: gaps of one or two periods on the board clock (the
        # median of each kind: the stamp mapper may re-anchor now and then under load).
        ones = sorted(g for g in gaps if g < 1.5 * PERIOD_S)
        twos = sorted(g for g in gaps if g >= 1.5 * PERIOD_S)
        self.assertGreater(len(ones), 2 * len(twos))
        self.assertAlmostEqual(ones[len(ones) // 2], PERIOD_S, delta=0.001)
        self.assertAlmostEqual(twos[len(twos) // 2], 2 * PERIOD_S, delta=0.001)
        # board/euler's yaw from the quaternion, the same on board/imu.
        eulers = {m.header.stamp: m for m in got["euler"]}
        imus = {m.header.stamp: m for m in got["imu"]}
        for m in stream_att:
            yaw = 2 * math.atan2(m.quaternion.z, m.quaternion.w)
            self.assertAlmostEqual(eulers[m.header.stamp].vector.z, math.atan2(math.sin(yaw), math.cos(yaw)),
                                   places=6)
            self.assertAlmostEqual(imus[m.header.stamp].orientation.z, m.quaternion.z, places=12)
        self.assertEqual(len(got["imu"]), len(stream_att))

        # --- Fix: ellipsoid altitude (GGA's geoid separation), covariance from HDOP and UERE.
        self.assertGreater(len(got["fix"]), 100)
        with_hdop = [m for m in got["fix"] if m.position_covariance_type == NavSatFix.COVARIANCE_TYPE_APPROXIMATED]
        without = [m for m in got["fix"] if m.position_covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN]
        self.assertGreater(len(with_hdop), 40)
        self.assertGreater(len(without), 40)
        self.assertEqual(len(with_hdop) + len(without), len(got["fix"]))
        for m in got["fix"]:
            self.assertEqual(m.header.frame_id, "test_gps")
            self.assertIn(m.header.stamp, raw_stamps)
            self.assertAlmostEqual(m.latitude, 50.0647)
            self.assertAlmostEqual(m.longitude, 19.945)
            self.assertAlmostEqual(m.altitude, 219.4 + GEOID_SEPARATION_M)
            self.assertEqual(m.status.status, 0)
        h = 1.5 * UERE_M
        c = with_hdop[0].position_covariance
        self.assertAlmostEqual(c[0], h * h / 2)
        self.assertAlmostEqual(c[4], h * h / 2)
        self.assertAlmostEqual(c[8], 4 * h * h)
        self.assertEqual(list(without[0].position_covariance), [0.0] * 9)

        # --- Inertial position, velocity, increments: the board's X north, Y east in ENU.
        self.assertGreater(len(got["velocity"]), 100)
        for m in got["velocity"]:
            self.assertEqual(m.header.frame_id, "test_world")
            self.assertEqual((m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z),
                             (2.0, 1.0, -0.5))
            self.assertEqual(list(m.twist.covariance), [0.0] * 36)
        for m in got["position"]:
            self.assertEqual(m.header.frame_id, "test_world")
            self.assertEqual((m.point.x, m.point.y, m.point.z), (20.0, 10.0, 30.0))
        for m in got["increment"]:
            self.assertAlmostEqual(m.vector.x, 0.04)
            self.assertAlmostEqual(m.vector.y, 0.02)
        self.assertEqual(len(got["position"]), len(got["increment"]))
        for m in got["altitude"]:
            self.assertEqual(m.header.frame_id, "test_imu")
            self.assertIn(m.point.z, (212.25, 212.5))

        # --- Every bad group left out and counted, by group and by reason.
        self.assertEqual(len(bad_sent), len(BAD_GROUPS), bad_sent)
        self.assertTrue(counters, "no 'board estimate' diagnostics")
        for _, key, _ in BAD_GROUPS:
            self.assertEqual(int(counters[key]), bad_sent[key], key)
        incomplete = sum(n for k, n in bad_sent.items() if k == "velocity dropped")
        self.assertEqual(int(counters["dropped: incomplete"]), incomplete)
        self.assertEqual(int(counters["dropped: out of range"]), sum(bad_sent.values()) - incomplete)
        self.assertEqual(int(counters["euler published"]), 1)
        self.assertEqual(int(counters["quaternion published"]), len(stream_att))
        self.assertEqual(int(counters["hdop published"]), len(with_hdop))


if __name__ == "__main__":
    rostest.rosrun("imu_board_driver", "driver_board_estimate", BoardEstimate)
