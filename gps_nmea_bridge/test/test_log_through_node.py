#!/usr/bin/python3
"""rostest: a log played through gps_nmea_bridge_node (by nmea_log_player) gives the
same fixes as nmea_dump on the same log: count, position, ellipsoidal altitude, status,
and velocity where speed and course are known."""
import json
import math
import os
import subprocess
import sys
import unittest

import rospkg
import rospy
import rostest
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import NavSatFix, NavSatStatus


def dump(log):
    script = os.path.join(rospkg.RosPack().get_path('gps_nmea_bridge'), 'scripts', 'nmea_dump')
    out = subprocess.run([script, log], check=True, capture_output=True, text=True).stdout
    lines = out.strip().split('\n')
    return [json.loads(l) for l in lines[:-1]], json.loads(lines[-1])


class LogThroughNode(unittest.TestCase):
    def test_same_fixes_as_nmea_dump(self):
        log = rospy.get_param('~log')
        if not os.path.exists(log):
            self.skipTest('no data: %s (set IMU_STACK_DATA_DIR)' % log)
        expected, counters = dump(log)
        self.assertGreater(len(expected), 10)
        fixes, vels = [], []
        rospy.Subscriber('gps/fix', NavSatFix, fixes.append)
        rospy.Subscriber('gps/vel', TwistStamped, vels.append)
        timeout = rospy.get_time() + float(rospy.get_param('~timeout_s', 60.0))
        while len(fixes) < len(expected) and rospy.get_time() < timeout and not rospy.is_shutdown():
            rospy.sleep(0.1)
        rospy.sleep(0.5)  # anything extra would show up as a count mismatch
        self.assertEqual(len(fixes), len(expected), 'fixes from the node vs nmea_dump epochs')
        for got, want in zip(fixes, expected):
            self.assertEqual(got.header.frame_id, 'gps')
            if want['lat'] is None:
                self.assertEqual(got.status.status, NavSatStatus.STATUS_NO_FIX)
                self.assertTrue(math.isnan(got.latitude))
                continue
            self.assertNotEqual(got.status.status, NavSatStatus.STATUS_NO_FIX)
            self.assertAlmostEqual(got.latitude, want['lat'], places=9)
            self.assertAlmostEqual(got.longitude, want['lon'], places=9)
            if want['alt_ellipsoid'] is not None:
                self.assertAlmostEqual(got.altitude, want['alt_ellipsoid'], places=6)
            if want['sigma_lat_m'] is not None:
                self.assertEqual(got.position_covariance_type, NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN)
                self.assertAlmostEqual(got.position_covariance[4], want['sigma_lat_m'] ** 2, places=9)
                self.assertAlmostEqual(got.position_covariance[0], want['sigma_lon_m'] ** 2, places=9)
            elif want['hdop'] is not None:
                self.assertEqual(got.position_covariance_type, NavSatFix.COVARIANCE_TYPE_APPROXIMATED)
            else:
                self.assertEqual(got.position_covariance_type, NavSatFix.COVARIANCE_TYPE_UNKNOWN)
            self.assertTrue(all(math.isfinite(c) for c in got.position_covariance))
        with_velocity = [w for w in expected if w['speed_mps'] is not None and w['course_deg'] is not None
                         and w['lat'] is not None]
        self.assertEqual(len(vels), len(with_velocity))
        for got, want in zip(vels, with_velocity):
            course = math.radians(want['course_deg'])
            self.assertAlmostEqual(got.twist.linear.x, want['speed_mps'] * math.sin(course), places=9)
            self.assertAlmostEqual(got.twist.linear.y, want['speed_mps'] * math.cos(course), places=9)
        # Stamps: the player stamps each sentence when it publishes; a fix carries the
        # stamp of its epoch's first sentence, so they increase.
        stamps = [f.header.stamp.to_sec() for f in fixes]
        self.assertEqual(stamps, sorted(stamps))


if __name__ == '__main__':
    rospy.init_node('test_log_through_node')
    rostest.rosrun('gps_nmea_bridge', 'log_through_node', LogThroughNode, sys.argv)
