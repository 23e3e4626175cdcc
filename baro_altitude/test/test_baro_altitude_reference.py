#!/usr/bin/python3
"""rostest: baro_altitude_node's ~set_reference moves the altitude where it is told.

A constant pressure (100000 Pa) at 20 Hz from a thread, GPS fixes at 5 Hz (600 m MSL:
640 m ellipsoidal, geoid 40 m) once switched on. Started at 300 m by
~reference_altitude_m; re-referenced to a known altitude, to a QNH and to the GPS, with
the bad requests refused, each with its reason, and nothing moved by them.
"""
import math
import threading
import unittest

import rospy
import rostest
from sensor_msgs.msg import FluidPressure, NavSatFix, NavSatStatus, Temperature

from imu_stack_msgs.msg import Altitude
from imu_stack_msgs.srv import SetReference

PRESSURE_PA = 100000.0


def isa_altitude(p, qnh):
    # ISA troposphere, as the node (isa_atmosphere.h): 288.15 K, 6.5 K/km.
    return 288.15 / 0.0065 * (1.0 - (p / qnh) ** (8.31432 * 0.0065 / (9.80665 * 0.0289644)))


class ReferenceTest(unittest.TestCase):
    def setUp(self):
        self.fused = []
        self.lock = threading.Lock()
        self.gps_on = False
        rospy.Subscriber("altitude", Altitude, self._add)
        self.p_pub = rospy.Publisher("pressure", FluidPressure, queue_size=50)
        self.t_pub = rospy.Publisher("temperature", Temperature, queue_size=50)
        self.g_pub = rospy.Publisher("gps/fix", NavSatFix, queue_size=10)
        rospy.wait_for_service("baro_altitude/set_reference", 10.0)
        self.srv = rospy.ServiceProxy("baro_altitude/set_reference", SetReference)
        self.stop = False
        self.feeder = threading.Thread(target=self._feed)
        self.feeder.start()

    def tearDown(self):
        self.stop = True
        self.feeder.join()

    def _add(self, m):
        with self.lock:
            self.fused.append(m)

    def _feed(self):
        rate = rospy.Rate(20)
        k = 0
        while not self.stop and not rospy.is_shutdown():
            now = rospy.Time.now()
            p = FluidPressure()
            p.header.stamp, p.header.frame_id = now, "imu_link"
            p.fluid_pressure, p.variance = PRESSURE_PA, 9.0
            self.p_pub.publish(p)
            t = Temperature()
            t.header.stamp, t.temperature = now, 25.0
            self.t_pub.publish(t)
            if self.gps_on and k % 4 == 0:
                f = NavSatFix()
                f.header.stamp, f.header.frame_id = now, "gps"
                f.status.status = NavSatStatus.STATUS_FIX
                f.latitude, f.longitude, f.altitude = 50.0, 19.9, 640.0
                f.position_covariance = [4.0, 0, 0, 0, 4.0, 0, 0, 0, 9.0]
                f.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
                self.g_pub.publish(f)
            k += 1
            rate.sleep()

    def altitude_after(self, seconds):
        """The last fused altitude after `seconds` of data, with all those since finite."""
        with self.lock:
            n = len(self.fused)
        rospy.sleep(seconds)
        with self.lock:
            new = self.fused[n:]
        self.assertGreater(len(new), 0, "no altitude output")
        for m in new:
            self.assertTrue(math.isfinite(m.altitude_msl_m) and math.isfinite(m.altitude_msl_variance_m2))
        return new[-1].altitude_msl_m

    def refused(self, mode, value, why):
        r = self.srv(mode, value)
        self.assertFalse(r.success, "%s %r accepted" % (mode, value))
        self.assertIn(why, r.message)

    def test_set_reference(self):
        self.assertAlmostEqual(self.altitude_after(2.5), 300.0, delta=0.3)

        # Refused, each with its reason; the altitude stays where it was.
        self.refused("gps", 0.0, "no GPS fix")
        self.refused("sea_level", 0.0, "mode must be")
        self.refused("known_altitude", float("nan"), "NaN")
        self.refused("known_altitude", 20000.0, "outside")
        self.refused("qnh", 1013.25, "not hPa")
        self.refused("qnh", float("inf"), "NaN or infinite")
        self.assertAlmostEqual(self.altitude_after(0.5), 300.0, delta=0.3)

        # A known altitude: the same pressure is now 512 m MSL.
        r = self.srv("known_altitude", 512.0)
        self.assertTrue(r.success, r.message)
        self.assertAlmostEqual(self.altitude_after(2.0), 512.0, delta=0.3)

        # A QNH: the ISA altitude of the pressure against it.
        qnh = 101325.0
        r = self.srv("qnh", qnh)
        self.assertTrue(r.success, r.message)
        self.assertAlmostEqual(self.altitude_after(2.0), isa_altitude(PRESSURE_PA, qnh), delta=0.5)

        # The GPS: the mean of the next fixes' MSL altitude (640 - 40 m).
        self.gps_on = True
        rospy.sleep(1.0)
        r = self.srv("gps", 0.0)
        self.assertTrue(r.success, r.message)
        self.assertAlmostEqual(self.altitude_after(5.0), 600.0, delta=1.0)


if __name__ == "__main__":
    rospy.init_node("test_baro_altitude_reference")
    rostest.rosrun("baro_altitude", "test_baro_altitude_reference", ReferenceTest)
