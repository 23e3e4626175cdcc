#!/usr/bin/python3
"""rostest (no other node needed): scripts/report on small generated bags.

A 30 s synthetic flight (a climbing circle) is written with every topic of the stack and
the virtual board's truth, each estimate off the truth by a known amount: imu/data 1 deg
of roll, altitude/baro 1.5 m high, gps/fix with a fixed-seed noise, odometry/naive
drifting by 0.5 * 0.2 m/s^2 * t^2, the accelerometer measuring gravity alone and the
magnetometer the field of a 6 deg declination. The report must draw all eight figures,
write summary.json, report.md and index.html, and find those amounts again. A second bag
with only imu/data_raw and imu/mag must give the raw-angle figures and say, on the page,
what is missing. The angle math is checked on its own against demo_summary.euler_xyz.
"""
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np
import rosbag
import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Quaternion, TwistStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, Imu, MagneticField, NavSatFix, NavSatStatus, Temperature
from std_msgs.msg import UInt64

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, "..", ".."))
SCRIPTS = os.path.join(TOP, "scripts")
sys.path.insert(0, SCRIPTS)
import demo_summary  # noqa: E402
import report_angles  # noqa: E402
import report_geo  # noqa: E402

try:
    from imu_stack_msgs.msg import Altitude
except ImportError:  # the message package is not built: the bag goes without altitude
    Altitude = None

PKG = "imu_stack_tests"
T0 = 1000.0
DURATION_S = 30.0
DATUM = (50.0681, 19.9125, 290.0)      # ellipsoidal; MSL = 250 m with the default 40 m geoid
RADIUS_M, SPEED_MPS = 40.0, 10.0
DECLINATION = math.radians(6.0)
FIELD_ENU_T = np.array([math.sin(DECLINATION), math.cos(DECLINATION), 0.0]) * 18e-6 + [0, 0, -45e-6]
NAIVE_ACCEL_MPS2 = 0.2
ROLL_OFFSET_DEG = 1.0
BARO_BIAS_M = 1.5


def quat_rpy(roll, pitch, yaw):
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def truth_at(t):
    """Position (map ENU), roll/pitch/yaw of the synthetic flight at t s from the start."""
    w = SPEED_MPS / RADIUS_M
    p = np.array([RADIUS_M * math.sin(w * t), RADIUS_M * (1 - math.cos(w * t)), 0.5 * t])
    return p, (0.3 * math.sin(0.5 * t), 0.1 * math.sin(0.3 * t), (w * t + math.pi) % (2 * math.pi) - math.pi)


def ros_quat(q):
    return Quaternion(q[1], q[2], q[3], q[0])


def stamp(t):
    return rospy.Time.from_sec(T0 + t)


def write_full_bag(path):
    rng = random.Random(11)
    with rosbag.Bag(path, "w") as bag:
        def put(topic, msg, t):
            bag.write(topic, msg, stamp(t))

        n = int(DURATION_S * 100)
        for i in range(n):                       # 100 Hz: IMU, AHRS
            t = i / 100.0
            p, (roll, pitch, yaw) = truth_at(t)
            q = quat_rpy(roll, pitch, yaw)
            qb = np.array([q])
            raw = Imu()
            raw.header.stamp, raw.header.frame_id = stamp(t), "imu_link"
            f = demo_summary.rotate(demo_summary.quat_conj(qb), np.array([[0, 0, 9.81]]))[0]
            f += [rng.gauss(0, 0.05) for _ in range(3)]
            raw.linear_acceleration.x, raw.linear_acceleration.y, raw.linear_acceleration.z = f
            raw.orientation_covariance[0] = -1
            put("/imu/data_raw", raw, t)
            imu = Imu()
            imu.header = raw.header
            imu.orientation = ros_quat(quat_rpy(roll + math.radians(ROLL_OFFSET_DEG), pitch, yaw))
            put("/imu/data", imu, t)
            if i % 2 == 0:                       # 50 Hz: magnetometer, odometry, truth
                m = MagneticField()
                m.header = raw.header
                b = demo_summary.rotate(demo_summary.quat_conj(qb), FIELD_ENU_T[None, :])[0]
                m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z = b + [rng.gauss(0, 2e-7) for _ in range(3)]
                put("/imu/mag", m, t)
                for topic, pos in (("/virtual_board/truth", p), ("/odometry/filtered", p + [0.3, -0.2, 0.1]),
                                   ("/odometry/naive", p + [0.5 * NAIVE_ACCEL_MPS2 * t * t, 0, 0])):
                    o = Odometry()
                    o.header.stamp, o.header.frame_id, o.child_frame_id = stamp(t), "map", "base_link"
                    o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z = pos
                    o.pose.pose.orientation = ros_quat(q)
                    put(topic, o, t)
            if i % 4 == 0:                       # 25 Hz: barometer and altitudes
                msl = DATUM[2] - 40.0 + p[2]
                fp = FluidPressure()
                fp.header = raw.header
                fp.fluid_pressure = 101325.0 * (1 - msl / 44330.77) ** (1 / 0.190263)
                put("/pressure", fp, t)
                if Altitude is not None:
                    for topic, a in (("/altitude/baro", msl + BARO_BIAS_M), ("/altitude", msl + 0.2)):
                        alt = Altitude()
                        alt.header.stamp = stamp(t)
                        alt.altitude_msl_m = a
                        put(topic, alt, t)
            if i % 10 == 0:                      # 10 Hz: truth fix and fused fix
                for topic, pos in (("/virtual_board/truth_fix", p), ("/gps/filtered", p + [0.3, -0.2, 0.1])):
                    fx = NavSatFix()
                    fx.header.stamp, fx.header.frame_id = stamp(t), "base_link"
                    fx.status.status = NavSatStatus.STATUS_FIX
                    fx.latitude, fx.longitude, fx.altitude = report_geo.enu_to_geodetic(pos, *DATUM)
                    put(topic, fx, t)
            if i % 100 == 0:                     # 1 Hz: GPS, temperature, diagnostics
                fx = NavSatFix()
                fx.header.stamp, fx.header.frame_id = stamp(t), "gps"
                fx.status.status = NavSatStatus.STATUS_FIX
                noisy = p + [rng.gauss(0, 2.0), rng.gauss(0, 2.0), rng.gauss(0, 3.0)]
                fx.latitude, fx.longitude, fx.altitude = report_geo.enu_to_geodetic(noisy, *DATUM)
                fx.position_covariance = [4, 0, 0, 0, 4, 0, 0, 0, 9]
                put("/gps/fix", fx, t)
                v = TwistStamped()
                v.header.stamp = stamp(t)
                put("/gps/vel", v, t)
                tm = Temperature()
                tm.header.stamp, tm.temperature = stamp(t), 25.0
                put("/temperature", tm, t)
                d = DiagnosticArray()
                d.header.stamp = stamp(t)
                k = i // 100
                d.status = [DiagnosticStatus(name="board_driver: frames", values=[
                    KeyValue("frames decoded", str(k * 190)), KeyValue("frames dropped", str(k // 10)),
                    KeyValue("samples lost", "0"), KeyValue("checksum errors", str(k // 10))])]
                put("/diagnostics", d, t)
        put("/virtual_board/frames_sent", UInt64(int(DURATION_S) * 190), DURATION_S)


def write_raw_bag(path):
    rng = random.Random(5)
    with rosbag.Bag(path, "w") as bag:
        for i in range(500):
            t = i / 100.0
            raw = Imu()
            raw.header.stamp, raw.header.frame_id = stamp(t), "imu_link"
            raw.linear_acceleration.z = 9.81 + rng.gauss(0, 0.05)
            raw.orientation_covariance[0] = -1
            bag.write("/imu/data_raw", raw, stamp(t))
            m = MagneticField()
            m.header = raw.header
            m.magnetic_field.y, m.magnetic_field.z = 18e-6, -45e-6
            bag.write("/imu/mag", m, stamp(t))


def run_report(bag, out, *extra):
    started = time.time()
    proc = subprocess.run(["/usr/bin/python3", os.path.join(SCRIPTS, "report"), bag, "--out", out] + list(extra),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, timeout=600)
    return proc, time.time() - started


class AngleMath(unittest.TestCase):
    def test_raw_angles_invert_the_rotation(self):
        rng = np.random.RandomState(1)
        e = np.stack([rng.uniform(-3, 3, 500), rng.uniform(-1.4, 1.4, 500), rng.uniform(-3, 3, 500)], 1)
        q = np.array([quat_rpy(*row) for row in e])
        np.testing.assert_allclose(report_angles.wrap(demo_summary.euler_xyz(q) - e), 0, atol=1e-9)
        f = demo_summary.rotate(demo_summary.quat_conj(q), np.tile([0, 0, 9.81], (500, 1)))
        b = demo_summary.rotate(demo_summary.quat_conj(q), np.tile(FIELD_ENU_T, (500, 1)))
        roll, pitch = report_angles.roll_pitch_from_accel(f)
        yaw = report_angles.tilt_compensated_yaw(b, roll, pitch, DECLINATION)
        np.testing.assert_allclose(report_angles.wrap(np.stack([roll, pitch, yaw], 1) - e), 0, atol=1e-9)
        # Without the declination the heading is off by exactly that much.
        yaw0 = report_angles.tilt_compensated_yaw(b, roll, pitch, 0.0)
        np.testing.assert_allclose(report_angles.wrap(yaw0 - e[:, 2]), DECLINATION, atol=1e-9)

    def test_geodetic_round_trip(self):
        enu = report_geo.geodetic_to_enu(*report_geo.enu_to_geodetic([1500.0, -800.0, 120.0], *DATUM), *DATUM)
        np.testing.assert_allclose(enu, [1500.0, -800.0, 120.0], atol=1e-6)


class ReportOnBags(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="report_test_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_full_bag(self):
        bag = os.path.join(self.tmp, "full.bag")
        out = os.path.join(self.tmp, "full_report")
        write_full_bag(bag)
        proc, seconds = run_report(bag, out, "--declination-deg", "6")
        self.assertEqual(proc.returncode, 0, proc.stdout)
        names = ["orientation_roll.png", "orientation_pitch.png", "orientation_yaw.png", "altitude.png",
                 "track.png", "naive_drift.png", "rates.png", "counters.png"]
        for name in names + ["summary.json", "index.html", "report.md"]:
            path = os.path.join(out, name)
            self.assertTrue(os.path.isfile(path) and os.path.getsize(path) > 1000 or name.endswith(".md"),
                            "%s missing or tiny\n%s" % (name, proc.stdout))
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        self.assertEqual(s["skipped"], {})
        o = s["orientation_rmse_deg"]
        self.assertAlmostEqual(o["roll"], ROLL_OFFSET_DEG, delta=0.05)
        self.assertLess(o["pitch"], 0.05)
        self.assertLess(o["yaw"], 0.05)
        raw = s["raw_orientation_rmse_deg"]   # gravity-only accelerometer: noise level only
        for axis in ("roll", "pitch", "yaw"):
            self.assertLess(raw[axis], 1.5, raw)
            self.assertGreater(raw[axis], 0.01, raw)
        if Altitude is not None:
            self.assertAlmostEqual(s["altitude_rmse_m"]["baro"], BARO_BIAS_M, delta=0.05)
            self.assertAlmostEqual(s["altitude_rmse_m"]["fused"], 0.2, delta=0.05)
        self.assertAlmostEqual(s["altitude_figures_m"]["gps_rmse_m"], 3.0, delta=1.5)
        self.assertAlmostEqual(s["position_rmse_m"]["fused"], math.sqrt(0.14), delta=0.05)
        self.assertGreater(s["position_rmse_m"]["gps"], 1.5)
        self.assertLess(s["position_rmse_m"]["gps"], 6.0)
        nd = s["naive_drift_m"]
        self.assertEqual(nd["reference"], "truth")
        self.assertAlmostEqual(nd["after_10s_m"], 0.5 * NAIVE_ACCEL_MPS2 * 100, delta=0.3)
        self.assertAlmostEqual(nd["time_to_10m_s"], math.sqrt(2 * 10 / NAIVE_ACCEL_MPS2), delta=0.1)
        self.assertIsNone(nd["after_60s_m"])   # the bag is 30 s long
        rates = s["rates_hz"]
        self.assertAlmostEqual(rates["/imu/data_raw"]["mean_hz"], 100.0, delta=0.5)
        self.assertAlmostEqual(rates["/imu/mag"]["mean_hz"], 50.0, delta=0.5)
        self.assertAlmostEqual(rates["/gps/fix"]["mean_hz"], 1.0, delta=0.05)
        self.assertEqual(s["driver_counters"]["frames decoded"], 29 * 190)
        self.assertEqual(s["frames"]["sent"], 30 * 190)
        self.assertGreater(s["track"]["fused_path_length_m"], SPEED_MPS * 29)
        page = open(os.path.join(out, "index.html")).read()
        for name in names:
            self.assertIn('<img src="%s"' % name, page)
        self.assertIn("orientation RMSE vs truth, filtered", page)
        self.assertNotIn("Not drawn", page)
        print("report on a %.0f s synthetic bag: %.1f s wall (%.1f s in the script)" %
              (DURATION_S, seconds, s["report_seconds"]))

    def test_raw_only_bag_says_what_is_missing(self):
        bag = os.path.join(self.tmp, "raw.bag")
        out = os.path.join(self.tmp, "raw_report")
        write_raw_bag(bag)
        proc, _ = run_report(bag, out)
        self.assertEqual(proc.returncode, 0, proc.stdout)
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        self.assertEqual(sorted(s["figures"]), ["pitch", "rates", "roll", "yaw"])
        self.assertEqual(sorted(s["skipped"]), ["altitude", "counters", "naive", "track"])
        self.assertIn("GPS fixes (gps/fix)", s["missing_topics"])
        self.assertIsNone(s.get("orientation_rmse_deg"))
        page = open(os.path.join(out, "index.html")).read()
        self.assertIn("Not drawn: no naive integration", page)
        self.assertIn("Not in the bag:", page)
        self.assertTrue(os.path.isfile(os.path.join(out, "orientation_roll.png")))

    def test_unreadable_bag_fails_clearly(self):
        bag = os.path.join(self.tmp, "broken.bag")
        with open(bag, "w") as f:
            f.write("not a bag")
        proc, _ = run_report(bag, os.path.join(self.tmp, "broken_report"))
        self.assertEqual(proc.returncode, 1)
        self.assertIn("cannot read", proc.stdout)


def Suite():
    load = unittest.TestLoader().loadTestsFromTestCase
    return unittest.TestSuite([load(AngleMath), load(ReportOnBags)])


if __name__ == "__main__":
    import rostest
    rostest.rosrun(PKG, "report_bag", "__main__.Suite")
