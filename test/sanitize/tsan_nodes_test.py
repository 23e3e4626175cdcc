#!/usr/bin/python3
"""rostest: commands while the cable is pulled and put back, for the nodes' threads.

The driver (reader thread, two service threads, diagnostics timer), the GPS bridge on a
serial pty (serial thread, timers) and the ground station (server thread, worker, ROS
callbacks) run against a scripted board and a scripted GPS receiver on ptys. While both
cables are pulled and plugged back (3 s, then six short pulls), this test calls the
driver's ~gather, ~send_frame and ~set_streaming from three threads and sends commands
through the ground station's WebSocket. Under ThreadSanitizer (scripts/tsan_nodes.sh
builds the nodes so and sets TSAN_OPTIONS log_path) any report written by a node fails
the test; without it the same checks run on the ordinary build.

What must hold: every call returns (refused with "not connected" while the cable is out,
served when it is in); imu/data_raw and gps/fix resume after the pulls (the board
plugged back in starts quiet, until the driver's S1); the nodes are the same processes
at the end; no ThreadSanitizer report."""
import glob
import json
import os
import socket
import sys
import threading
import time
import unittest

import rospy
import rostest
import websocket
from imu_stack_msgs.srv import Gather, SendFrame
from sensor_msgs.msg import Imu, NavSatFix
from std_srvs.srv import SetBool

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "faults"))
from fake_board import FakeBoard, PtyNmea  # noqa: E402
from faults_common import node_pid, wait_for  # noqa: E402

DRIVER = "/imu_board_driver"
NODES = [DRIVER, "/gps_nmea_bridge", "/ground_station"]


def tsan_reports(log_dir):
    """Reports the nodes' ThreadSanitizer wrote so far (log_path=<log_dir>/report)."""
    out = []
    for path in sorted(glob.glob(os.path.join(log_dir, "report*"))):
        with open(path, errors="replace") as f:
            text = f.read()
        if "ThreadSanitizer" in text:  # not the runtime's notes alone
            out.append("%s:\n%s" % (path, text))
    return out


class Calls:
    """One service in a loop on its own thread: (start, end, plugged, success, message)."""

    def __init__(self, name, call, plugged):
        self.name, self.call, self.plugged = name, call, plugged
        self.results = []
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)

    def run(self):
        k = 0
        while not self.stop.is_set() and not rospy.is_shutdown():
            t0, was_plugged = time.time(), self.plugged()
            try:
                ok, message = self.call(k)
            except Exception as e:  # the service itself failed: that is a result too
                ok, message = None, "%s: %s" % (type(e).__name__, e)
            self.results.append((t0, time.time(), was_plugged and self.plugged(), ok, message))
            k += 1
            time.sleep(0.02)


class TsanNodes(unittest.TestCase):
    def setUp(self):
        rospy.init_node("tsan_nodes_test")
        self.lock = threading.Lock()
        self.imu, self.fixes = [], []
        rospy.Subscriber("imu/data_raw", Imu, self.on_imu, queue_size=1000)
        rospy.Subscriber("gps/fix", NavSatFix, self.on_fix, queue_size=50)
        self.board = FakeBoard(rospy.get_param("~board_port"), answer_commands=True)
        self.gps = PtyNmea(rospy.get_param("~gps_port"))
        self.gs_port = rospy.get_param("~ground_station_port")
        self.log_dir = rospy.get_param("~tsan_log_dir", "")
        self.plugged_in = True

    def tearDown(self):
        self.board.close()
        self.gps.close()

    def on_imu(self, m):
        with self.lock:
            self.imu.append(time.time())

    def on_fix(self, m):
        with self.lock:
            self.fixes.append(time.time())

    def last(self, what):
        with self.lock:
            return what[-1] if what else 0.0

    def unplug(self):
        self.plugged_in = False
        self.board.unplug()
        self.gps.unplug()

    def plug(self):
        self.board.plug()
        self.gps.plug()
        self.plugged_in_at = time.time()
        self.plugged_in = True

    def resumed(self, what, after, timeout_s):
        return wait_for(lambda: self.last(what) > after, timeout_s)

    def ground_station(self):
        """A WebSocket client sending commands; its command_result messages."""
        url = "ws://127.0.0.1:%d/ws" % self.gs_port
        origin = "http://127.0.0.1:%d" % self.gs_port
        self.assertTrue(wait_for(lambda: socket.socket().connect_ex(("127.0.0.1", self.gs_port)) == 0, 60),
                        "the ground station never listened on %d" % self.gs_port)
        ws = websocket.create_connection(url, timeout=10, origin=origin)
        results, stop = [], threading.Event()

        def run():
            k = 0
            while not stop.is_set():
                frame = ("R1", "S1", "R9")[k % 3]
                k += 1
                ws.send(json.dumps({"type": "command", "frame": frame}))
                deadline = time.time() + 10
                while time.time() < deadline:
                    m = json.loads(ws.recv())
                    if m["type"] == "command_result" and m["frame"] == frame:
                        results.append((frame, m["ok"], m["message"]))
                        break
                time.sleep(0.05)

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        return ws, thread, stop, results

    def test_commands_while_cable_pulled(self):
        pids = {n: node_pid(n, timeout_s=60) for n in NODES}
        self.assertTrue(self.resumed(self.imu, 0, 60), "no imu/data_raw from the driver")
        self.assertTrue(self.resumed(self.fixes, 0, 60), "no gps/fix from the bridge")

        gather = rospy.ServiceProxy(DRIVER + "/gather", Gather)
        send_frame = rospy.ServiceProxy(DRIVER + "/send_frame", SendFrame)
        streaming = rospy.ServiceProxy(DRIVER + "/set_streaming", SetBool)
        for s in (gather, send_frame, streaming):
            s.wait_for_service(30)

        def do_gather(k):
            r = gather(count=20, timeout_s=1.0)
            return r.success, r.message

        def do_send(k):
            r = send_frame(frame=("R1", "S1", "$CPR1*", "R9")[k % 4])
            return r.success, r.message

        def do_streaming(k):
            r = streaming(data=True)
            return r.success, r.message

        plugged = lambda: self.plugged_in  # noqa: E731
        calls = [Calls("gather", do_gather, plugged), Calls("send_frame", do_send, plugged),
                 Calls("set_streaming", do_streaming, plugged)]
        for c in calls:
            c.thread.start()
        ws, ws_thread, ws_stop, ws_results = self.ground_station()

        time.sleep(4.0)
        # A long pull: the driver and the bridge reconnect, the driver restarts streaming.
        self.unplug()
        time.sleep(3.0)
        self.plug()
        t_plug = time.time()
        self.assertTrue(self.resumed(self.imu, t_plug, 15), "imu/data_raw did not resume after the pull")
        self.assertTrue(self.resumed(self.fixes, t_plug, 15), "gps/fix did not resume after the pull")
        resume_imu_s = self.last(self.imu) - t_plug
        time.sleep(2.0)
        # Short pulls, faster than the reconnect back-off grows.
        for _ in range(6):
            self.unplug()
            time.sleep(0.3)
            self.plug()
            time.sleep(0.7)
        t_plug = time.time()
        self.assertTrue(self.resumed(self.imu, t_plug, 15), "imu/data_raw did not resume after the short pulls")
        time.sleep(3.0)

        for c in calls:
            c.stop.set()
        ws_stop.set()
        for c in calls:
            c.thread.join(15)
            self.assertFalse(c.thread.is_alive(), "a %s call never returned" % c.name)
        ws_thread.join(15)
        ws.close()

        for c in calls:
            served = [r for r in c.results if r[3]]
            refused = [r for r in c.results if r[3] is False and "not connected" in r[4]]
            broken = [r for r in c.results if r[3] is None]
            slow = max(r[1] - r[0] for r in c.results)
            print("%-14s %4d calls: %4d served, %3d refused (not connected), %d other; slowest %.2f s"
                  % (c.name, len(c.results), len(served), len(refused), len(c.results) - len(served) - len(refused),
                     slow), flush=True)
            self.assertEqual(broken, [], "%s: service call failed" % c.name)
            self.assertTrue(any(r[2] for r in served), "%s never served while plugged in" % c.name)
            self.assertTrue(refused, "%s never refused while the cable was out" % c.name)
            self.assertLess(slow, 10.0, "%s: a call took %.1f s" % (c.name, slow))
        ws_ok = [r for r in ws_results if r[1]]
        ws_refused = [r for r in ws_results if not r[1] and "not connected" in r[2]]
        print("ground station %4d commands: %4d sent, %3d refused (not connected)"
              % (len(ws_results), len(ws_ok), len(ws_refused)), flush=True)
        self.assertTrue(ws_ok, "no command went through the ground station: %s" % ws_results[:5])
        self.assertTrue(ws_refused, "no command was refused while the cable was out: %s" % ws_results[:5])

        print("imu/data_raw again %.2f s after the 3 s pull" % resume_imu_s, flush=True)

        for n, pid in pids.items():
            self.assertEqual(node_pid(n), pid, "%s restarted" % n)
        if self.log_dir:
            reports = tsan_reports(self.log_dir)
            self.assertEqual(reports, [], "ThreadSanitizer reports:\n" + "\n".join(reports))


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "tsan_nodes", TsanNodes)
