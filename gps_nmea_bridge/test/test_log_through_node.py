#!/usr/bin/python3
"""rostest: a log played through gps_nmea_bridge_node (by nmea_log_player) gives the
same fixes as nmea_dump on the same log: count, position, ellipsoidal altitude, status,
and velocity where speed and course are known."""
import calendar
import json
import math
import os
import subprocess
import sys
import time
import unittest

import rospkg
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import NavSatFix, NavSatStatus


def dump(log):
    script = os.path.join(rospkg.RosPack().get_path('gps_nmea_bridge'), 'scripts', 'nmea_dump')
    out = subprocess.run([script, log], check=True, capture_output=True, text=True).stdout
    lines = out.strip().split('\n')
    return [json.loads(l) for l in lines[:-1]], json.loads(lines[-1])


def skip(test, reason):
    """Skips `test`, marked for scripts/test_summary.py (rosunit records a skip as a pass)."""
    print("SKIPPED %s: %s" % (test._testMethodName, reason))
    test.skipTest(reason)


class LogThroughNode(unittest.TestCase):
    def test_same_fixes_as_nmea_dump(self):
        log = rospy.get_param('~log')
        if not os.path.exists(log):
            skip(self, 'no data: %s (set IMU_STACK_DATA_DIR)' % log)
        expected, counters = dump(log)
        self.assertGreater(len(expected), 10)
        fixes, vels, diags = [], [], []
        rospy.Subscriber('gps/fix', NavSatFix, fixes.append)
        rospy.Subscriber('gps/vel', TwistStamped, vels.append)
        rospy.Subscriber('/diagnostics', DiagnosticArray, diags.append)
        use_gnss_time = bool(rospy.get_param('~use_gnss_time', False))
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
        if use_gnss_time:
            # Stamps are the receiver's UTC time where it said date and time.
            for got, want in zip(fixes, expected):
                if want['time'] is None:
                    continue
                whole, frac = want['time'][:-1].split('.')
                utc = calendar.timegm(time.strptime(whole, '%Y-%m-%dT%H:%M:%S')) + float('0.' + frac)
                self.assertAlmostEqual(got.header.stamp.to_sec(), utc, places=3)
        else:
            # The player stamps each sentence when it publishes; a fix carries the
            # stamp of its epoch's first sentence, so they increase.
            stamps = [f.header.stamp.to_sec() for f in fixes]
            self.assertEqual(stamps, sorted(stamps))

        # Diagnostics count what nmea_dump counted.
        def diag_value(key):
            for array in reversed(diags):
                for status in array.status:
                    if 'GPS' in status.name:
                        for kv in status.values:
                            if kv.key == key:
                                return kv.value
            return None
        deadline = rospy.get_time() + 5.0
        while diag_value('sentences') != str(counters['sentences']) and rospy.get_time() < deadline:
            rospy.sleep(0.2)
        self.assertEqual(diag_value('sentences'), str(counters['sentences']))
        self.assertEqual(diag_value('bad checksum'), str(counters['bad_checksum']))
        self.assertEqual(diag_value('epochs'), str(counters['epochs']))


if __name__ == '__main__':
    rospy.init_node('test_log_through_node')
    rostest.rosrun('gps_nmea_bridge', 'log_through_node', LogThroughNode, sys.argv)
