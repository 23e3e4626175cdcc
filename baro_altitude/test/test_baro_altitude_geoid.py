#!/usr/bin/python3
"""rostest: baro_altitude_node takes the geoid separation from gps/geoid_separation.

Pressure at the start level (300 m MSL by ~reference_altitude_m) and GPS fixes at
340 m ellipsoidal (geoid separation 40 m). Without a separation the fixes are not used
(barometer only, diagnostics say why); once gps_nmea_bridge's GeoidSeparation (40 m,
from the receiver) is there, they join the blend as 300 m MSL.
"""
import threading
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import FluidPressure, NavSatFix, NavSatStatus

from imu_stack_msgs.msg import Altitude
from imu_stack_msgs.msg import GeoidSeparation


class GeoidTest(unittest.TestCase):
    def setUp(self):
        self.fused, self.diag = [], []
        self.lock = threading.Lock()
        rospy.Subscriber("altitude", Altitude, lambda m: self._add(self.fused, m))
        rospy.Subscriber("/diagnostics", DiagnosticArray, lambda m: self._add(self.diag, m))
        self.p_pub = rospy.Publisher("pressure", FluidPressure, queue_size=50)
        self.g_pub = rospy.Publisher("gps/fix", NavSatFix, queue_size=10)
        self.n_pub = rospy.Publisher("gps/geoid_separation", GeoidSeparation, queue_size=1, latch=True)
        rospy.sleep(1.0)

    def _add(self, store, m):
        with self.lock:
            store.append(m)

    def run_for(self, seconds, geoid=None):
        rate = rospy.Rate(20)
        end = rospy.Time.now() + rospy.Duration(seconds)
        k = 0
        while rospy.Time.now() < end and not rospy.is_shutdown():
            now = rospy.Time.now()
            p = FluidPressure()
            p.header.stamp, p.header.frame_id = now, "imu_link"
            p.fluid_pressure, p.variance = 100000.0, 9.0
            self.p_pub.publish(p)
            if k % 4 == 0:
                f = NavSatFix()
                f.header.stamp, f.header.frame_id = now, "gps"
                f.status.status = NavSatStatus.STATUS_FIX
                f.latitude, f.longitude, f.altitude = 50.0, 19.9, 340.0
                f.position_covariance = [4.0, 0, 0, 0, 4.0, 0, 0, 0, 9.0]
                f.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
                if geoid is not None:
                    g = GeoidSeparation()
                    g.header = f.header
                    g.geoid_separation_m, g.source = geoid, GeoidSeparation.SOURCE_RECEIVER
                    self.n_pub.publish(g)
                self.g_pub.publish(f)
            k += 1
            rate.sleep()

    def last_diagnostics(self):
        deadline = rospy.Time.now() + rospy.Duration(3.0)
        while rospy.Time.now() < deadline:
            with self.lock:
                for arr in reversed(self.diag):
                    for st in arr.status:
                        if "altitude" in st.name:
                            return st
            rospy.sleep(0.2)
        return None

    def test_fixes_wait_for_the_geoid_separation(self):
        self.run_for(4.0)
        with self.lock:
            self.assertGreater(len(self.fused), 20)
            last = self.fused[-1]
        self.assertEqual(last.source, Altitude.SOURCE_BARO_ONLY)
        with self.lock:
            self.diag = []
        st = self.last_diagnostics()
        self.assertIsNotNone(st, "no diagnostics from baro_altitude")
        values = {kv.key: kv.value for kv in st.values}
        self.assertIn("no geoid separation", st.message)
        self.assertGreater(int(values["gps_fixes_without_geoid_separation"]), 5)

        self.run_for(4.0, geoid=40.0)
        with self.lock:
            last = self.fused[-1]
        self.assertEqual(last.source, Altitude.SOURCE_BLEND)
        self.assertAlmostEqual(last.altitude_msl_m, 300.0, delta=1.0)
        self.assertEqual(last.gps_rejected_count, 0)  # 340 - 40 agrees with the barometer
        with self.lock:
            self.diag = []
        st = self.last_diagnostics()
        values = {kv.key: kv.value for kv in st.values}
        self.assertAlmostEqual(float(values["geoid_separation_m"]), 40.0, delta=1e-6)
        self.assertIn("receiver", values["geoid_separation_source"])


if __name__ == "__main__":
    rospy.init_node("test_baro_altitude_geoid")
    rostest.rosrun("baro_altitude", "baro_altitude_geoid", GeoidTest)
