#!/usr/bin/python3
"""rostest: bad values into every estimator node, from a test publisher.

A still board on the ground (level, x to magnetic north, 220 m MSL at the virtual
board's field) is played at 100 Hz with phases of bad input; between them the good
input goes on. For each phase and each node:
- the outputs stay finite (every float of every message) and sane: the AHRS
  orientation moves less than 3 deg from where it was before the phase, the fused
  altitude less than 2 m, the GPS fix covariance honest about HDOP 99.9;
- the node says so with a warning on rosout, throttled (a few per phase, not one per
  message), where the input is invalid (NaN, Inf, zero pressure);
- the node's diagnostics counters (baro_altitude) count the rejected inputs.
"""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rosgraph_msgs.msg import Log
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, Imu, MagneticField, NavSatFix

from imu_stack_msgs.msg import NmeaSentence
from imu_stack_msgs.msg import Altitude

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from faults_common import wait_for  # noqa: E402
from still_board import non_finite, quat_angle_deg  # noqa: E402

G = 9.80665
FIELD_T = (20.3e-6, 0.0, -45.7e-6)  # 50 uT, 66 deg down, x to magnetic north (FLU board level)
P0_PA = 101325.0 * (1.0 - 2.25577e-5 * 220.0) ** 5.25588
NAN, INF = float("nan"), float("inf")


def nmea(body):
    c = 0
    for ch in body:
        c ^= ord(ch)
    return "$%s*%02X" % (body, c)


def degmin(value, lat):
    a = abs(value)
    d = int(a)
    m = (a - d) * 60.0
    return ("%02d%07.4f" % (d, m) if lat else "%03d%07.4f" % (d, m)), ("N" if value >= 0 else "S") if lat else (
        "E" if value >= 0 else "W")


def gga(t, lat, lon, alt_msl, hdop, quality=1):
    la, ns = degmin(lat, True)
    lo, ew = degmin(lon, False)
    hhmmss = time.strftime("%H%M%S", time.gmtime(t)) + ".00"
    return nmea("GPGGA,%s,%s,%s,%s,%s,%d,08,%.1f,%.1f,M,40.0,M,," % (hhmmss, la, ns, lo, ew, quality, hdop, alt_msl))


def rmc(t, lat, lon):
    la, ns = degmin(lat, True)
    lo, ew = degmin(lon, False)
    hhmmss = time.strftime("%H%M%S", time.gmtime(t)) + ".00"
    ddmmyy = time.strftime("%d%m%y", time.gmtime(t))
    return nmea("GPRMC,%s,A,%s,%s,%s,%s,0.0,0.0,%s,,,A" % (hhmmss, la, ns, lo, ew, ddmmyy))


# (name, seconds, what is bad). Each bad phase is followed by 2 s of good input.
# The AHRS skips clipped accelerometer samples (~accel_clip_mps2) and rejects a
# magnetometer far from the learned field (~mag_reject_ratio), with a warning each
# (imu_fusion README, "Time, clipping, magnets"); before that fix a clipped accelerometer
# tilted it by ~40 deg and a 10x field turned it by ~20 deg, silently.
PHASES = [
    ("imu NaN", 2.0), ("imu Inf", 2.0), ("imu zeros", 2.0), ("mag NaN", 2.0),
    ("pressure NaN", 2.0), ("pressure Inf", 2.0), ("GPS 1 km jump", 3.0),
    ("pressure 0", 2.0),   # over 5 s after the last pressure warning: not throttled away
    ("GPS up 1 km", 3.0), ("HDOP 99.9", 3.0),
    ("accel clipped +-16 g", 2.0), ("magnet 10x", 3.0),
]


class BadValues(unittest.TestCase):
    def test_bad_values(self):
        rospy.init_node("faults_bad_values_test")
        lock = threading.Lock()
        out = {"imu/data": [], "imu/rpy": [], "altitude": [], "gps/fix": [], "odometry/filtered": [],
               "gps/filtered": []}
        problems = []
        warnings = []  # (wall time, node, text)
        baro_diag = {}

        def keep(topic):
            def cb(m):
                bad = list(non_finite(m))
                if topic in ("gps/fix", "gps/filtered"):  # NaN altitude: the documented 2D-fix value
                    bad = [b for b in bad if b != "msg.altitude"]
                with lock:
                    out[topic].append((time.time(), m))
                    if bad:
                        problems.append((topic, bad))
            return cb

        rospy.Subscriber("imu/data", Imu, keep("imu/data"), queue_size=None)
        rospy.Subscriber("imu/rpy", Vector3Stamped, keep("imu/rpy"), queue_size=None)
        rospy.Subscriber("altitude", Altitude, keep("altitude"), queue_size=None)
        rospy.Subscriber("gps/fix", NavSatFix, keep("gps/fix"), queue_size=None)
        rospy.Subscriber("odometry/filtered", Odometry, keep("odometry/filtered"), queue_size=None)
        rospy.Subscriber("gps/filtered", NavSatFix, keep("gps/filtered"), queue_size=None)

        def on_log(m):
            if m.level >= Log.WARN:
                with lock:
                    warnings.append((time.time(), m.name, m.msg))

        nav_diag = {}

        def on_diag(m):
            for s in m.status:
                if s.name.startswith("baro_altitude"):
                    with lock:
                        baro_diag.update({kv.key: kv.value for kv in s.values})
                if s.name.startswith("navigation"):
                    with lock:
                        nav_diag.update({kv.key: kv.value for kv in s.values})

        rospy.Subscriber("/rosout", Log, on_log, queue_size=1000)
        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=50)
        imu_pub = rospy.Publisher("imu/data_raw", Imu, queue_size=100)
        mag_pub = rospy.Publisher("imu/mag", MagneticField, queue_size=100)
        p_pub = rospy.Publisher("pressure", FluidPressure, queue_size=100)
        nmea_pub = rospy.Publisher("gps/nmea_sentence", NmeaSentence, queue_size=100)
        wait_for(lambda: imu_pub.get_num_connections() > 0 and p_pub.get_num_connections() > 0 and
                 nmea_pub.get_num_connections() > 0, 20.0)

        lat0, lon0 = 50.0614, 19.9366
        state = {"bad": None}

        def tick(k):
            bad = state["bad"]
            now = rospy.Time.now()
            m = Imu()
            m.header.stamp, m.header.frame_id = now, "imu_link"
            m.orientation_covariance[0] = -1.0
            a, w = [0.0, 0.0, G], [0.0, 0.0, 0.0]
            if bad == "imu NaN":
                a[0] = NAN if k % 2 else a[0]
                w[2] = NAN if k % 2 == 0 else w[2]
            elif bad == "imu Inf":
                a[2] = INF
                w[0] = -INF if k % 3 == 0 else 0.0
            elif bad == "imu zeros":
                a = [0.0, 0.0, 0.0]
            elif bad == "accel clipped +-16 g":
                a = [16 * G if k % 2 else -16 * G, 16 * G, 16 * G]   # the ADXL345 clipped on every axis
            m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = a
            m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = w
            for i in (0, 4, 8):
                m.linear_acceleration_covariance[i] = 0.04 ** 2
                m.angular_velocity_covariance[i] = 0.007 ** 2
            imu_pub.publish(m)
            if k % 2 == 0:
                mm = MagneticField()
                mm.header = m.header
                f = list(FIELD_T)
                if bad == "magnet 10x":
                    f = [10 * f[0] + 3e-4, 10 * f[1] - 2e-4, 10 * f[2]]
                elif bad == "mag NaN":
                    f[1] = NAN
                elif bad == "imu zeros":
                    f = [0.0, 0.0, 0.0]
                mm.magnetic_field.x, mm.magnetic_field.y, mm.magnetic_field.z = f
                mag_pub.publish(mm)
            if k % 5 == 0:
                p = FluidPressure()
                p.header.stamp, p.header.frame_id = now, "imu_link"
                p.fluid_pressure = {"pressure NaN": NAN, "pressure Inf": INF, "pressure 0": 0.0}.get(bad, P0_PA)
                p.variance = 9.0
                p_pub.publish(p)
            if k % 100 == 0:
                lat, lon, alt, hdop = lat0, lon0, 220.0, 1.2
                if bad == "GPS 1 km jump":
                    lat += 1000.0 / 111320.0
                elif bad == "GPS up 1 km":
                    alt += 1000.0
                elif bad == "HDOP 99.9":
                    hdop = 99.9
                t = now.to_sec()
                for s in (gga(t, lat, lon, alt, hdop), rmc(t, lat, lon)):
                    n = NmeaSentence()
                    n.header.stamp, n.header.frame_id = now, "gps"
                    n.sentence = s
                    nmea_pub.publish(n)

        k = [0]

        def run(seconds):
            rate = rospy.Rate(100)
            end = time.time() + seconds
            while time.time() < end and not rospy.is_shutdown():
                tick(k[0])
                k[0] += 1
                rate.sleep()

        run(20.0)  # align, barometer reference, GPS fixes: the altitude settles
        self.assertTrue(out["imu/data"] and out["altitude"] and out["gps/fix"] and out["odometry/filtered"],
                        "no output: %s" % {t: len(v) for t, v in out.items()})

        def position(m):
            p = m.pose.pose.position
            return (p.x, p.y, p.z)
        results = []
        for name, seconds in PHASES:
            with lock:
                q_before = out["imu/data"][-1][1].orientation
                alt_before = out["altitude"][-1][1].altitude_msl_m
                pos_before = position(out["odometry/filtered"][-1][1])
                t0 = time.time()
                diag_before = dict(baro_diag)
            state["bad"] = name
            run(seconds)
            state["bad"] = None
            run(2.0)
            with lock:
                during = [m for t, m in out["imu/data"] if t > t0]
                alts = [m.altitude_msl_m for t, m in out["altitude"] if t > t0]
                fixes = [m for t, m in out["gps/fix"] if t0 < t < t0 + seconds + 0.5]
                odoms = [position(m) for t, m in out["odometry/filtered"] if t > t0]
                warned = [(n, w) for t, n, w in warnings if t > t0]
                diag_after = dict(baro_diag)
            turn = max([quat_angle_deg(q_before, m.orientation) for m in during] or [0.0])
            alt_move = max([abs(a - alt_before) for a in alts] or [0.0])
            counts = {key: int(float(diag_after.get(key, 0))) - int(float(diag_before.get(key, 0)))
                      for key in ("rejected_pressure", "gps_fixes_gated", "rejected_gps")}
            nav_move = max([math.dist(pos_before, p) for p in odoms] or [0.0])
            results.append((name, turn, alt_move, len(during), len(alts), warned, counts, fixes, nav_move, len(odoms)))
            print("%-22s altitude before %.2f m; AHRS moved %.2f deg (%d outputs), altitude moved %.2f m (%d outputs), "
                  "navigation moved %.2f m (%d outputs), baro counters %s, warnings %s" %
                  (name, alt_before, turn, len(during), alt_move, len(alts), nav_move, len(odoms), counts,
                   sorted(set((n, w[:60]) for n, w in warned))), flush=True)

        self.assertEqual(problems[:5], [], "non-finite values in the outputs")
        for name, turn, alt_move, n_imu, n_alt, warned, counts, fixes, nav_move, n_nav in results:
            self.assertGreater(n_imu, 50, "%s: the AHRS stopped publishing" % name)
            self.assertGreater(n_nav, 20, "%s: the navigation filter stopped publishing" % name)
            # A still board: bad input must not move the navigation solution (before the
            # filter dropped all-zero and clipped accelerometer samples, 2 s of either
            # threw it 55 m and 1.3 km off, and it never came back).
            self.assertLess(nav_move, 5.0, "%s: the navigation position moved %.2f m" % (name, nav_move))
            self.assertGreater(n_alt, 10, "%s: the altitude stopped publishing" % name)
            self.assertLess(turn, 3.0, "%s: the AHRS orientation moved %.2f deg" % (name, turn))
            self.assertLess(alt_move, 2.0, "%s: the altitude moved %.2f m" % (name, alt_move))
            by_node = {}
            for n, _ in warned:
                by_node[n] = by_node.get(n, 0) + 1
            for n, c in by_node.items():
                self.assertLessEqual(c, 6, "%s: %s warned %d times (not throttled)" % (name, n, c))
            if name in ("imu NaN", "imu Inf", "mag NaN", "accel clipped +-16 g", "magnet 10x"):
                self.assertIn("/ahrs", by_node, "%s: no warning from the AHRS" % name)
            if name.startswith("pressure"):
                self.assertIn("/baro_altitude", by_node, "%s: no warning from baro_altitude" % name)
                self.assertGreater(counts["rejected_pressure"], 0, name)
            if name == "GPS up 1 km":
                self.assertGreater(counts["gps_fixes_gated"] + counts["rejected_gps"], 0, name)
            if name == "HDOP 99.9":
                self.assertTrue(fixes, "no gps/fix during the HDOP burst")
                sigma = math.sqrt(max(f.position_covariance[0] for f in fixes))
                self.assertGreater(sigma, 99.9 * 4.0 / math.sqrt(2) * 0.9, "covariance hides HDOP 99.9")
            if name == "GPS 1 km jump":
                self.assertTrue(fixes, "no gps/fix during the jump")
                # The bridge converts, it does not judge: the jump is visible and its
                # covariance is the normal one (the navigation filter gates it).
                self.assertTrue(any(abs(f.latitude - 50.0614) > 0.008 for f in fixes))
        with lock:
            history = int(float(nav_diag.get("history entries", -1)))
        self.assertGreaterEqual(history, 0, "navigation diagnostics without 'history entries'")
        self.assertLessEqual(history, 8192)


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "faults_bad_values", BadValues)
