#!/usr/bin/python3
"""rostest checker for navigation_bag.test: while robot_localization_test1.bag plays
through navigation_node, odometry/filtered must be finite with a positive covariance and
gps/filtered must stay near the bag's GPS track (no divergence)."""
import math
import os
import sys
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from sensor_msgs.msg import NavSatFix

EARTH_RADIUS_M = 6371000.0


def horizontal_distance_m(lat1, lon1, lat2, lon2):
    # Equirectangular: exact enough over metres.
    x = math.radians(lon2 - lon1) * math.cos(math.radians(0.5 * (lat1 + lat2)))
    y = math.radians(lat2 - lat1)
    return EARTH_RADIUS_M * math.hypot(x, y)


def skip(test, reason):
    """Skips `test`, marked for scripts/test_summary.py (rosunit records a skip as a pass)."""
    print("SKIPPED %s: %s" % (test._testMethodName, reason))
    test.skipTest(reason)


class NavigationBagCheck(unittest.TestCase):
    def test_track_follows_gps(self):
        bag = rospy.get_param("~bag", "")
        if not os.path.isfile(bag):
            skip(self, "real data not found: %s (set IMU_STACK_DATA_DIR)" % bag)
        odoms, bad_odoms = [0], [0]
        latest_estimate = [None]
        diffs = []

        def on_odom(m):
            odoms[0] += 1
            p = m.pose.pose.position
            values = [p.x, p.y, p.z, m.twist.twist.linear.x] + list(m.pose.covariance)
            diag = [m.pose.covariance[7 * i] for i in range(6)]
            if not all(math.isfinite(v) for v in values) or min(diag) <= 0.0:
                bad_odoms[0] += 1

        def on_estimate(m):
            latest_estimate[0] = m

        def on_fix(m):
            e = latest_estimate[0]
            if e is None or m.status.status < 0:
                return
            # Compare with the estimate nearest in time (published at 50 Hz).
            if abs((e.header.stamp - m.header.stamp).to_sec()) < 0.1:
                diffs.append(horizontal_distance_m(m.latitude, m.longitude, e.latitude, e.longitude))

        rospy.Subscriber("odometry/filtered", Odometry, on_odom, queue_size=200)
        rospy.Subscriber("gps/filtered", NavSatFix, on_estimate, queue_size=200)
        rospy.Subscriber("gps/fix", NavSatFix, on_fix, queue_size=50)
        duration_s = rospy.get_param("~duration_s", 60.0)
        deadline = rospy.get_time() + duration_s
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.5)
        rms = math.sqrt(sum(d * d for d in diffs) / len(diffs)) if diffs else float("nan")
        rospy.loginfo("navigation bag check: %d odometry messages (%d bad), %d fixes compared, "
                      "horizontal difference RMS %.2f m, max %.2f m", odoms[0], bad_odoms[0], len(diffs), rms,
                      max(diffs) if diffs else float("nan"))
        self.assertGreater(odoms[0], 500)
        self.assertEqual(bad_odoms[0], 0)
        self.assertGreater(len(diffs), 100)
        self.assertLess(rms, 3.0)
        self.assertLess(max(diffs), 10.0)


if __name__ == "__main__":
    rospy.init_node("navigation_bag_check")
    rostest.rosrun("imu_fusion", "navigation_bag_check", NavigationBagCheck, sys.argv)
