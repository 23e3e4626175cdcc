#!/usr/bin/python3
"""rostest: the whole stack on the virtual board, checked from the outside.

Every topic of system.md is published at its rate, in its frame, with valid covariances
and no NaN anywhere; the tf tree map -> odom -> base_link -> imu_link is complete.
The expected topics and rates are parameters of the .test file (/stack_test/topics).
Optional, for the ways the stack can run (separate processes, nodelets, one process):
/stack_test/nodes and /stack_test/absent_nodes (node names that must / must not be
registered), /stack_test/services (services that must exist) and
/stack_test/diagnostics (each a prefix that some /diagnostics status name starts with:
every component reports under its node's name, whatever process it runs in) and
/stack_test/diagnostic_values ([prefix, key, value]: the last report of such a status
shows that value).
"""
import math
import threading
import time
import unittest

import rosgraph
import rospy
import rostest
import tf2_ros
from rospy.msg import AnyMsg


def finite_everywhere(msg, path="msg"):
    """Yields the paths of non-finite floats anywhere in a message."""
    if isinstance(msg, float):
        if not math.isfinite(msg):
            yield path
        return
    if isinstance(msg, (list, tuple)):
        for i, v in enumerate(msg):
            yield from finite_everywhere(v, "%s[%d]" % (path, i))
        return
    slots = getattr(msg, "__slots__", None)
    if slots:
        for s in slots:
            yield from finite_everywhere(getattr(msg, s), path + "." + s)


def covariance_ok(cov, n):
    """A covariance is unknown (all zero), not provided (element 0 = -1), or a symmetric
    matrix with a non-negative diagonal."""
    cov = list(cov)
    if all(c == 0 for c in cov) or cov[0] == -1:
        return True
    for i in range(n):
        if cov[i * n + i] < 0:
            return False
        for j in range(n):
            if abs(cov[i * n + j] - cov[j * n + i]) > 1e-9 * max(1.0, abs(cov[i * n + j])):
                return False
    return True


COVARIANCES = {
    "sensor_msgs/Imu": [("orientation_covariance", 3), ("angular_velocity_covariance", 3),
                        ("linear_acceleration_covariance", 3)],
    "sensor_msgs/MagneticField": [("magnetic_field_covariance", 3)],
    "sensor_msgs/NavSatFix": [("position_covariance", 3)],
    "nav_msgs/Odometry": [("pose.covariance", 6), ("twist.covariance", 6)],
    "geometry_msgs/AccelWithCovarianceStamped": [("accel.covariance", 6)],
    "geometry_msgs/TwistWithCovarianceStamped": [("twist.covariance", 6)],
}


def field(msg, dotted):
    for part in dotted.split("."):
        msg = getattr(msg, part)
    return msg


class StackOnVirtualBoard(unittest.TestCase):
    def test_topics_and_tf(self):
        rospy.init_node("stack_topics_test")
        # A list of {topic, rate_hz, max_rate_hz (optional), frame_id (optional)}: a list,
        # because rosparam takes mapping keys that start with '/' as global names.
        expected = {e["topic"]: e for e in rospy.get_param("/stack_test/topics")}
        listen_s = float(rospy.get_param("/stack_test/listen_s", 20.0))
        lock = threading.Lock()
        seen = {t: [] for t in expected}
        problems = []
        types = {}

        def make_cb(topic):
            def cb(raw):
                # Deserialise with the publisher's own type.
                cls = raw._connection_header["type"]
                types[topic] = cls
                import roslib.message
                msg_cls = roslib.message.get_message_class(cls)
                msg = msg_cls()
                msg.deserialize(raw._buff)
                with lock:
                    seen[topic].append((time.time(), msg))
                    bad = list(finite_everywhere(msg))
                    if bad and len(problems) < 20:
                        problems.append("%s: non-finite %s" % (topic, bad[:3]))
                    for name, n in COVARIANCES.get(cls, []):
                        if not covariance_ok(field(msg, name), n) and len(problems) < 20:
                            problems.append("%s: bad %s" % (topic, name))
            return cb

        for t in expected:
            rospy.Subscriber(t, AnyMsg, make_cb(t), queue_size=5000)
        tf_buffer = tf2_ros.Buffer()
        tf2_ros.TransformListener(tf_buffer)

        # Let the stack align and the GPS get its first fixes, then listen.
        time.sleep(float(rospy.get_param("/stack_test/settle_s", 15.0)))
        with lock:
            for t in seen:
                seen[t] = []
        start = time.time()
        time.sleep(listen_s)
        end = time.time()
        with lock:
            snapshot = {t: list(v) for t, v in seen.items()}
        report = []
        for t, spec in expected.items():
            msgs = [m for a, m in snapshot[t] if start <= a <= end]
            rate = len(msgs) / (end - start)
            report.append("%s %.1f Hz (want %.1f)" % (t, rate, spec["rate_hz"]))
            self.assertGreater(rate, 0.8 * spec["rate_hz"], "%s: %.1f Hz, want %.1f" % (t, rate, spec["rate_hz"]))
            if "max_rate_hz" in spec:
                self.assertLess(rate, spec["max_rate_hz"], "%s: %.1f Hz" % (t, rate))
            if "frame_id" in spec and msgs and hasattr(msgs[-1], "header"):
                self.assertEqual(msgs[-1].header.frame_id, spec["frame_id"], t)
        rospy.loginfo("rates: " + "; ".join(report))
        self.assertEqual(problems, [])

        for parent, child in rospy.get_param("/stack_test/tf_chain", []):
            self.assertTrue(tf_buffer.can_transform(parent, child, rospy.Time(0), rospy.Duration(2.0)),
                            "no tf %s -> %s" % (parent, child))

        state = rosgraph.Master("/stack_topics_test").getSystemState()
        nodes = {n for group in state for _, names in group for n in names}
        for n in rospy.get_param("/stack_test/nodes", []):
            self.assertIn(n, nodes, "node %s not registered (nodes: %s)" % (n, sorted(nodes)))
        for n in rospy.get_param("/stack_test/absent_nodes", []):
            self.assertNotIn(n, nodes, "node %s registered but should not run here" % n)
        services = {s for s, _ in state[2]}
        for s in rospy.get_param("/stack_test/services", []):
            self.assertIn(s, services, "service %s missing" % s)
        statuses = {st.name for _, m in snapshot.get("/diagnostics", []) for st in m.status}
        for prefix in rospy.get_param("/stack_test/diagnostics", []):
            self.assertTrue(any(name.startswith(prefix) for name in statuses),
                            "no diagnostics status starting with %r (have %s)" % (prefix, sorted(statuses)))
        last = {}
        for _, m in snapshot.get("/diagnostics", []):
            for st in m.status:
                last[st.name] = {kv.key: kv.value for kv in st.values}
        for prefix, key, value in rospy.get_param("/stack_test/diagnostic_values", []):
            shown = [v.get(key) for name, v in last.items() if name.startswith(prefix)]
            self.assertIn(str(value), shown, "diagnostics %r: %s is %s, want %s" % (prefix, key, shown, value))


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "stack_topics", StackOnVirtualBoard)
