#!/usr/bin/python3
"""rostest: on sim time, frames read before the first /clock are dropped and counted.

A stamp taken before the clock runs is zero-based (1970): every consumer would see the
first real stamp as a jump of decades (baro_altitude fell back to its provisional
reference for good). The board streams from the start; this test publishes /clock only
after 3 s of wall time, from an epoch far from zero.
"""
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

EPOCH_S = 1.8e9


class SimTimeStart(unittest.TestCase):
    def test_no_stamp_before_the_clock(self):
        rospy.init_node("driver_sim_time_start_test")
        lock = threading.Lock()
        stamps = []
        dropped = []

        def on_imu(m):
            with lock:
                stamps.append(m.header.stamp.to_sec())

        def on_diag(m):
            for s in m.status:
                for kv in s.values:
                    if kv.key == "frames before /clock (dropped)":
                        with lock:
                            dropped.append(int(kv.value))

        rospy.Subscriber("imu/data_raw", Imu, on_imu, queue_size=5000)
        rospy.Subscriber("diagnostics", DiagnosticArray, on_diag, queue_size=10)
        clock = rospy.Publisher("/clock", Clock, queue_size=10)

        time.sleep(3.0)  # the board streams, nobody publishes /clock
        with lock:
            self.assertEqual(stamps, [], "published before the clock ran: stamps %s" % stamps[:3])

        start = time.time()
        while time.time() - start < 6.0:
            clock.publish(Clock(clock=rospy.Time.from_sec(EPOCH_S + time.time() - start)))
            time.sleep(0.005)
        with lock:
            self.assertGreater(len(stamps), 200, "no data once the clock ran")
            self.assertGreaterEqual(min(stamps), EPOCH_S - 1.0, "a stamp from before the clock: %.3f" % min(stamps))
            self.assertTrue(dropped and max(dropped) > 0, "dropped frames not counted: %s" % dropped[-3:])
        rospy.loginfo("%d samples on the clock, first stamp %.3f s after its start; %d frames dropped before it",
                      len(stamps), min(stamps) - EPOCH_S, max(dropped))


if __name__ == "__main__":
    rostest.rosrun("imu_board_driver", "driver_sim_time_start", SimTimeStart)
