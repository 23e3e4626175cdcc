#!/usr/bin/python3
"""rostest: kill -9 the virtual board and start a new one; the driver resumes within 2 s.

The driver is started first, with no board: it must wait (retrying at most 1 s apart),
take the board when it appears, survive its death (the pty vanishes), and take the next
board, all in one process: its diagnostics counters keep counting instead of restarting.
"""
import os
import signal
import subprocess
import threading
import time
import unittest

import roslib.packages
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Imu


class BoardRestart(unittest.TestCase):
    def start_board(self, seed):
        exe = roslib.packages.find_node("imu_board_driver", "virtual_board")[0]
        return subprocess.Popen([exe, "__name:=virtual_board_%d" % seed, "_port:=" + self.port,
                                 "_seed:=%d" % seed, "_duration_s:=120"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def test_restart(self):
        rospy.init_node("driver_board_restart_test")
        self.port = rospy.get_param("port")
        lock = threading.Lock()
        arrivals = []
        diag = {}

        def on_imu(_):
            with lock:
                arrivals.append(time.time())

        def on_diag(m):
            for s in m.status:
                if s.name.endswith("connection"):
                    with lock:
                        diag.update({kv.key: kv.value for kv in s.values}, level=s.level)

        rospy.Subscriber("imu/data_raw", Imu, on_imu, queue_size=5000)
        rospy.Subscriber("diagnostics", DiagnosticArray, on_diag, queue_size=10)

        def wait_count(n, timeout_s):
            end = time.time() + timeout_s
            while time.time() < end:
                with lock:
                    if len(arrivals) >= n:
                        return True
                time.sleep(0.02)
            return False

        # No board yet: the driver reports the disconnection.
        time.sleep(2.0)
        with lock:
            self.assertEqual(len(arrivals), 0)
            self.assertEqual(diag.get("level"), 2, "diagnostics should say ERROR while no board: %s" % diag)

        board = self.start_board(1)
        try:
            t0 = time.time()
            self.assertTrue(wait_count(400, 10.0), "no data from the first board")
            first_resume = arrivals[0] - t0
            os.kill(board.pid, signal.SIGKILL)
            board.wait()
            time.sleep(1.5)
            with lock:
                before = len(arrivals)
            board = self.start_board(2)
            t1 = time.time()
            self.assertTrue(wait_count(before + 400, 10.0), "no data from the restarted board")
            with lock:
                resume_s = arrivals[before] - t1
            rospy.loginfo("first board: data after %.2f s; restarted board: after %.2f s", first_resume, resume_s)
            self.assertLess(resume_s, 2.0)
            time.sleep(1.5)
            with lock:
                self.assertGreaterEqual(int(diag.get("reconnects", 0)), 1, diag)
                self.assertEqual(diag.get("level"), 0, diag)
        finally:
            board.kill()
            board.wait()
            if os.path.islink(self.port):  # a board killed with -9 leaves its pty link behind
                os.unlink(self.port)


if __name__ == "__main__":
    rostest.rosrun("imu_board_driver", "driver_board_restart", BoardRestart)
