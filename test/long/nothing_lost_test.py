#!/usr/bin/python3
"""rostest: over 10 minutes of board time at 400 Hz the frames the virtual board sent
equal the imu/data_raw messages in a bag (rosbag record) plus the driver's counted
drops, and the drops are 0 on a clean line.

The window is cut by two quiet moments (streaming stopped with S0 through the driver
and every count settled): the board's data_frames_sent and the driver's 'samples lost'
are read at both, and the bag's messages are those recorded between them (bag time =
wall time, nothing is on the wire at either cut).
"""
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from rospy.msg import AnyMsg
from std_msgs.msg import UInt64
from std_srvs.srv import SetBool

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "faults"))
from faults_common import DriverDiagnostics, wait_for  # noqa: E402


class NothingLost(unittest.TestCase):
    def test_nothing_lost(self):
        rospy.init_node("faults_nothing_lost_test")
        board_s = float(rospy.get_param("board_s"))
        speed = float(rospy.get_param("speed"))
        lock = threading.Lock()
        sent = [None]
        live = [0]
        diag = DriverDiagnostics()

        def on_sent(m):
            with lock:
                sent[0] = m.data

        def on_imu(_):
            with lock:
                live[0] += 1

        rospy.Subscriber("virtual_board/data_frames_sent", UInt64, on_sent, queue_size=10)
        rospy.Subscriber("imu/data_raw", AnyMsg, on_imu, queue_size=None)
        bag_dir = tempfile.mkdtemp(prefix="imu_faults_nothing_lost_")
        bag_path = os.path.join(bag_dir, "imu.bag")
        recorder = subprocess.Popen(["rosbag", "record", "--tcpnodelay", "-O", bag_path, "imu/data_raw",
                                     "__name:=faults_recorder"], stdout=subprocess.DEVNULL)
        try:
            stream = rospy.ServiceProxy("imu_board_driver/set_streaming", SetBool)
            stream.wait_for_service(20.0)
            self.assertTrue(wait_for(lambda: live[0] > 400, 30.0), "no data from the driver")
            time.sleep(2.0)  # the recorder subscribed too (it got data since)

            def settled():
                last = None
                for _ in range(60):
                    time.sleep(0.5)
                    with lock:
                        now = (sent[0], live[0], diag.counter("samples lost"), diag.counter("frames decoded"))
                    if last is not None and now == last and now[0] is not None:
                        return now
                    last = now
                self.fail("counts never settled: %s" % (last,))

            self.assertTrue(stream(False).success)
            sent0, live0, lost0, _ = settled()
            t0 = rospy.Time.now()
            self.assertTrue(stream(True).success)
            time.sleep(board_s / speed)
            self.assertTrue(stream(False).success)
            sent1, live1, lost1, _ = settled()
            t1 = rospy.Time.now()
            time.sleep(1.0)
        finally:
            recorder.send_signal(signal.SIGINT)
            recorder.wait(30)
        with rosbag.Bag(bag_path) as bag:
            in_bag = sum(1 for _ in bag.read_messages(topics=["imu/data_raw", "/imu/data_raw"], start_time=t0,
                                                       end_time=t1))
        os.remove(bag_path)
        os.rmdir(bag_dir)
        frames, lost = sent1 - sent0, lost1 - lost0
        print("%.0f s of board time at 400 Hz in %.0f s of wall time (speed %g): %d D frames sent, %d in the bag, "
              "%d counted lost by the driver, %d received here" %
              (board_s, board_s / speed, speed, frames, in_bag, lost, live1 - live0), flush=True)
        self.assertGreater(frames, board_s * 400 * 0.95)
        self.assertEqual(frames, in_bag + lost)
        self.assertEqual(lost, 0)


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "long_nothing_lost", NothingLost)
