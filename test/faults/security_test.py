#!/usr/bin/python3
"""rostest: the driver opens only its configured device and only if it is a character
device; ~send_frame lets only well-formed frames of known codes through to the board.

- A regular file, a directory, a fifo and a symlink to a regular file as ~port: the
  driver refuses each with a message saying it is not a character device (on
  diagnostics and in its log), keeps running, and opens nothing of the kind.
- The driver on the virtual board: its open descriptors hold exactly one terminal, the
  pty the configured path points to.
- ~send_frame: over-long input (300 bytes, 1 MB), a second frame smuggled after the
  first, control bytes, NUL, non-ASCII, a frame to another address or of a data code,
  a bad checksum: all refused with a message; the driver keeps streaming (a smuggled
  S0 did not reach the board) and answers a good command afterwards.
"""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Log
from rospy.msg import AnyMsg

from imu_stack_msgs.srv import SendFrame

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from faults_common import node_pid, open_files, wait_for  # noqa: E402

PATHS = {"file": "/tmp/imu_faults_sec_file", "dir": "/tmp/imu_faults_sec_dir",
         "fifo": "/tmp/imu_faults_sec_fifo", "symlink_to_file": "/tmp/imu_faults_sec_link"}


def remove_paths():
    for p in PATHS.values():
        if os.path.islink(p) or os.path.isfile(p) or os.path.exists(p) and not os.path.isdir(p):
            os.remove(p)
        elif os.path.isdir(p):
            os.rmdir(p)


def make_paths():
    remove_paths()
    with open(PATHS["file"], "w") as f:
        f.write("$PCDts:1,n:1,ax:1,ay:2,az:3,gx:0,gy:0,gz:0,*\r\n" * 100)  # frames: must never be read
    os.mkdir(PATHS["dir"])
    os.mkfifo(PATHS["fifo"])
    os.symlink(PATHS["file"], PATHS["symlink_to_file"])


class Security(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        remove_paths()  # the drivers first find nothing, then (below) the wrong kinds of file
        rospy.init_node("faults_security_test")
        cls.lock = threading.Lock()
        cls.diag = {}
        cls.logs = []
        cls.imu = {"": 0}
        for ns in PATHS:
            cls.imu[ns] = 0
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diag, queue_size=50)
        rospy.Subscriber("/rosout", Log, cls.on_log, queue_size=500)
        for ns in cls.imu:
            rospy.Subscriber(("/%s/imu/data_raw" % ns) if ns else "/imu/data_raw", AnyMsg, cls.counter(ns),
                             queue_size=None)
        # The driver logs a refusal when its reason changes: create the paths once this
        # node listens to rosout, so the message is seen.
        time.sleep(2.5)
        make_paths()

    @classmethod
    def counter(cls, ns):
        def cb(_):
            with cls.lock:
                cls.imu[ns] += 1
        return cb

    @classmethod
    def on_diag(cls, m):
        with cls.lock:
            for s in m.status:
                if s.name.endswith("connection"):
                    cls.diag[s.name.split(":")[0].strip()] = (s.level, s.message)

    @classmethod
    def on_log(cls, m):
        with cls.lock:
            cls.logs.append((m.name, m.msg))

    def test_1_refuses_what_is_not_a_character_device(self):
        for ns, path in PATHS.items():
            node = "%s/driver" % ns
            self.assertTrue(wait_for(lambda: node in self.diag, 20.0), "no diagnostics from %s" % node)
            self.assertTrue(wait_for(lambda: "character device" in self.diag[node][1], 10.0), self.diag[node])
            level, message = self.diag[node]
            print("%-16s %s -> diagnostics level %d: %s" % (ns, path, level, message), flush=True)
            self.assertEqual(level, 2)
            self.assertIn(path, message)
            with self.lock:
                logged = [msg for name, msg in self.logs if name == "/" + node]
            self.assertTrue(any("not a character device" in msg and path in msg for msg in logged), logged)
            pid = node_pid("/" + node)
            fds = open_files(pid)
            self.assertFalse([f for f in fds if f.startswith("/tmp/imu_faults_sec")], fds)
            with self.lock:
                self.assertEqual(self.imu[ns], 0)
        time.sleep(2.5)  # still retrying (at most 1 s apart), still alive
        for ns in PATHS:
            self.assertTrue(os.path.exists("/proc/%d" % node_pid("/%s/driver" % ns)))

    def test_2_opens_only_the_configured_device(self):
        self.assertTrue(wait_for(lambda: self.imu[""] > 400, 30.0), "no data from the driver on the virtual board")
        pid = node_pid("/imu_board_driver")
        target = os.path.realpath("/tmp/imu_faults_sec_board")
        fds = open_files(pid)
        terminals = [f for f in fds if f.startswith("/dev/")]
        print("driver descriptors on /dev: %s (configured path -> %s)" % (terminals, target), flush=True)
        self.assertEqual([f for f in terminals if f != "/dev/null"], [target])

    def test_3_send_frame_refuses_hostile_input(self):
        send = rospy.ServiceProxy("imu_board_driver/send_frame", SendFrame)
        send.wait_for_service(20.0)
        self.assertTrue(wait_for(lambda: self.imu[""] > 400, 30.0))
        hostile = ["R" * 300, "S" + "0" * (1 << 20), "$CPR1*" + " " * 100, "R1\r\n$CPS0*", "S1\n$CPS0*",
                   "$CPS1*$CPS0*", "R1\x00", "\x00", "S0\x1b", "R\u00b9", "\u0000S0", "$PCS0*", "$CCS0*",
                   "$CPD1*", "$CPL1*", "$CPE1*", "$CPS0*FF", "$CPS0*zz", "$CPS0", "CPS0*", "\tS0\x07",
                   "G-1", "G1e3", "G0x10", "R1,R2", "$(reboot)", "`S0`", "S0;S1", "S0|S1"]
        for text in hostile:
            r = send(text)
            shown = text if len(text) < 40 else text[:20] + "...(%d bytes)" % len(text)
            self.assertFalse(r.success, "accepted %r" % shown)
            self.assertTrue(r.message.startswith("refused"), "%r: %r" % (shown, r.message))
            self.assertLess(len(r.message), 400, "the refusal echoes the input: %d bytes" % len(r.message))
        # The board still streams: no S0 got through.
        with self.lock:
            n = self.imu[""]
        self.assertTrue(wait_for(lambda: self.imu[""] > n + 400, 5.0), "streaming stopped: an S0 got through")
        r = send("$CPR1*")
        self.assertTrue(r.success, r.message)
        print("%d hostile inputs refused; the board kept streaming; $CPR1* accepted" % len(hostile), flush=True)


if __name__ == "__main__":
    try:
        rostest.rosrun("imu_stack_tests", "faults_security", Security)
    finally:
        remove_paths()
