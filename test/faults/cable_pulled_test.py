#!/usr/bin/python3
"""rostest: the serial cable pulled and plugged back, twice (2 s and 5 s without a device).

While the device path is gone the driver process lives, says ERROR on its 'connection'
diagnostics, and after the path is back it says OK again and publishes imu/data_raw
within 2 s of the new device appearing. The device path is watched from here every
10 ms, so the figures are the driver's, not the virtual board's schedule.
"""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from rospy.msg import AnyMsg

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from faults_common import DriverDiagnostics, node_pid, wait_for  # noqa: E402


class CablePulled(unittest.TestCase):
    def test_cable_pulled_twice(self):
        rospy.init_node("faults_cable_test")
        port = rospy.get_param("port")
        lock = threading.Lock()
        arrivals = []
        diag = DriverDiagnostics()

        def on_imu(_):
            with lock:
                arrivals.append(time.time())

        rospy.Subscriber("imu/data_raw", AnyMsg, on_imu, queue_size=None)
        pid = node_pid("/imu_board_driver")

        # The device path watched: (time it vanished, time it came back).
        outages = []
        stop = threading.Event()

        def watch():
            present, since = os.path.exists(port), None
            while not stop.is_set():
                now_present = os.path.exists(port)
                t = time.time()
                if present and not now_present:
                    since = t
                elif not present and now_present and since is not None:
                    outages.append((since, t))
                present = now_present
                time.sleep(0.01)

        watcher = threading.Thread(target=watch, daemon=True)
        watcher.start()
        self.assertTrue(wait_for(lambda: len(arrivals) > 400, 30.0), "no imu/data_raw at all")
        self.assertTrue(wait_for(lambda: len(outages) >= 2, 60.0), "the device path never vanished twice: %s" % outages)
        back = outages[-1][1]
        self.assertTrue(wait_for(lambda: diag.connection.get("level") == 0 and
                                 any(t > back + 0.1 and lvl == 0 for t, lvl, _ in diag.levels), 10.0),
                        "diagnostics not OK after the second plug: %s" % diag.connection)
        time.sleep(1.0)
        stop.set()
        watcher.join()

        self.assertTrue(os.path.exists("/proc/%d" % pid), "the driver process died")
        self.assertEqual(node_pid("/imu_board_driver"), pid, "the driver was restarted, not the same process")
        with lock:
            times = list(arrivals)
        for gone, returned in outages:
            absent_s = returned - gone
            after = [t for t in times if t > returned]
            self.assertTrue(after, "no data after the device came back")
            resume_s = after[0] - returned
            # Diagnostics go out about once a second: every one between the loss (+0.3 s to
            # notice) and the first data again (-0.2 s) must say ERROR.
            during = [lvl for t, lvl, _ in diag.levels if gone + 0.3 < t < after[0] - 0.2]
            last_before = max([t for t in times if t <= gone + 0.5] or [gone])
            print("device gone %.2f s: last data %.2f s before it vanished... resumed %.2f s after it came back; "
                  "levels while gone %s" % (absent_s, gone - last_before, resume_s, during), flush=True)
            rospy.loginfo("outage %.2f s: resume %.2f s after the device came back", absent_s, resume_s)
            self.assertLess(resume_s, 2.0)
            self.assertTrue(during and all(lvl == 2 for lvl in during),
                            "diagnostics not ERROR while the device was gone: %s; all: %s" %
                            (during, [("%.2f" % (t - gone), lvl) for t, lvl, _ in diag.levels]))
            # Nothing published while there was no device (stale buffers would show up here).
            self.assertFalse([t for t in times if gone + 0.3 < t < returned],
                             "imu/data_raw while the device was gone")
        self.assertGreaterEqual(int(diag.connection.get("reconnects", 0)), 2, diag.connection)
        self.assertEqual(diag.connection.get("level"), 0, diag.connection)


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "faults_cable_pulled", CablePulled)
