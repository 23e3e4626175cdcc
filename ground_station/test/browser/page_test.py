#!/usr/bin/python3
"""rostest: the ground station's page in a real browser against the stack on the virtual board.

Starts ground_station_node on a free port (commands allowed, recordings into the test's
output folder), runs page_test.mjs (Debian's Chromium through playwright-core), then checks
what the page showed:
- it loads with no console error (a Content-Security-Policy violation is one), no failed
  request, and connects, under the node's CSP (checked on the page's response);
- the attitude (roll, pitch and yaw) and the GPS table it shows follow the virtual board's truth;
- S0 / R1 / S1 clicked on the page reach the board: "streaming stopped" comes back on the
  page's console, and R1 on the quiet line makes the board send exactly one D frame
  (virtual_board/data_frames_sent);
- the board's own estimate (the virtual board streams its truth as cooked fields) beside
  the stack's: attitude, altitude, fix as the driver published them on board/*, and the
  truth; R3 clicked gets its answer decoded on the page; the frame console shows D frames
  when ticked and hides them when not;
- the refresh-rate selector changes the rate of state messages (1 Hz and 50 Hz);
- the record button starts and stops a bag;
- a screenshot is saved (ROS_HOME/ground_station_page_test/) and is not blank.
"""
import json
import math
import os
import shutil
import socket
import subprocess
import threading
import time
import unittest
import urllib.request

import roslib.packages
import rospkg
import rospy
import rostest
from geometry_msgs.msg import PointStamped, QuaternionStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, NavSatFix
from std_msgs.msg import UInt64

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "page_test.mjs")
WWW = os.path.normpath(os.path.join(HERE, "..", "..", "www"))


def rpy_deg(q):
    """REP 103 roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) of a geometry_msgs quaternion."""
    w, x, y, z = q.w, q.x, q.y, q.z
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return [math.degrees(roll), math.degrees(pitch), math.degrees(yaw)]


def angle_diff_deg(a, b):
    return (a - b + 180.0) % 360.0 - 180.0


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def metres_between(lat1, lon1, lat2, lon2):
    k = math.radians(1.0) * 6371000.0
    return math.hypot((lat1 - lat2) * k, (lon1 - lon2) * k * math.cos(math.radians(lat1)))


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.truth = []       # (stamp s, rpy deg)
        self.fixes = []       # (receive wall s, lat, lon, alt)
        self.data_sent = []   # (receive wall s, count)
        self.imu = 0
        self.imu_rpy = []     # (stamp s, rpy deg) of imu/data, what the node sends on
        self.board_rpy = []   # (stamp s, rpy deg) of board/attitude
        self.board_euler = []  # (stamp s, rpy deg) of board/euler
        self.board_alt = []   # (stamp s, m) of board/altitude
        rospy.Subscriber("virtual_board/truth", Odometry, self.on_truth, queue_size=1000)
        rospy.Subscriber("virtual_board/truth_fix", NavSatFix, self.on_fix, queue_size=100)
        rospy.Subscriber("virtual_board/data_frames_sent", UInt64, self.on_sent, queue_size=10)
        rospy.Subscriber("imu/data", Imu, self.on_imu, queue_size=10)
        rospy.Subscriber("board/attitude", QuaternionStamped, self.on_board_attitude, queue_size=100)
        rospy.Subscriber("board/euler", Vector3Stamped, self.on_board_euler, queue_size=100)
        rospy.Subscriber("board/altitude", PointStamped, self.on_board_altitude, queue_size=100)

    def on_board_attitude(self, m):
        with self.lock:
            self.board_rpy.append((m.header.stamp.to_sec(), rpy_deg(m.quaternion)))

    def on_board_euler(self, m):
        with self.lock:
            self.board_euler.append((m.header.stamp.to_sec(),
                                     [math.degrees(v) for v in (m.vector.x, m.vector.y, m.vector.z)]))

    def on_board_altitude(self, m):
        with self.lock:
            self.board_alt.append((m.header.stamp.to_sec(), m.point.z))

    def on_truth(self, m):
        with self.lock:
            self.truth.append((m.header.stamp.to_sec(), rpy_deg(m.pose.pose.orientation)))

    def on_fix(self, m):
        with self.lock:
            self.fixes.append((time.time(), m.latitude, m.longitude, m.altitude))

    def on_sent(self, m):
        with self.lock:
            self.data_sent.append((time.time(), m.data))

    def on_imu(self, m):
        with self.lock:
            self.imu += 1
            self.imu_rpy.append((m.header.stamp.to_sec(), rpy_deg(m.orientation)))

    def truth_at(self, stamp):
        with self.lock:
            best = min(self.truth, key=lambda s: abs(s[0] - stamp), default=None)
        return best if best and abs(best[0] - stamp) < 0.1 else None

    def imu_latest(self, stamp):
        """The last imu/data message at or before stamp (+ 0.05 s for stamp rounding)."""
        with self.lock:
            before = [m for m in self.imu_rpy if m[0] <= stamp + 0.05]
        return before[-1] if before else None

    def imu_matching(self, stamp, rpy):
        """The imu/data message of the last 0.5 s before stamp closest to rpy (the state's
        stamp is the newest of all its topics, not necessarily imu/data's)."""
        with self.lock:
            recent = [m for m in self.imu_rpy if stamp - 0.5 <= m[0] <= stamp + 0.05]
        err = lambda m: max(abs(angle_diff_deg(rpy[i], m[1][i])) for i in range(3))
        return min(recent, key=err, default=None)


def wait_for(cond, timeout_s):
    end = time.time() + timeout_s
    while time.time() < end and not rospy.is_shutdown():
        if cond():
            return True
        time.sleep(0.1)
    return cond()


class PageTest(unittest.TestCase):
    out = None

    @classmethod
    def setUpClass(cls):
        rospy.init_node("ground_station_page_test")
        cls.rec = Recorder()
        cls.out_dir = os.path.join(rospkg.get_ros_home(), "ground_station_page_test")
        shutil.rmtree(cls.out_dir, ignore_errors=True)
        os.makedirs(os.path.join(cls.out_dir, "record"))
        if not os.path.isfile(os.path.join(WWW, "vendor", "uPlot.esm.js")) or \
                not os.path.isdir(os.path.join(WWW, "node_modules", "playwright-core")):
            raise RuntimeError("ground_station/www is not built: run scripts/setup_web.sh")
        if not wait_for(lambda: cls.rec.imu > 50, 60.0):
            raise RuntimeError("the stack publishes no imu/data")
        cls.port = free_port()
        cls.url = "http://127.0.0.1:%d/" % cls.port
        cls.node_log = open(os.path.join(cls.out_dir, "ground_station_node.log"), "w")
        cls.start_node()
        t0 = time.time()
        p = subprocess.Popen(["node", SCRIPT, cls.url, cls.out_dir, "--restart-handshake"],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             universal_newlines=True, bufsize=1)
        watchdog = threading.Timer(240.0, p.kill)
        watchdog.start()
        lines = []
        try:
            for line in p.stdout:
                line = line.strip()
                if line == "STOP_NODE":
                    cls.stop_node()
                    p.stdin.write("stopped\n")
                    p.stdin.flush()
                elif line == "START_NODE":
                    cls.start_node()
                    p.stdin.write("started\n")
                    p.stdin.flush()
                elif line.startswith("{"):
                    lines.append(line)
            cls.script_stderr = p.stderr.read()
            cls.script_rc = p.wait()
        finally:
            watchdog.cancel()
            if p.poll() is None:
                p.kill()
                p.wait()
        cls.script_s = time.time() - t0
        cls.out = json.loads(lines[-1]) if lines else None
        perf = (cls.out or {}).get("perf", {})
        rospy.loginfo("page_test.mjs: rc %d in %.1f s; perf %s; rates %s", cls.script_rc, cls.script_s,
                      json.dumps(perf), json.dumps((cls.out or {}).get("rates")))
        print("PERF " + json.dumps({"perf": perf, "rates": (cls.out or {}).get("rates")}))

    @classmethod
    def start_node(cls):
        found = roslib.packages.find_node("ground_station", "ground_station_node")
        if not found:
            raise RuntimeError("ground_station_node is not built")
        cls.node = subprocess.Popen(
            [found[0], "__name:=ground_station",
             "_port:=%d" % cls.port, "_allow_commands:=true", "_allow_record:=true",
             # rostest starts no rosout node, so there is no /rosout_agg: listen to the nodes
             "_rosout_topic:=/rosout",
             "_record_dir:=%s" % os.path.join(cls.out_dir, "record")],
            stdout=cls.node_log, stderr=subprocess.STDOUT)

        def up():
            try:
                with urllib.request.urlopen(cls.url + "api/state", timeout=1.0) as r:
                    return r.status == 200
            except Exception:
                return False
        if not wait_for(up, 30.0):
            raise RuntimeError("ground_station_node does not answer on %s" % cls.url)

    @classmethod
    def stop_node(cls):
        node = getattr(cls, "node", None)
        if node and node.poll() is None:
            node.terminate()
            try:
                node.wait(10)
            except subprocess.TimeoutExpired:
                node.kill()
                node.wait()

    @classmethod
    def tearDownClass(cls):
        cls.stop_node()

    def setUp(self):
        self.assertIsNotNone(self.out, "page_test.mjs printed no JSON: %s" % self.script_stderr[-2000:])
        self.assertNotIn("error", self.out, self.out.get("error"))
        self.assertEqual(self.script_rc, 0)

    def test_1_page_loads_clean(self):
        o = self.out
        self.assertEqual(o["console_errors"], [])
        self.assertEqual(o["page_errors"], [])
        self.assertEqual(o["failed_requests"], [])
        self.assertEqual(o["bad_responses"], [])
        self.assertEqual(o["connection_badge"], "connected")
        self.assertTrue(o["hello"]["allow_commands"])
        self.assertEqual(o["hello"]["version"], 1)
        with urllib.request.urlopen(self.url, timeout=5) as r:
            self.assertEqual(r.headers["Content-Security-Policy"],
                             "default-src 'self'; connect-src 'self'; frame-ancestors 'none'; "
                             "object-src 'none'; base-uri 'none'")
            self.assertEqual(r.headers["X-Frame-Options"], "DENY")
        # load time, frames/s and heap are reported (PERF line), not asserted: no timed tests

    def test_2_attitude_follows_the_estimate_and_truth(self):
        samples = self.out["samples"]
        stamps = sorted(set(s["stamp"] for s in samples + self.out["samples_after"]))
        self.assertGreaterEqual(len(stamps), 10, "the attitude did not update: %s" % stamps)
        # Not frozen: the shown angles change as often as the estimate does at the page's
        # 0.1 deg. A still, well-calibrated board on the ground may legitimately show only a
        # few distinct values, so the count is set against the estimate's own (the latest
        # imu/data at each shown stamp; half of it, for the display's lag and rounding).
        shown_distinct = len(set(tuple(s["rpy"]) for s in samples))
        estimate_distinct = len(set(tuple(round(v, 1) for v in self.rec.imu_latest(s["stamp"])[1])
                                    for s in samples if self.rec.imu_latest(s["stamp"]) is not None))
        rospy.loginfo("distinct angles: shown %d, estimate %d", shown_distinct, estimate_distinct)
        if estimate_distinct >= 4:
            self.assertGreaterEqual(shown_distinct, max(2, min(8, estimate_distinct // 2)),
                                    "the shown angles do not change (estimate: %d distinct values)" % estimate_distinct)
        shown_vs_imu, shown_vs_truth = [], []
        with open(os.path.join(self.out_dir, "attitude_vs_truth.txt"), "w") as f:
            f.write("# stamp, shown filtered rpy, shown raw rpy, imu/data rpy, truth rpy (deg)\n")
            for s in samples:
                imu = self.rec.imu_matching(s["stamp"], s["rpy"])
                truth = self.rec.truth_at(s["stamp"])
                self.assertIsNotNone(imu, "no imu/data near the shown stamp %.3f" % s["stamp"])
                self.assertIsNotNone(truth, "no truth near the shown stamp %.3f" % s["stamp"])
                f.write("%.3f %s %s %s %s\n" % (s["stamp"], s["rpy"], s["raw"], [round(v, 1) for v in imu[1]],
                                                [round(v, 1) for v in truth[1]]))
                shown_vs_imu.append([abs(angle_diff_deg(s["rpy"][i], imu[1][i])) for i in range(3)])
                shown_vs_truth.append([abs(angle_diff_deg(s["rpy"][i], truth[1][i])) for i in range(3)])
                for i in range(3):
                    self.assertTrue(math.isfinite(s["raw"][i]), "raw angles not shown: %s" % s)
        worst_imu = [max(e[i] for e in shown_vs_imu) for i in range(3)]
        median_truth = [sorted(e[i] for e in shown_vs_truth)[len(samples) // 2] for i in range(3)]
        rospy.loginfo("shown attitude: worst |shown - imu/data| %.2f %.2f %.2f deg; median |shown - truth| "
                      "%.1f %.1f %.1f deg (roll, pitch, yaw)", *(worst_imu + median_truth))
        # The page shows what the AHRS published just before that stamp (0.1 deg display).
        for i in range(3):
            self.assertLess(worst_imu[i], 0.3, "shown vs imu/data: %s" % worst_imu)
        # And that is the virtual board's attitude, in the same convention (the AHRS's own
        # accuracy is its tests' business; this only catches a wrong axis or sign).
        self.assertLess(median_truth[0], 8.0, "roll vs truth: %s" % median_truth)
        self.assertLess(median_truth[1], 8.0, "pitch vs truth: %s" % median_truth)
        # Yaw too: the launch loads the calibration of the board's unit (unit 1, whatever the
        # seed), so the heading is right from the start; a miscalibrated magnetometer (the
        # calibration of another unit) or a wrong heading convention is tens of degrees off.
        self.assertLess(median_truth[2], 5.0, "yaw vs truth: %s" % median_truth)

    def test_3_gps_table_follows_truth(self):
        samples = self.out["samples"]
        times = set(s["gps"]["time"] for s in samples)
        self.assertGreaterEqual(len(times), 3, "the GPS time did not update: %s" % times)
        for s in samples:
            g = s["gps"]
            self.assertRegex(g["time"], r"^\d\d:\d\d:\d\d(\.\d+)?$")
            self.assertGreaterEqual(int(g["sats"]), 4)
            self.assertRegex(g["dop"], r"^\d+\.\d\d / \d+\.\d\d$")
            self.assertRegex(g["quality"], r"^[1-8] \(")
            self.assertRegex(g["speed"], r"^\d+\.\d\d m/s")
            self.assertTrue(math.isfinite(float(g["course"])))
            with self.rec.lock:
                near = [f for f in self.rec.fixes if s["wall"] - 3.0 <= f[0] <= s["wall"] + 0.2]
            self.assertTrue(near, "no truth fix near %.1f" % s["wall"])
            # a fix a second old, GPS noise and the 1e-7 deg display: well within 25 m
            d = min(metres_between(g["lat"], g["lon"], f[1], f[2]) for f in near)
            self.assertLess(d, 25.0, "shown position %.7f %.7f is %.1f m from the truth" % (g["lat"], g["lon"], d))
            # MSL vs the truth's ellipsoid height: the geoid is within 110 m of it everywhere
            self.assertLess(min(abs(g["alt"] - f[3]) for f in near), 110.0)

    def test_4_commands_reach_the_board(self):
        c = self.out["commands"]
        for k in ("S0", "R1", "S1"):
            self.assertTrue(c[k]["result"]["ok"], "%s: %s" % (k, c[k]["result"]))
            self.assertEqual(c[k]["result"]["frame"], k)
        self.assertTrue(c["S0"]["console_streaming_stopped"], "the board's answer to S0 is not on the page")
        self.assertTrue(c["S1"]["console_streaming"], "the board's answer to S1 is not on the page")
        self.assertGreaterEqual(c["results_shown"], 3)
        with self.rec.lock:
            sent = list(self.rec.data_sent)
        # The board's count (published once a second) on the quiet line before R1 and after it.
        before = [v for t, v in sent if c["quiet_from_wall"] - 1.5 <= t <= c["R1"]["clicked_wall"]]
        after = [v for t, v in sent if c["R1"]["result_wall"] + 1.0 <= t <= c["quiet_to_wall"]]
        self.assertTrue(before and after, "no board counts in the quiet window: %s %s" % (sent[-10:], c))
        self.assertEqual(before[0], before[-1], "the board still streams after S0")
        self.assertEqual(after[-1] - before[-1], 1, "R1 from the page: the board sent %d D frames" % (after[-1] - before[-1]))
        streaming_again = [v for t, v in sent if t > c["S1"]["result_wall"] + 1.0]
        self.assertTrue(streaming_again and streaming_again[-1] > after[-1] + 100)

    def test_5_rate_selector(self):
        r = self.out["rates"]
        self.assertGreater(r["hz1"]["states_per_s"], 0.6)
        self.assertLess(r["hz1"]["states_per_s"], 1.5)
        # 50 Hz asked: well above what 10 Hz could give even on a loaded machine, never above 50
        self.assertGreater(r["hz50"]["states_per_s"], 20.0)
        self.assertLess(r["hz50"]["states_per_s"], 55.0)

    def test_6_record_button(self):
        rec = self.out["record"]
        self.assertTrue(rec["start"]["ok"], rec["start"])
        self.assertTrue(rec["start"]["on"])
        self.assertIn("Stop", rec["button_while_on"])
        self.assertTrue(rec["stop"]["ok"], rec["stop"])
        self.assertFalse(rec["stop"]["on"])
        files = [os.path.join(dp, f) for dp, _, fs in os.walk(os.path.join(self.out_dir, "record")) for f in fs]
        bags = [f for f in files if f.endswith(".bag")]
        self.assertTrue(bags, "no bag in the record folder: %s" % files)
        self.assertGreater(max(os.path.getsize(f) for f in bags), 1000)

    def test_7_reconnects_alone(self):
        r = self.out["reconnect"]
        self.assertIsNotNone(r)
        self.assertTrue(r["badge_down"].startswith("disconnected"), r)
        self.assertGreaterEqual(r["connects"], 2)
        # the page retries at most 5 s apart (bound, not a speed goal)
        self.assertLess(r["seconds"], 15.0)

    def test_8_screenshot(self):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.image
        path = self.out["screenshot"]
        self.assertTrue(os.path.isfile(path))
        img = matplotlib.image.imread(path)
        self.assertGreater(img.shape[0], 800)
        self.assertGreater(img.shape[1], 1000)
        self.assertGreater(float(img[..., :3].std()), 0.05, "screenshot is blank")
        self.assertGreater(self.out["horizon_colours"], 20, "the horizon is not drawn")


    def test_9_board_estimate_beside_the_stack(self):
        samples = self.out["samples"] + self.out["samples_after"]
        with self.rec.lock:
            board_rpy = list(self.rec.board_rpy)
            board_euler = list(self.rec.board_euler)
            board_alt = list(self.rec.board_alt)
        self.assertGreater(len(board_rpy), 100, "the driver published no board/attitude")
        err = lambda a, b: max(abs(angle_diff_deg(a[i], b[i])) for i in range(3))
        with open(os.path.join(self.out_dir, "board_vs_truth.txt"), "w") as f:
            f.write("# stamp, shown board rpy, board/attitude rpy, truth rpy (deg); shown board altitude\n")
            for s in samples:
                b = s["board"]
                for v in b["rpy"] + [b["alt"], b["lat"], b["lon"], b["fix_alt"]]:
                    self.assertTrue(math.isfinite(v), "the board's estimate is not shown: %s" % b)
                # What the page shows is a board/attitude of the last second (0.1 deg display) ...
                recent = [m for m in board_rpy if s["stamp"] - 1.0 <= m[0] <= s["stamp"] + 0.05]
                self.assertTrue(recent, "no board/attitude near %.3f" % s["stamp"])
                shown = min(recent, key=lambda m: err(b["rpy"], m[1]))
                self.assertLess(err(b["rpy"], shown[1]), 0.3, "shown %s vs board/attitude %s" % (b["rpy"], shown))
                # ... and that is the virtual board's truth (it streams its truth), same convention.
                truth = self.rec.truth_at(shown[0])
                self.assertIsNotNone(truth)
                f.write("%.3f %s %s %s %.2f\n" % (s["stamp"], b["rpy"], [round(v, 2) for v in shown[1]],
                                                 [round(v, 2) for v in truth[1]], b["alt"]))
                self.assertLess(err(shown[1], truth[1]), 0.5, "board/attitude %s vs truth %s" % (shown, truth))
                alts = [a for t, a in board_alt if s["stamp"] - 1.0 <= t <= s["stamp"] + 0.05]
                self.assertTrue(alts)
                self.assertLess(min(abs(b["alt"] - a) for a in alts), 0.06)
                with self.rec.lock:
                    near = [x for x in self.rec.fixes if s["wall"] - 3.0 <= x[0] <= s["wall"] + 0.2]
                self.assertTrue(near)
                # board/fix: the truth's position, its altitude above the ellipsoid like the truth's
                self.assertLess(min(metres_between(b["lat"], b["lon"], x[1], x[2]) for x in near), 60.0)
                self.assertLess(min(abs(b["fix_alt"] - x[3]) for x in near), 15.0)

        # R3 from the page: the board's answer decoded there, the frame the driver published.
        r3 = self.out["commands"]["R3"]
        self.assertTrue(r3["result"]["ok"], r3)
        self.assertTrue(r3["answered"], "no answer to R3 on the page: %s" % r3)
        self.assertEqual(r3["answer"]["frame"], "R3")
        self.assertIn("x_c:", r3["answer"]["text"])
        self.assertEqual(r3["shown"]["frame"], "R3")
        rpy = [float(v) for v in r3["shown"]["rpy"].split(" / ")]
        raw = [float(v) for v in r3["shown"]["raw"].split(" / ")]
        self.assertEqual(len(rpy), 3)
        self.assertEqual(len(raw), 3)
        match = min(board_euler, key=lambda m: err(rpy, m[1]))
        self.assertLess(err(rpy, match[1]), 0.1, "R3 answer %s is on no board/euler" % rpy)
        truth = self.rec.truth_at(match[0])
        self.assertIsNotNone(truth)
        self.assertLess(err(match[1], truth[1]), 0.2, "R3 answer %s vs truth %s" % (match, truth))
        # the raw angles (accelerometer and magnetometer of a flying board) are only roughly it
        self.assertLess(abs(angle_diff_deg(raw[2], truth[1][2])), 45.0)

        # The frame console, filtered by code.
        fr = self.out["frames"]
        self.assertEqual(fr["d_before"], 0, "D frames shown before D was ticked")
        self.assertTrue(fr["d_shown"], fr)
        self.assertGreater(fr["d_visible"], 10)
        self.assertTrue(fr["sample_d"].split(" ", 1)[1].startswith("$PCD"), fr["sample_d"])
        self.assertTrue(fr["g_shown"], fr)
        self.assertEqual(fr["d_visible_after"], 0, "D frames still shown with D unticked")
        self.assertGreater(fr["g_visible_after"], 0)
        self.assertGreater(fr["received"]["D"], fr["d_visible"])


if __name__ == "__main__":
    rostest.rosrun("ground_station", "ground_station_page", PageTest)
