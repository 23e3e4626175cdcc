#!/usr/bin/python3
"""rostest: baro_altitude_node turns pressure + GPS into Altitude, and says its source.

Publishes a constant pressure (the start level, 300 m MSL by ~reference_altitude_m)
at 20 Hz and GPS fixes at 5 Hz at 300 m MSL (340 m ellipsoidal, geoid 40 m), then
a NaN pressure, then stops the GPS; checks the outputs along the way.
"""
import math
import threading
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import FluidPressure, NavSatFix, NavSatStatus, Temperature

from imu_stack_msgs.msg import Altitude


class NodeTest(unittest.TestCase):
    def setUp(self):
        self.fused, self.baro, self.diag = [], [], []
        self.lock = threading.Lock()
        rospy.Subscriber("altitude", Altitude, lambda m: self._add(self.fused, m))
        rospy.Subscriber("altitude/baro", Altitude, lambda m: self._add(self.baro, m))
        rospy.Subscriber("/diagnostics", DiagnosticArray, lambda m: self._add(self.diag, m))
        self.p_pub = rospy.Publisher("pressure", FluidPressure, queue_size=50)
        self.t_pub = rospy.Publisher("temperature", Temperature, queue_size=50)
        self.g_pub = rospy.Publisher("gps/fix", NavSatFix, queue_size=10)
        rospy.sleep(1.0)

    def _add(self, store, m):
        with self.lock:
            store.append(m)

    def run_for(self, seconds, gps=True, pressure=100000.0):
        rate = rospy.Rate(20)
        end = rospy.Time.now() + rospy.Duration(seconds)
        k = 0
        while rospy.Time.now() < end and not rospy.is_shutdown():
            now = rospy.Time.now()
            p = FluidPressure()
            p.header.stamp, p.header.frame_id = now, "imu_link"
            p.fluid_pressure, p.variance = pressure, 9.0
            self.p_pub.publish(p)
            t = Temperature()
            t.header.stamp, t.temperature = now, 25.0
            self.t_pub.publish(t)
            if gps and k % 4 == 0:
                f = NavSatFix()
                f.header.stamp, f.header.frame_id = now, "gps"
                f.status.status = NavSatStatus.STATUS_FIX
                f.latitude, f.longitude, f.altitude = 50.0, 19.9, 340.0 + (0.5 if k % 8 else -0.5)
                f.position_covariance = [4.0, 0, 0, 0, 4.0, 0, 0, 0, 9.0]
                f.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
                self.g_pub.publish(f)
            k += 1
            rate.sleep()

    def test_altitude_sources_and_values(self):
        self.run_for(6.0)
        with self.lock:
            self.assertGreater(len(self.fused), 40)
            self.assertGreater(len(self.baro), 40)
            last = self.fused[-1]
        self.assertEqual(last.source, Altitude.SOURCE_BLEND)
        self.assertAlmostEqual(last.altitude_msl_m, 300.0, delta=1.0)
        self.assertAlmostEqual(last.altitude_relative_m, 0.0, delta=1.0)
        self.assertGreater(last.altitude_msl_variance_m2, 0.0)
        self.assertEqual(self.baro[-1].source, Altitude.SOURCE_BARO_ONLY)

        # A NaN pressure never comes out as NaN.
        n = len(self.fused)
        self.run_for(0.5, pressure=float("nan"))
        self.run_for(0.5)
        with self.lock:
            for m in self.fused[n:]:
                self.assertTrue(math.isfinite(m.altitude_msl_m))

        # GPS lost: barometer only (after ~gps_timeout_s).
        self.run_for(4.0, gps=False)
        with self.lock:
            last = self.fused[-1]
        self.assertEqual(last.source, Altitude.SOURCE_BARO_ONLY)
        self.assertAlmostEqual(last.altitude_msl_m, 300.0, delta=1.0)

        # Diagnostics name the source and count the rejected pressure.
        deadline = rospy.Time.now() + rospy.Duration(3.0)
        found = None
        while rospy.Time.now() < deadline and found is None:
            with self.lock:
                for arr in reversed(self.diag):
                    for st in arr.status:
                        if "altitude" in st.name:
                            found = st
                            break
                    if found:
                        break
            rospy.sleep(0.2)
        self.assertIsNotNone(found, "no diagnostics from baro_altitude")
        values = {kv.key: kv.value for kv in found.values}
        self.assertIn("source", values)
        self.assertGreaterEqual(int(values["rejected_pressure"]), 1)


if __name__ == "__main__":
    rospy.init_node("test_baro_altitude_node")
    rostest.rosrun("baro_altitude", "baro_altitude_node", NodeTest)
