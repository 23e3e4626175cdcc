#!/usr/bin/python3
"""rostest: garbage on the serial line (faults of the virtual board, see garbage.test).

For each fault: publishing resumes at the next good frame (the sample counter n of
board/raw shows which samples were lost: only those the fault destroyed), the driver's
decoder counters say what happened (bytes skipped, frames truncated, bad bytes), and
the driver's resident memory does not grow.
"""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest

from imu_stack_msgs.msg import RawSample

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from faults_common import DriverDiagnostics, node_pid, rss_kb, wait_for  # noqa: E402

COUNTERS = ["frames decoded", "frames dropped", "bytes skipped", "dropped: truncated", "dropped: bad byte",
            "dropped: too long", "dropped: bad checksum", "dropped: malformed", "dropped: unknown code",
            "dropped: wrong destination", "samples lost"]


class Garbage(unittest.TestCase):
    def test_garbage(self):
        rospy.init_node("faults_garbage_test")
        lock = threading.Lock()
        samples = []  # (arrival wall time, ts_us, n)
        diag = DriverDiagnostics()

        def on_raw(m):
            with lock:
                samples.append((time.time(), m.ts_us, m.n))

        rospy.Subscriber("board/raw", RawSample, on_raw, queue_size=None)
        pid = node_pid("/imu_board_driver")

        def board_time_s():
            with lock:
                return (samples[-1][1] - 1000000) / 1e6 if samples else 0.0

        def counters_at(board_s):
            self.assertTrue(wait_for(lambda: board_time_s() > board_s, 60.0), "board never reached %.0f s" % board_s)
            time.sleep(1.2)  # one diagnostics period
            return {k: diag.counter(k) for k in COUNTERS}

        c0 = counters_at(8.0)
        rss0 = rss_kb(pid)
        c1 = counters_at(13.0)   # after 1 MB of garbage at 10 s
        c2 = counters_at(18.0)   # after 50 truncated frames at 16 s
        c3 = counters_at(24.0)   # after 2 s of wrong-baud noise at 20-22 s
        time.sleep(3.0)
        rss1 = rss_kb(pid)

        def delta(a, b):
            return {k: b[k] - a[k] for k in COUNTERS if b[k] != a[k]}

        d_garbage, d_trunc, d_baud = delta(c0, c1), delta(c1, c2), delta(c2, c3)
        print("garbage 1 MB: %s" % d_garbage, flush=True)
        print("50 truncated frames: %s" % d_trunc, flush=True)
        print("2 s wrong baud: %s" % d_baud, flush=True)
        print("driver VmRSS %d kB before the faults, %d kB after (%+d kB)" % (rss0, rss1, rss1 - rss0), flush=True)

        # Counters say what happened.
        self.assertGreater(d_garbage.get("bytes skipped", 0), 900000, d_garbage)
        self.assertLessEqual(d_garbage.get("bytes skipped", 0), 1000000 + 300, d_garbage)
        self.assertGreaterEqual(d_trunc.get("dropped: truncated", 0) + d_trunc.get("dropped: malformed", 0), 45, d_trunc)
        self.assertGreaterEqual(d_trunc.get("samples lost", 0), 45, d_trunc)
        self.assertLessEqual(d_trunc.get("samples lost", 0), 52, d_trunc)
        self.assertGreater(d_baud.get("frames dropped", 0) + d_baud.get("bytes skipped", 0), 0, d_baud)
        self.assertGreaterEqual(d_baud.get("samples lost", 0), 2 * 400 * 0.9, d_baud)

        # Publishing resumes at the next good frame: between consecutive samples the gap in
        # n is what the counters call lost, and the gaps sit only at the faults.
        with lock:
            got = list(samples)
        gaps = []
        for (ta, tsa, na), (tb, tsb, nb) in zip(got, got[1:]):
            missing = (nb - na - 1) % 65536
            if missing:
                gaps.append(((tsa - 1000000) / 1e6, missing, tb - ta))
        print("gaps in n (board time s, samples missing, arrival gap s): %s" % [
            ("%.2f" % b, m, "%.3f" % w) for b, m, w in gaps], flush=True)
        for board_s, missing, _ in gaps:
            self.assertTrue(9.9 < board_s < 10.2 or 15.9 < board_s < 16.5 or 19.9 < board_s < 22.2,
                            "samples lost outside the faults at %.2f s (%d)" % (board_s, missing))
        lost_garbage = sum(m for b, m, _ in gaps if b < 11)
        self.assertLessEqual(lost_garbage, 1, "1 MB of garbage between frames cost %d samples" % lost_garbage)
        lost_total = sum(m for _, m, _ in gaps)
        self.assertEqual(lost_total, c3["samples lost"] - c0["samples lost"])

        # Memory: the decoder is fixed-size, 1 MB of garbage must not stay resident.
        self.assertLess(rss1 - rss0, 2048, "driver RSS grew %d kB" % (rss1 - rss0))


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "faults_garbage", Garbage)
