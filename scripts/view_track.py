#!/usr/bin/python3
"""What rviz cannot show by itself, for launch/view.launch (config/view.rviz):

  ~path       nav_msgs/Path                 the fused track (odometry/filtered), a pose
                                            every ~path_spacing_m, at most ~path_max_poses
  ~gps_fix    geometry_msgs/PointStamped    the latest GPS fix (gps/fix) in the map frame
  ~gps_fixes  sensor_msgs/PointCloud        every GPS fix so far as points (view.rviz: green)
  ~imu_pose   geometry_msgs/PoseStamped     the AHRS orientation (imu/data) drawn at the
                                            fused position, to compare with base_link

NavSatFix is geodetic; rviz needs map coordinates. The map's datum is ~datum
([lat_deg, lon_deg, alt_m], as the navigation node's ~datum) or, when unset, found from
the estimator itself: the navigation node publishes gps/filtered and odometry/filtered
from the same state with the same stamp, so the datum is the fused fix moved back by the
fused map position (exact WGS 84, report_geo.py).

Parameters (private, defaults): ~frame_id "map", ~datum unset, ~path_spacing_m 0.5 (m),
~path_max_poses 20000, ~publish_rate_hz 2.0 (Path and fixes; Hz).
"""
import collections
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import numpy as np  # noqa: E402
import rospy  # noqa: E402
from geometry_msgs.msg import PointStamped, PoseStamped, Point  # noqa: E402
from nav_msgs.msg import Odometry, Path  # noqa: E402
from geometry_msgs.msg import Point32  # noqa: E402
from sensor_msgs.msg import Imu, NavSatFix, PointCloud  # noqa: E402

import report_geo  # noqa: E402

MAX_FIXES = 20000


class ViewTrack(object):
    def __init__(self):
        self.frame = rospy.get_param("~frame_id", "map")
        self.spacing_m = float(rospy.get_param("~path_spacing_m", 0.5))
        self.max_poses = int(rospy.get_param("~path_max_poses", 20000))
        rate_hz = float(rospy.get_param("~publish_rate_hz", 2.0))
        datum = rospy.get_param("~datum", None)
        self.datum = None
        if datum is not None:
            if len(datum) == 3 and all(isinstance(v, (int, float)) for v in datum):
                self.datum = tuple(float(v) for v in datum)
            else:
                rospy.logwarn("view_track: ~datum must be [lat_deg, lon_deg, alt_m]; finding it "
                              "from gps/filtered and odometry/filtered instead")
        self.path = Path()
        self.path.header.frame_id = self.frame
        self.last_position = None
        self.odom_by_stamp = collections.OrderedDict()  # stamp -> map position, for the datum
        self.fixes = collections.deque(maxlen=MAX_FIXES)  # (lat, lon, alt)
        self.path_pub = rospy.Publisher("~path", Path, queue_size=1, latch=True)
        self.fix_pub = rospy.Publisher("~gps_fix", PointStamped, queue_size=5)
        self.fixes_pub = rospy.Publisher("~gps_fixes", PointCloud, queue_size=1, latch=True)
        self.imu_pub = rospy.Publisher("~imu_pose", PoseStamped, queue_size=5)
        rospy.Subscriber("odometry/filtered", Odometry, self.on_odom, queue_size=50)
        rospy.Subscriber("gps/filtered", NavSatFix, self.on_fused_fix, queue_size=20)
        rospy.Subscriber("gps/fix", NavSatFix, self.on_fix, queue_size=20)
        rospy.Subscriber("imu/data", Imu, self.on_imu, queue_size=50)
        self.timer = rospy.Timer(rospy.Duration(1.0 / max(rate_hz, 0.1)), self.publish)

    def on_odom(self, msg):
        p = msg.pose.pose.position
        if not all(map(_finite, (p.x, p.y, p.z))):
            rospy.logwarn_throttle(10, "view_track: odometry/filtered with a non-finite position ignored")
            return
        self.last_position = p
        self.odom_by_stamp[msg.header.stamp.to_nsec()] = (p.x, p.y, p.z)
        while len(self.odom_by_stamp) > 200:
            self.odom_by_stamp.popitem(last=False)
        poses = self.path.poses
        if poses:
            q = poses[-1].pose.position
            if (q.x - p.x) ** 2 + (q.y - p.y) ** 2 + (q.z - p.z) ** 2 < self.spacing_m ** 2:
                return
        pose = PoseStamped()
        pose.header = msg.header
        pose.header.frame_id = self.frame
        pose.pose = msg.pose.pose
        poses.append(pose)
        if len(poses) > self.max_poses:
            del poses[: len(poses) - self.max_poses]

    def on_fused_fix(self, msg):
        if self.datum is not None or msg.status.status < 0:
            return
        p = self.odom_by_stamp.get(msg.header.stamp.to_nsec())
        if p is None or not all(map(_finite, (msg.latitude, msg.longitude, msg.altitude))):
            return
        self.datum = report_geo.enu_to_geodetic([-p[0], -p[1], -p[2]], msg.latitude,
                                                msg.longitude, msg.altitude)
        rospy.loginfo("view_track: map datum %.7f, %.7f, %.1f m from gps/filtered" % self.datum)

    def on_fix(self, msg):
        if msg.status.status < 0 or not all(map(_finite, (msg.latitude, msg.longitude, msg.altitude))):
            return
        self.fixes.append((msg.latitude, msg.longitude, msg.altitude))
        if self.datum is None:
            rospy.logwarn_throttle(10, "view_track: GPS fixes wait for the map datum (~datum, or "
                                       "gps/filtered + odometry/filtered)")
            return
        e, n, u = report_geo.geodetic_to_enu(msg.latitude, msg.longitude, msg.altitude, *self.datum)
        out = PointStamped()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = self.frame
        out.point = Point(float(e), float(n), float(u))
        self.fix_pub.publish(out)

    def on_imu(self, msg):
        q = msg.orientation
        if msg.orientation_covariance[0] < 0 or not all(map(_finite, (q.w, q.x, q.y, q.z))) \
                or abs(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z - 1.0) > 0.1:
            return
        out = PoseStamped()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = self.frame
        if self.last_position is not None:
            out.pose.position = self.last_position
        out.pose.orientation = q
        self.imu_pub.publish(out)

    def publish(self, _event):
        if self.path.poses:
            self.path.header.stamp = self.path.poses[-1].header.stamp
            self.path_pub.publish(self.path)
        if self.datum is None or not self.fixes:
            return
        llh = np.array(self.fixes)
        enu = report_geo.geodetic_to_enu(llh[:, 0], llh[:, 1], llh[:, 2], *self.datum)
        cloud = PointCloud()
        cloud.header.frame_id = self.frame
        cloud.header.stamp = rospy.Time.now()
        cloud.points = [Point32(float(e), float(n), float(u)) for e, n, u in enu]
        self.fixes_pub.publish(cloud)


def _finite(v):
    return v == v and abs(v) != float("inf")


if __name__ == "__main__":
    rospy.init_node("view_track")
    ViewTrack()
    rospy.spin()
