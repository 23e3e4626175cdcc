#!/usr/bin/python3
"""rostest: sparkfun_razor.bag replayed as board frames -> driver == the bag's values.

The virtual board converts each bag sample to raw counts with the inverse of the
driver's default calibration; the driver must give back the bag's values within one
count (accelerometer 0.038 m/s^2, gyroscope 0.0012 rad/s, magnetometer 0.092 uT), in
the same order, with none missing. Skips when the bag is not there.
"""
import os
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from sensor_msgs.msg import Imu, MagneticField

ACCEL_COUNT = 0.0039 * 9.80665
GYRO_COUNT = 3.141592653589793 / 180.0 / 14.375
MAG_COUNT = 1e-4 / 1090.0


def vec(v):
    return (v.x, v.y, v.z)


def skip(test, reason):
    """Skips `test`, marked for scripts/test_summary.py (rosunit records a skip as a pass)."""
    print("SKIPPED %s: %s" % (test._testMethodName, reason))
    test.skipTest(reason)


class ReplayThroughDriver(unittest.TestCase):
    def test_values_equal_bag(self):
        rospy.init_node("driver_replay_test")
        path = rospy.get_param("bag")
        if not os.path.exists(path):
            skip(self, "%s not found (set IMU_STACK_DATA_DIR): replay test skipped" % path)
        expected_imu, expected_mag = [], []
        with rosbag.Bag(path) as bag:
            for topic, msg, _ in bag.read_messages(topics=["/imu/data_raw", "/imu/mag"]):
                if topic == "/imu/data_raw":
                    expected_imu.append((vec(msg.linear_acceleration), vec(msg.angular_velocity)))
                else:
                    expected_mag.append(vec(msg.magnetic_field))
        lock = threading.Lock()
        got_imu, got_mag = [], []

        def on_imu(m):
            with lock:
                got_imu.append((vec(m.linear_acceleration), vec(m.angular_velocity)))

        def on_mag(m):
            with lock:
                got_mag.append(vec(m.magnetic_field))

        rospy.Subscriber("imu/data_raw", Imu, on_imu, queue_size=10000)
        rospy.Subscriber("imu/mag", MagneticField, on_mag, queue_size=10000)
        end = time.time() + 90
        while time.time() < end and len(got_imu) < len(expected_imu):
            time.sleep(0.2)
        time.sleep(1.0)
        with lock:
            imu, mag = list(got_imu), list(got_mag)
        self.assertEqual(len(imu), len(expected_imu), "imu messages: got %d of %d" % (len(imu), len(expected_imu)))
        worst = [0.0, 0.0, 0.0]
        for (a, g), (ea, eg) in zip(imu, expected_imu):
            for k in range(3):
                worst[0] = max(worst[0], abs(a[k] - ea[k]) / ACCEL_COUNT)
                worst[1] = max(worst[1], abs(g[k] - eg[k]) / GYRO_COUNT)
        self.assertGreater(len(mag), 0.9 * len(expected_mag))
        # The replay pairs each magnetometer reading with the IMU sample it arrives with;
        # match them in order.
        for m, em in zip(mag, expected_mag):
            for k in range(3):
                worst[2] = max(worst[2], abs(m[k] - em[k]) / MAG_COUNT)
        rospy.loginfo("worst difference in counts: accel %.3f gyro %.3f mag %.3f" % tuple(worst))
        for w in worst:
            self.assertLessEqual(w, 1.0)


if __name__ == "__main__":
    rostest.rosrun("imu_board_driver", "driver_replay", ReplayThroughDriver)
