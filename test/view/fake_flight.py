#!/usr/bin/python3
"""A stand-in for the navigation and AHRS nodes for the rviz test: an aircraft circling
(radius ~radius_m, ~speed_mps, climbing slowly) published as the stack does: tf map->odom
(identity) -> base_link -> imu_link, odometry/filtered (map), gps/filtered with the same
stamp, gps/fix at 1 Hz with a fixed-seed error of a few metres, imu/data (the attitude
with a 5 deg roll offset, so it shows apart from base_link)."""
import math
import os
import random
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "scripts"))

import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import Quaternion, TransformStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus  # noqa: E402

import report_geo  # noqa: E402

DATUM = (50.0681, 19.9125, 250.0)   # Krakow, ellipsoidal height


def quat_rpy(roll, pitch, yaw):
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return Quaternion(sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                      cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def transform(stamp, parent, child, xyz, q):
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
    t.transform.rotation = q
    return t


def main():
    rospy.init_node("fake_flight")
    radius_m = float(rospy.get_param("~radius_m", 30.0))
    speed_mps = float(rospy.get_param("~speed_mps", 12.0))
    rate_hz = float(rospy.get_param("~rate_hz", 30.0))
    rng = random.Random(7)
    static = tf2_ros.StaticTransformBroadcaster()
    now = rospy.Time.now()
    static.sendTransform([transform(now, "map", "odom", (0, 0, 0), Quaternion(0, 0, 0, 1)),
                          transform(now, "base_link", "imu_link", (0, 0, 0), Quaternion(0, 0, 0, 1))])
    tf_pub = tf2_ros.TransformBroadcaster()
    odom_pub = rospy.Publisher("odometry/filtered", Odometry, queue_size=50)
    fused_pub = rospy.Publisher("gps/filtered", NavSatFix, queue_size=10)
    fix_pub = rospy.Publisher("gps/fix", NavSatFix, queue_size=10)
    imu_pub = rospy.Publisher("imu/data", Imu, queue_size=50)
    rate = rospy.Rate(rate_hz)
    start = rospy.Time.now()
    next_fix_s = 0.0
    while not rospy.is_shutdown():
        stamp = rospy.Time.now()
        t = (stamp - start).to_sec()
        w = speed_mps / radius_m
        x, y, z = radius_m * math.sin(w * t), radius_m * (1 - math.cos(w * t)), 0.5 * t
        yaw = w * t
        bank = math.atan(speed_mps * w / 9.81)
        q = quat_rpy(bank, 0.0, yaw)
        tf_pub.sendTransform(transform(stamp, "odom", "base_link", (x, y, z), q))
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, "map", "base_link"
        odom.pose.pose.position.x, odom.pose.pose.position.y, odom.pose.pose.position.z = x, y, z
        odom.pose.pose.orientation = q
        odom.pose.covariance = [0.0] * 36
        for i in (0, 7, 14):
            odom.pose.covariance[i] = 4.0
        for i in (21, 28, 35):
            odom.pose.covariance[i] = 1e-3
        odom.twist.twist.linear.x = speed_mps
        odom_pub.publish(odom)
        lat, lon, alt = report_geo.enu_to_geodetic([x, y, z], *DATUM)
        fused = NavSatFix()
        fused.header.stamp, fused.header.frame_id = stamp, "base_link"
        fused.status.status, fused.status.service = NavSatStatus.STATUS_FIX, NavSatStatus.SERVICE_GPS
        fused.latitude, fused.longitude, fused.altitude = lat, lon, alt
        fused_pub.publish(fused)
        if t >= next_fix_s:
            next_fix_s += 1.0
            fix = NavSatFix()
            fix.header.stamp, fix.header.frame_id = stamp, "gps"
            fix.status.status, fix.status.service = NavSatStatus.STATUS_FIX, NavSatStatus.SERVICE_GPS
            fix.latitude, fix.longitude, fix.altitude = report_geo.enu_to_geodetic(
                [x + rng.gauss(0, 2.0), y + rng.gauss(0, 2.0), z + rng.gauss(0, 3.0)], *DATUM)
            fix.position_covariance = [4.0, 0, 0, 0, 4.0, 0, 0, 0, 9.0]
            fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_APPROXIMATED
            fix_pub.publish(fix)
        imu = Imu()
        imu.header.stamp, imu.header.frame_id = stamp, "imu_link"
        imu.orientation = quat_rpy(bank + math.radians(5.0), 0.0, yaw)
        imu.orientation_covariance = [1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-2]
        imu_pub.publish(imu)
        rate.sleep()


if __name__ == "__main__":
    try:
        main()
    except rospy.ROSInterruptException:
        pass
