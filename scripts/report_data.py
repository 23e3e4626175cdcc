"""Reading a bag for scripts/report: which topic plays which role, and numpy arrays of it.

A bag from the stack has the names of system.md (imu/data_raw, imu/data, gps/fix, ...);
other bags (real recordings, other drivers) may carry the same kinds of message under
other names or a namespace, so a role is found by name first (exact, then as a suffix
after a namespace) and, for the few roles where the message type says enough, by type.
"""
import collections
import math

import numpy as np
import rosbag

# The stack's types under their names since imu_stack_msgs and before (same md5sums:
# older bags carry the old names).
NMEA_TYPES = ("nmea_msgs/Sentence", "imu_stack_msgs/NmeaSentence", "imu_board_driver/NmeaSentence")
ALTITUDE_TYPES = ("imu_stack_msgs/Altitude", "baro_altitude/Altitude")

# role -> (message type or types, names in order of preference, find by type when no name matches)
ROLES = collections.OrderedDict([
    ("imu_raw", ("sensor_msgs/Imu", ["imu/data_raw", "imu_raw", "imu/raw"], False)),
    ("imu", ("sensor_msgs/Imu", ["imu/data"], False)),
    ("mag", ("sensor_msgs/MagneticField", ["imu/mag", "mag", "imu/magnetic_field"], True)),
    ("pressure", ("sensor_msgs/FluidPressure", ["pressure", "imu/pressure"], True)),
    ("temperature", ("sensor_msgs/Temperature", ["temperature", "imu/temperature"], True)),
    ("nmea", (NMEA_TYPES, ["gps/nmea_sentence", "nmea_sentence"], True)),
    ("gps_fix", ("sensor_msgs/NavSatFix", ["gps/fix", "fix", "gps/fix_raw"], True)),
    ("gps_vel", ("geometry_msgs/TwistStamped", ["gps/vel", "vel"], False)),
    ("gps_filtered", ("sensor_msgs/NavSatFix", ["gps/filtered"], False)),
    ("altitude", (ALTITUDE_TYPES, ["altitude"], False)),
    ("altitude_baro", (ALTITUDE_TYPES, ["altitude/baro"], False)),
    ("odom", ("nav_msgs/Odometry", ["odometry/filtered"], False)),
    ("odom_naive", ("nav_msgs/Odometry", ["odometry/naive"], False)),
    ("truth", ("nav_msgs/Odometry", ["virtual_board/truth"], False)),
    ("truth_fix", ("sensor_msgs/NavSatFix", ["virtual_board/truth_fix"], False)),
    ("diagnostics", ("diagnostic_msgs/DiagnosticArray", ["diagnostics"], False)),
    ("frames_sent", ("std_msgs/UInt64", ["virtual_board/frames_sent"], False)),
])

# What each role is, for the page's "missing" list.
ROLE_TEXT = {
    "imu_raw": "raw IMU (imu/data_raw)",
    "imu": "filtered orientation (imu/data)",
    "mag": "magnetometer (imu/mag)",
    "pressure": "barometer (pressure)",
    "temperature": "temperature",
    "nmea": "GPS sentences (gps/nmea_sentence)",
    "gps_fix": "GPS fixes (gps/fix)",
    "gps_vel": "GPS velocity (gps/vel)",
    "gps_filtered": "fused position as a fix (gps/filtered)",
    "altitude": "fused altitude (altitude)",
    "altitude_baro": "barometric altitude (altitude/baro)",
    "odom": "fused odometry (odometry/filtered)",
    "odom_naive": "naive double integration (odometry/naive)",
    "truth": "truth (virtual_board/truth)",
    "truth_fix": "truth fix (virtual_board/truth_fix)",
    "diagnostics": "driver diagnostics (diagnostics)",
    "frames_sent": "frames sent by the virtual board",
}


def _strip(name):
    return name[1:] if name.startswith("/") else name


def resolve_roles(topic_types):
    """Maps each role to a topic of the bag ({bag topic: type}) or None."""
    chosen = {}
    taken = set()
    for role, (msg_type, names, by_type) in ROLES.items():
        types = (msg_type,) if isinstance(msg_type, str) else msg_type
        of_type = [t for t, ty in sorted(topic_types.items()) if ty in types and t not in taken]
        pick = None
        for want in names:  # exact name first, then the same name under a namespace
            pick = next((t for t in of_type if _strip(t) == want), None) or \
                next((t for t in of_type if _strip(t).endswith("/" + want)), None)
            if pick:
                break
        if pick is None and by_type:
            # Only topics no other role could claim by name (gps/filtered, truth_fix).
            claimed = {n for r, (ty, ns, _) in ROLES.items() if ty == msg_type and r != role for n in ns}
            rest = [t for t in of_type if _strip(t) not in claimed]
            pick = rest[0] if rest else None
        chosen[role] = pick
        if pick:
            taken.add(pick)
    return chosen


def stamp_of(msg, t):
    """Header stamp when there is one (the board's clock), else the time of recording."""
    h = getattr(msg, "header", None)
    if h is not None and h.stamp.to_sec() > 0:
        return h.stamp.to_sec()
    return t.to_sec()


class BagData(object):
    """The bag's messages of the roles found: data[topic] = [(stamp_s, msg)], as
    demo_summary.score expects, plus per-topic counts and types."""

    def __init__(self, path):
        self.path = path
        with rosbag.Bag(path) as bag:
            info = bag.get_type_and_topic_info()
            self.types = {t: v.msg_type for t, v in info.topics.items()}
            self.counts = {t: v.message_count for t, v in info.topics.items()}
            self.roles = resolve_roles(self.types)
            wanted = sorted({t for t in self.roles.values() if t})
            self.data = {t: [] for t in wanted}
            self.receive = {t: [] for t in wanted}
            if wanted:
                for topic, msg, t in bag.read_messages(topics=wanted):
                    self.data[topic].append((stamp_of(msg, t), msg))
                    self.receive[topic].append(t.to_sec())
            self.bag_start_s = bag.get_start_time() if self.counts else 0.0
            self.bag_end_s = bag.get_end_time() if self.counts else 0.0
        starts = [v[0][0] for v in self.data.values() if v]
        # Time zero of every plot: the first stamp of the recording.
        self.t0 = min(starts) if starts else self.bag_start_s

    def topic(self, role):
        return self.roles.get(role)

    def msgs(self, role):
        t = self.roles.get(role)
        return self.data.get(t, []) if t else []

    def has(self, role):
        return bool(self.msgs(role))

    def times(self, role):
        return np.array([s for s, _ in self.msgs(role)], dtype=float)


def vec3(v):
    return [v.x, v.y, v.z]


def quat_wxyz(q):
    return [q.w, q.x, q.y, q.z]


def imu_arrays(msgs):
    """t, orientation (w,x,y,z), angular velocity, specific force."""
    t = np.array([s for s, _ in msgs], dtype=float)
    q = np.array([quat_wxyz(m.orientation) for _, m in msgs], dtype=float).reshape(-1, 4)
    w = np.array([vec3(m.angular_velocity) for _, m in msgs], dtype=float).reshape(-1, 3)
    a = np.array([vec3(m.linear_acceleration) for _, m in msgs], dtype=float).reshape(-1, 3)
    return t, q, w, a


def mag_arrays(msgs):
    t = np.array([s for s, _ in msgs], dtype=float)
    m = np.array([vec3(x.magnetic_field) for _, x in msgs], dtype=float).reshape(-1, 3)
    return t, m


def odom_arrays(msgs):
    """t, position (map), orientation (w,x,y,z) of nav_msgs/Odometry."""
    t = np.array([s for s, _ in msgs], dtype=float)
    p = np.array([vec3(m.pose.pose.position) for _, m in msgs], dtype=float).reshape(-1, 3)
    q = np.array([quat_wxyz(m.pose.pose.orientation) for _, m in msgs], dtype=float).reshape(-1, 4)
    return t, p, q


def fix_arrays(msgs, good_only=True):
    """t, (lat, lon, alt) and the altitude standard deviation of NavSatFix messages with a
    fix (status >= 0) and finite coordinates."""
    rows = [(s, m.latitude, m.longitude, m.altitude,
             math.sqrt(m.position_covariance[8]) if m.position_covariance[8] > 0 else float("nan"))
            for s, m in msgs if (m.status.status >= 0 or not good_only)]
    rows = [r for r in rows if all(math.isfinite(x) for x in r[:4])]
    a = np.array(rows, dtype=float).reshape(-1, 5)
    return a[:, 0], a[:, 1:4], a[:, 4]


def finite_rows(*arrays):
    """Mask of the rows where every given array is finite."""
    keep = np.ones(len(arrays[0]), dtype=bool)
    for a in arrays:
        a = np.asarray(a, dtype=float)
        keep &= np.isfinite(a.reshape(len(a), -1)).all(axis=1)
    return keep
