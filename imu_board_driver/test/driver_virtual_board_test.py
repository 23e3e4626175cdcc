#!/usr/bin/python3
"""rostest: the virtual board -> the driver node, end to end on a pseudo-terminal.

- the driver's topics agree with the virtual board's truth within the sensors' errors;
- every D frame the board sends while streaming at 400 Hz for 20 s arrives as exactly
  one imu/data_raw message (count in = count out);
- garbage on the line (the board's fault injection): publishing goes on, counters rise;
- a disconnect of the pseudo-terminal: the same driver process resumes within 2 s;
- bad commands through ~send_frame are refused, good ones accepted.
"""
import math
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, Imu, MagneticField
from std_msgs.msg import UInt64
from std_srvs.srv import SetBool

from imu_stack_msgs.msg import NmeaSentence
from imu_stack_msgs.srv import SendFrame


def isa_pressure_pa(alt_msl_m):
    return 101325.0 * (1.0 - 2.25577e-5 * alt_msl_m) ** 5.25588


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.imu = []          # (receive wall time, stamp, msg)
        self.mag = []
        self.pressure = []
        self.nmea = 0
        self.truth = []
        self.data_sent = None
        self.counters = {}
        self.connection = {}
        rospy.Subscriber("imu/data_raw", Imu, self.on_imu, queue_size=5000)
        rospy.Subscriber("imu/mag", MagneticField, self.on_mag, queue_size=1000)
        rospy.Subscriber("pressure", FluidPressure, self.on_pressure, queue_size=1000)
        rospy.Subscriber("gps/nmea_sentence", NmeaSentence, self.on_nmea, queue_size=100)
        rospy.Subscriber("virtual_board/truth", Odometry, self.on_truth, queue_size=1000)
        rospy.Subscriber("virtual_board/data_frames_sent", UInt64, self.on_sent, queue_size=10)
        rospy.Subscriber("diagnostics", DiagnosticArray, self.on_diag, queue_size=10)

    def on_imu(self, m):
        with self.lock:
            self.imu.append((time.time(), m.header.stamp.to_sec(), m))

    def on_mag(self, m):
        with self.lock:
            self.mag.append(m)

    def on_pressure(self, m):
        with self.lock:
            self.pressure.append(m)

    def on_nmea(self, m):
        with self.lock:
            self.nmea += 1

    def on_truth(self, m):
        with self.lock:
            self.truth.append(m)

    def on_sent(self, m):
        with self.lock:
            self.data_sent = m.data

    def on_diag(self, m):
        with self.lock:
            for s in m.status:
                values = {kv.key: kv.value for kv in s.values}
                if s.name.endswith("frames"):
                    self.counters = values
                if s.name.endswith("connection"):
                    self.connection = dict(values, level=s.level, message=s.message)


def wait_for(predicate, timeout_s, step_s=0.05):
    end = time.time() + timeout_s
    while time.time() < end and not rospy.is_shutdown():
        if predicate():
            return True
        time.sleep(step_s)
    return predicate()


class DriverOnVirtualBoard(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("driver_virtual_board_test")
        cls.rec = Recorder()
        assert wait_for(lambda: len(cls.rec.imu) > 400, 30.0), "no imu/data_raw from the driver"

    def test_1_values_agree_with_truth(self):
        rec = self.rec
        # Standing still on the ground at the start: |a| = g, |m| = the local field,
        # gyro near zero (bias of about 1 deg/s allowed), pressure = ISA at the field.
        with rec.lock:
            still = [m for _, _, m in rec.imu[:400]]
            mags = list(rec.mag[:50])
            pressures = list(rec.pressure[:20])
        self.assertGreater(len(mags), 10)
        self.assertGreater(len(pressures), 5)
        acc = [math.sqrt(m.linear_acceleration.x ** 2 + m.linear_acceleration.y ** 2 +
                         m.linear_acceleration.z ** 2) for m in still]
        self.assertAlmostEqual(sum(acc) / len(acc), 9.81, delta=0.4)   # scale/bias errors of ~1 %, ~30 mg
        az = sum(m.linear_acceleration.z for m in still) / len(still)
        self.assertGreater(az, 9.0)                                    # FLU: +g on z up at rest
        for m in still:
            self.assertLess(abs(m.angular_velocity.x) + abs(m.angular_velocity.y) +
                            abs(m.angular_velocity.z), 0.15)
            self.assertEqual(m.orientation_covariance[0], -1.0)
            self.assertGreater(m.linear_acceleration_covariance[0], 0.0)
            self.assertEqual(m.header.frame_id, "imu_link")
        field = [math.sqrt(m.magnetic_field.x ** 2 + m.magnetic_field.y ** 2 +
                           m.magnetic_field.z ** 2) for m in mags]
        mean_field = sum(field) / len(field)
        self.assertGreater(mean_field, 20e-6)   # tesla, Earth's field plus hard iron
        self.assertLess(mean_field, 120e-6)
        p = sum(m.fluid_pressure for m in pressures) / len(pressures)
        self.assertAlmostEqual(p, isa_pressure_pa(220.0), delta=300.0)  # ~25 m of drift allowed

        # In flight the gyroscope follows the true angular rate within its bias and noise.
        wait_for(lambda: len(rec.truth) > 200, 10.0)
        with rec.lock:
            truth = [(t.header.stamp.to_sec(), t.twist.twist.angular) for t in rec.truth]
            imu = [(s, m.angular_velocity) for _, s, m in rec.imu]
        errors = []
        j = 0
        for t, w in truth[-200:]:
            while j < len(imu) - 1 and imu[j][0] < t:
                j += 1
            if abs(imu[j][0] - t) < 0.01:
                g = imu[j][1]
                errors.append(math.sqrt((g.x - w.x) ** 2 + (g.y - w.y) ** 2 + (g.z - w.z) ** 2))
        self.assertGreater(len(errors), 50)
        rms = math.sqrt(sum(e * e for e in errors) / len(errors))
        self.assertLess(rms, 0.08, "gyro vs truth rms %.3f rad/s" % rms)

    def test_2_every_frame_arrives(self):
        rec = self.rec
        stream = rospy.ServiceProxy("imu_board_driver/set_streaming", SetBool)
        stream.wait_for_service(5.0)

        def settled_counts():
            # Both the board's count and ours stop moving once streaming is off.
            last = None
            for _ in range(40):
                time.sleep(0.5)
                with rec.lock:
                    now = (rec.data_sent, len(rec.imu))
                if now == last and now[0] is not None:
                    return now
                last = now
            self.fail("counts never settled: %s" % (last,))

        self.assertTrue(stream(False).success)
        sent0, got0 = settled_counts()
        self.assertTrue(stream(True).success)
        time.sleep(20.0)
        self.assertTrue(stream(False).success)
        sent1, got1 = settled_counts()
        self.assertTrue(stream(True).success)
        sent, got = sent1 - sent0, got1 - got0
        rospy.loginfo("20 s of streaming: %d D frames sent, %d imu messages", sent, got)
        self.assertGreater(sent, 20 * 400 * 0.95)
        self.assertEqual(sent, got)
        with rec.lock:
            stamps = [s for _, s, _ in rec.imu[got0:got1]]
        self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])), "stamps not increasing")
        # Board-clock stamps: spacing is the board's 2.5 ms, not the reception jitter.
        spacing = sorted(b - a for a, b in zip(stamps, stamps[1:]))
        self.assertAlmostEqual(spacing[len(spacing) // 2], 0.0025, delta=0.0001)
        self.assertLess(spacing[int(len(spacing) * 0.99)], 0.0030)

    def test_3_commands_validated(self):
        send = rospy.ServiceProxy("imu_board_driver/send_frame", SendFrame)
        send.wait_for_service(5.0)
        for bad in ["", "X1", "R9", "G0", "G100001", "S2", "$CPD1*", "R1; rm -rf /", "$CPR1*00"]:
            r = send(bad)
            self.assertFalse(r.success, "accepted %r" % bad)
            self.assertTrue(r.message)
        r = send("R1")
        self.assertTrue(r.success, r.message)
        self.assertIn("$CPR1*", r.message)

    def test_4_garbage_and_disconnect(self):
        # The virtual board injects 1 MB of garbage and later closes its pseudo-terminal
        # for a while (faults in the .test file). The driver survives both.
        rec = self.rec
        self.assertTrue(wait_for(lambda: int(rec.counters.get("bytes skipped", 0)) > 100000, 80.0),
                        "no garbage seen: %s" % rec.counters)
        self.assertTrue(wait_for(lambda: int(rec.connection.get("reconnects", 0)) >= 1, 60.0),
                        "no disconnect seen: %s" % rec.connection)
        with rec.lock:
            n = len(rec.imu)
        self.assertTrue(wait_for(lambda: len(rec.imu) > n + 400, 10.0), "no data after the reconnect")
        with rec.lock:
            arrivals = [a for a, _, _ in rec.imu]
        gaps = sorted(b - a for a, b in zip(arrivals, arrivals[1:]))
        # The only long gap is the disconnect (2 s in the .test file) + reconnect (< 2 s).
        self.assertLess(gaps[-1], 2.0 + 2.0)
        self.assertGreater(int(rec.counters.get("frames decoded", 0)), 0)


if __name__ == "__main__":
    rostest.rosrun("imu_board_driver", "driver_virtual_board", DriverOnVirtualBoard)
