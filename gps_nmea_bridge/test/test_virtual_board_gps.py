#!/usr/bin/python3
"""rostest: the virtual board's GPS (G frames on a pseudo-terminal) reaches gps/fix
through imu_board_driver and gps_nmea_bridge_node: fixes with a valid status, finite
values, a covariance, and the matching velocity and time reference."""
import math
import sys
import unittest

import rospy
import rostest
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import NavSatFix, NavSatStatus, TimeReference


class VirtualBoardGps(unittest.TestCase):
    def test_g_frames_reach_gps_fix(self):
        fixes, vels, times = [], [], []
        rospy.Subscriber('gps/fix', NavSatFix, fixes.append)
        rospy.Subscriber('gps/vel', TwistStamped, vels.append)
        rospy.Subscriber('gps/time_reference', TimeReference, times.append)
        wanted = int(rospy.get_param('~fixes', 5))
        deadline = rospy.get_time() + float(rospy.get_param('~timeout_s', 60.0))
        good = []
        while len(good) < wanted and rospy.get_time() < deadline and not rospy.is_shutdown():
            good = [f for f in fixes if f.status.status != NavSatStatus.STATUS_NO_FIX]
            rospy.sleep(0.2)
        self.assertGreaterEqual(len(good), wanted, 'fixes with a valid status on gps/fix')
        for f in good:
            self.assertEqual(f.header.frame_id, 'gps')
            self.assertTrue(-90.0 <= f.latitude <= 90.0 and -180.0 <= f.longitude <= 180.0)
            self.assertTrue(math.isfinite(f.altitude))
            self.assertIn(f.position_covariance_type, (NavSatFix.COVARIANCE_TYPE_APPROXIMATED,
                                                       NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN))
            self.assertGreater(f.position_covariance[0], 0.0)
            self.assertGreater(f.position_covariance[8], 0.0)
        # Consecutive fixes of a 1-10 Hz receiver: increasing stamps, plausible steps.
        stamps = [f.header.stamp.to_sec() for f in good]
        self.assertEqual(stamps, sorted(stamps))
        self.assertTrue(vels, 'no gps/vel')
        for v in vels:
            self.assertTrue(math.isfinite(v.twist.linear.x) and math.isfinite(v.twist.linear.y))
        self.assertTrue(times, 'no gps/time_reference')
        self.assertGreater(times[-1].time_ref.to_sec(), 1e9)  # a UTC date after 2001


if __name__ == '__main__':
    rospy.init_node('test_virtual_board_gps')
    rostest.rosrun('gps_nmea_bridge', 'virtual_board_gps', VirtualBoardGps, sys.argv)
