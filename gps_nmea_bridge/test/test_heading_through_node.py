#!/usr/bin/python3
"""rostest: test/heading.nmea through gps_nmea_bridge_node. gps/heading carries HDT and
THS of a valid mode as ENU yaw (REP 103), THS mode V is dropped and counted; gps/course
carries RMC/VTG's course only at or above ~course_min_speed_mps; gps/vel_cov is gps/vel
with the covariance of ~velocity_stddev_mps."""
import math
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, TwistWithCovarianceStamped
from sensor_msgs.msg import Imu

HEADING_STDDEV, VEL_STDDEV = 0.05, 0.2      # the launch file's parameters
UNMEASURED = 1.0e6
KNOT = 1852.0 / 3600.0
# heading.nmea, epoch by epoch: true heading published (deg from north) and course (deg
# from north, speed m/s); None: not published.
HEADINGS_DEG = [30.0, 90.0, 350.0, 271.5]   # epoch 2's THS is V (invalid)
COURSES = [(45.0, 19.438 * KNOT), (135.0, 19.438 * KNOT), (180.0, 19.438 * KNOT), (270.0, 20.0 / 3.6)]
VELOCITIES = 5                              # every epoch has speed and course


def yaw_of(q):
    return 2.0 * math.atan2(q.z, q.w)


def angle_diff(a, b):
    return math.atan2(math.sin(a - b), math.cos(a - b))


def enu_yaw(bearing_deg):
    return math.radians(90.0 - bearing_deg)


class HeadingThroughNode(unittest.TestCase):
    def test_heading_course_and_velocity_covariance(self):
        headings, courses, vels, vel_covs, diags = [], [], [], [], []
        rospy.Subscriber('gps/heading', Imu, headings.append)
        rospy.Subscriber('gps/course', Imu, courses.append)
        rospy.Subscriber('gps/vel', TwistStamped, vels.append)
        rospy.Subscriber('gps/vel_cov', TwistWithCovarianceStamped, vel_covs.append)
        rospy.Subscriber('/diagnostics', DiagnosticArray, diags.append)
        deadline = time.time() + 40.0
        while len(vel_covs) < VELOCITIES and time.time() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.1)
        rospy.sleep(1.5)  # the last epoch closes on the quiet timer; then diagnostics

        self.assertEqual(len(headings), len(HEADINGS_DEG))
        for msg, want in zip(headings, HEADINGS_DEG):
            self.assertEqual(msg.header.frame_id, 'gps')
            self.assertAlmostEqual(angle_diff(yaw_of(msg.orientation), enu_yaw(want)), 0.0, places=9)
            self.assertAlmostEqual(msg.orientation.x, 0.0)
            self.assertAlmostEqual(msg.orientation.y, 0.0)
            self.assertAlmostEqual(msg.orientation_covariance[8], HEADING_STDDEV ** 2, places=12)
            self.assertEqual(msg.orientation_covariance[0], UNMEASURED)
            self.assertEqual(msg.orientation_covariance[4], UNMEASURED)
            self.assertEqual(msg.angular_velocity_covariance[0], -1.0)
            self.assertEqual(msg.linear_acceleration_covariance[0], -1.0)
        # 271.5 deg from north is yaw -181.5 deg = +178.5 deg
        self.assertAlmostEqual(yaw_of(headings[-1].orientation), math.radians(178.5), places=9)

        self.assertEqual(len(courses), len(COURSES))
        for msg, (course, speed) in zip(courses, COURSES):
            self.assertAlmostEqual(angle_diff(yaw_of(msg.orientation), enu_yaw(course)), 0.0, places=9)
            self.assertAlmostEqual(msg.orientation_covariance[8], (VEL_STDDEV / speed) ** 2, places=9)
            self.assertEqual(msg.angular_velocity_covariance[0], -1.0)

        self.assertEqual(len(vel_covs), VELOCITIES)
        self.assertEqual(len(vels), VELOCITIES)
        for cov, plain in zip(vel_covs, vels):
            self.assertEqual(cov.header.stamp, plain.header.stamp)
            self.assertEqual(cov.twist.twist.linear, plain.twist.linear)
            c = cov.twist.covariance
            self.assertAlmostEqual(c[0], VEL_STDDEV ** 2, places=12)
            self.assertAlmostEqual(c[7], VEL_STDDEV ** 2, places=12)
            self.assertEqual(c[14], UNMEASURED)
            self.assertEqual([c[i] for i in (1, 2, 6, 8, 12, 13)], [0.0] * 6)
            self.assertTrue(all(math.isfinite(x) for x in c))

        values = {}
        for arr in diags:
            for st in arr.status:
                if st.name.endswith('GPS'):
                    values = {kv.key: kv.value for kv in st.values}
        self.assertEqual(values.get('headings invalid (THS mode)'), '1')
        self.assertEqual(values.get('headings published'), str(len(HEADINGS_DEG)))
        self.assertEqual(values.get('courses published'), str(len(COURSES)))
        self.assertEqual(values.get('courses below speed'), '1')


if __name__ == '__main__':
    rospy.init_node('test_heading_through_node')
    rostest.rosrun('gps_nmea_bridge', 'heading_through_node', HeadingThroughNode)
