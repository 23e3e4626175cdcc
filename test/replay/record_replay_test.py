#!/usr/bin/python3
"""rostest: record the live stack with launch/record.launch, reprocess the bag with
launch/replay.launch, and compare: every estimate computed again from the bag equals the
live one (same header stamp) within ~tolerance (1e-6).

The live half runs on the rostest master (record_replay.test starts the virtual board and
the stack with the driver waiting for ~set_streaming). The replay half runs on a master of
its own (roslaunch -p PORT), so that nothing of the live run can reach it.
"""
import bisect
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest
import xmlrpc.client

import rosbag
import rosgraph
import rospkg
import rospy
import rostest
from std_srvs.srv import SetBool

REPO = os.path.dirname(rospkg.RosPack().get_path("imu_stack_tests"))
# Inputs the recorder must hear from the first sample on, and the estimates compared.
INPUTS = ["/imu/data_raw", "/imu/mag", "/pressure", "/temperature", "/gps/nmea_sentence"]
# Estimates of one input stream each (with deterministic.yaml): equal within ~tolerance.
EQUAL = ["/imu/data", "/altitude/baro", "/gps/fix"]
# Estimates that fuse asynchronous topics (GPS fixes into the altitude blend; IMU, GPS,
# barometer and AHRS into the navigation filter, whose 40 Hz output decimation starts at
# its initialisation): ROS does not reproduce the order in which a node receives two
# topics, so a replay matches these only as closely as printed, not bit for bit.
REPORTED = ["/altitude", "/odometry/filtered"]
ESTIMATES = EQUAL + REPORTED


def values(topic, msg):
    """The numbers of an estimate that must be reproduced."""
    if topic == "/imu/data":
        o, w = msg.orientation, msg.angular_velocity
        return [o.w, o.x, o.y, o.z, w.x, w.y, w.z] + list(msg.orientation_covariance)
    if topic.startswith("/altitude"):
        return [getattr(msg, f) for f in msg.__slots__
                if isinstance(getattr(msg, f), float)]
    if topic == "/odometry/filtered":
        p, q, v = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist.linear
        return [p.x, p.y, p.z, q.w, q.x, q.y, q.z, v.x, v.y, v.z] + list(msg.pose.covariance)
    if topic == "/gps/fix":
        return [msg.latitude, msg.longitude, msg.altitude] + list(msg.position_covariance)
    raise ValueError(topic)


def read_bag(path, topics):
    out = {t: {} for t in topics}
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages(topics=topics):
            key = msg.header.stamp.to_nsec()
            # several messages with one stamp keep their order
            out[topic].setdefault(key, []).append(values(topic, msg))
    return out


def difference(a, b):
    """Largest |a - b| over two lists of numbers; NaN in the same place counts as equal."""
    worst = 0.0
    for x, y in zip(a, b):
        if math.isnan(x) and math.isnan(y):
            continue
        if math.isnan(x) or math.isnan(y):
            return math.inf
        worst = max(worst, abs(x - y))
    return worst if len(a) == len(b) else math.inf


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bus_info(node_name, master_uri=None):
    """(direction 'i'/'o', topic) of node_name's live connections (its getBusInfo)."""
    try:
        master = rosgraph.Master("/record_replay_test", master_uri=master_uri)
        uri = master.lookupNode(node_name)
        code, _, info = xmlrpc.client.ServerProxy(uri).getBusInfo("/record_replay_test")
    except Exception:
        return []
    if code != 1:
        return []
    return [(c[2][0], c[4]) for c in info if len(c) > 5 and c[5]]


def bus_topics(node_name, master_uri=None):
    """Topics on which node_name has a live inbound connection."""
    return {t for d, t in bus_info(node_name, master_uri) if d == "i"}


def all_subscribers_connected(master_uri, publisher, topics):
    """True when every subscriber the master knows on each topic has a connection from
    the publisher (roscpp and rospy both report one outbound connection per subscriber)."""
    try:
        _, subs, _ = rosgraph.Master("/record_replay_test", master_uri=master_uri).getSystemState()
    except Exception:
        return False
    subscribers = {t: len(nodes) for t, nodes in subs}
    out = [t for d, t in bus_info(publisher, master_uri) if d == "o"]
    return all(subscribers.get(t, 0) > 0 and out.count(t) >= subscribers[t] for t in topics)


class RecordReplay(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="imu_stack_record_replay_")
        self.procs = []

    def tearDown(self):
        for p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(20)
                except subprocess.TimeoutExpired:
                    p.kill()
        if os.environ.get("RECORD_REPLAY_KEEP"):  # for a developer: keep the bags
            print("bags kept in", self.tmp)
        else:
            shutil.rmtree(self.tmp, ignore_errors=True)

    def start(self, args, env=None, log="log"):
        logf = open(os.path.join(self.tmp, log + ".log"), "w")
        p = subprocess.Popen(args, env=env, stdout=logf, stderr=subprocess.STDOUT,
                             start_new_session=True)
        self.procs.append(p)
        return p

    def tail(self, log):
        with open(os.path.join(self.tmp, log + ".log")) as f:
            return f.read()[-3000:]

    def test_replay_equals_live(self):
        rospy.init_node("record_replay_test")
        listen_s = rospy.get_param("~listen_s", 50.0)
        tolerance = rospy.get_param("~tolerance", 1e-6)
        live_bag = os.path.join(self.tmp, "live.bag")
        replay_bag = os.path.join(self.tmp, "replay.bag")

        # 1. record.launch on the live master; wait until it hears every input and estimate.
        recorder = self.start(["roslaunch", os.path.join(REPO, "launch", "record.launch"),
                               "bag:=" + live_bag], log="record")
        deadline = time.time() + 60
        wanted = set(INPUTS + ESTIMATES)
        while time.time() < deadline and not wanted <= bus_topics("/record"):
            self.assertIsNone(recorder.poll(), self.tail("record"))
            time.sleep(0.5)
        missing = wanted - bus_topics("/record")
        self.assertFalse(missing, "the recorder never connected to %s" % sorted(missing))

        # 2. the board starts streaming now: the bag holds the flight from its first sample.
        rospy.wait_for_service("/imu_board_driver/set_streaming", 30)
        self.assertTrue(rospy.ServiceProxy("/imu_board_driver/set_streaming", SetBool)(True).success)
        time.sleep(listen_s)
        recorder.send_signal(signal.SIGINT)
        recorder.wait(30)
        self.assertTrue(os.path.exists(live_bag), "no bag: " + self.tail("record"))

        # 3. replay.launch on a master of its own, recording its estimates.
        port = free_port()
        env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port,
                   ROS_HOME=os.path.join(self.tmp, "ros_home"))
        replay = self.start(["roslaunch", "-p", str(port), os.path.join(REPO, "launch", "replay.launch"),
                             "bag:=" + live_bag, "record:=true", "out:=" + replay_bag, "pause:=true",
                             "site:=" + os.path.join(REPO, "config", "virtual_board_site.yaml"),
                             "params:=" + os.path.join(REPO, "test", "replay", "deterministic.yaml")],
                            env=env, log="replay")
        # paused until every estimator and the recorder hear the player, and the recorder
        # hears the estimators (a loaded machine starts nodes slowly)
        master_uri = env["ROS_MASTER_URI"]
        deadline = time.time() + 90
        played = ["/imu/data_raw", "/imu/mag", "/pressure", "/gps/nmea_sentence"]
        while time.time() < deadline and not (
                all_subscribers_connected(master_uri, "/player", played)
                and set(played + ESTIMATES) <= bus_topics("/record", master_uri)):
            self.assertIsNone(replay.poll(), self.tail("replay"))
            time.sleep(0.5)
        self.assertTrue(all_subscribers_connected(master_uri, "/player", played),
                        "replay: the nodes never subscribed: " + self.tail("replay"))
        go = subprocess.run(["rosservice", "call", "/player/pause_playback", "data: false"],
                            env=env, capture_output=True, text=True, timeout=30)
        self.assertEqual(go.returncode, 0, go.stdout + go.stderr)
        try:
            replay.wait(listen_s * 2 + 60)
        except subprocess.TimeoutExpired:
            self.fail("replay did not end: " + self.tail("replay"))
        for _ in range(40):  # the recorder closes its bag after the launch ends
            if os.path.exists(replay_bag):
                break
            time.sleep(0.5)
        self.assertTrue(os.path.exists(replay_bag), "no replay bag: " + self.tail("replay"))

        # 4. compare estimate by estimate, matched by header stamp.
        live = read_bag(live_bag, ESTIMATES)
        again = read_bag(replay_bag, ESTIMATES)
        report = []
        for topic in ESTIMATES:
            a, b = live[topic], again[topic]
            self.assertGreater(len(a), 10, "%s: the live bag has %d stamps" % (topic, len(a)))
            common = sorted(set(a) & set(b))
            worst, worst_stamp = 0.0, None
            for stamp in common:
                if len(a[stamp]) != len(b[stamp]):
                    worst, worst_stamp = math.inf, stamp
                    break
                for x, y in zip(a[stamp], b[stamp]):
                    d = difference(x, y)
                    if d > worst:
                        worst, worst_stamp = d, stamp
            if not common and b:
                # decimated output whose phase differs: nearest stamp within 5 ms, the
                # first three values (the position for the odometry)
                keys = sorted(b)
                near = []
                for stamp in sorted(a):
                    i = bisect.bisect_left(keys, stamp)
                    j = min((k for k in (i - 1, i) if 0 <= k < len(keys)),
                            key=lambda k: abs(keys[k] - stamp))
                    if abs(keys[j] - stamp) <= 5e6:
                        x, y = a[stamp][0][:3], b[keys[j]][0][:3]
                        near.append(math.sqrt(sum((u - v) ** 2 for u, v in zip(x, y))))
                if near:
                    near.sort()
                    report.append("%s: %d live, %d replayed, no stamp in common; nearest stamp "
                                  "(<= 5 ms), first three values: median |diff| %.3g, max %.3g "
                                  "(reported only)" % (topic, len(a), len(b), near[len(near) // 2], near[-1]))
                    continue
            report.append("%s: %d live, %d replayed, %d matched by stamp, %s%s" % (
                topic, len(a), len(b), len(common),
                "max |diff| %.3g%s" % (worst, "" if worst_stamp is None else
                                       " at %.3f s" % ((worst_stamp - min(a)) * 1e-9))
                if common else "no stamp in common",
                "" if topic in EQUAL else " (reported only)"))
            if topic in EQUAL:
                # The last estimates may fall after the other run's end; all else is there.
                self.assertGreaterEqual(len(common), len(a) - 3, "\n".join(report))
                self.assertLessEqual(worst, tolerance, "\n".join(report))
        print("\n".join(report))


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "record_replay", RecordReplay, sys.argv)
