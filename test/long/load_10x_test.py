#!/usr/bin/python3
"""rostest: the board at 4 kHz (10x) for 60 s with the driver and the estimators on it.

- Every D frame the board wrote is decoded and published, or counted by the driver as
  lost (decoder 'samples lost'): data_frames_sent == imu/data_raw received + counted.
  Counted between two quiet moments (streaming stopped with S0, counts settled), the
  trick of imu_board_driver's driver_virtual_board test.
- CPU % (utime+stime over wall time) and VmRSS of every node are printed.
- The AHRS keeps up: imu/data received ~ imu/data_raw received (it has no diagnostics,
  so the counts are the evidence); the figures are printed either way.
Messages are counted as AnyMsg (never deserialised) with unbounded queues, so this
process is not the bottleneck.
"""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from rospy.msg import AnyMsg
from std_msgs.msg import UInt64
from std_srvs.srv import SetBool

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "faults"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "faults"))
from faults_common import DriverDiagnostics, ProcessMeter, report, wait_for  # noqa: E402

TOPICS = ["imu/data_raw", "imu/data", "imu/mag", "pressure", "altitude", "gps/nmea_sentence", "gps/fix"]


class Load10x(unittest.TestCase):
    def test_load(self):
        rospy.init_node("faults_load_test")
        stream_s = float(rospy.get_param("stream_s", 60.0))
        lock = threading.Lock()
        counts = {t: 0 for t in TOPICS}
        sent = [None]
        diag = DriverDiagnostics()

        def counter(topic):
            def cb(_):
                with lock:
                    counts[topic] += 1
            return cb

        for t in TOPICS:
            rospy.Subscriber(t, AnyMsg, counter(t), queue_size=None, buff_size=1 << 22)

        def on_sent(m):
            with lock:
                sent[0] = m.data

        rospy.Subscriber("virtual_board/data_frames_sent", UInt64, on_sent, queue_size=10)
        meter = ProcessMeter(["/imu_board_driver", "/virtual_board", "/ahrs", "/baro_altitude", "/gps_nmea_bridge"])
        stream = rospy.ServiceProxy("imu_board_driver/set_streaming", SetBool)
        stream.wait_for_service(20.0)
        self.assertTrue(wait_for(lambda: counts["imu/data_raw"] > 4000, 30.0), "no data from the driver")

        def settled():
            # The board's D frames, the driver's own counts and the IMU topics stand still
            # once streaming stopped (the GPS goes on: its sentences do not take part).
            last = None
            for _ in range(60):
                time.sleep(0.5)
                with lock:
                    now = (sent[0], {t: counts[t] for t in ("imu/data_raw", "imu/data")},
                           diag.counter("samples lost"), diag.counter("imu messages"))
                if last is not None and now == last and now[0] is not None:
                    with lock:
                        return now[0], dict(counts), now[2], now[3]
                last = now
            self.fail("counts never settled: %s" % (last,))

        self.assertTrue(stream(False).success)
        sent0, c0, lost0, pub0 = settled()
        meter.start()
        self.assertTrue(stream(True).success)
        time.sleep(stream_s)
        self.assertTrue(stream(False).success)
        figures = meter.stop()
        sent1, c1, lost1, pub1 = settled()
        self.assertTrue(stream(True).success)

        d = {t: c1[t] - c0[t] for t in TOPICS}
        frames, lost, published = sent1 - sent0, lost1 - lost0, pub1 - pub0
        print("%.0f s at 4 kHz: %d D frames sent, %d imu/data_raw published by the driver, %d counted "
              "lost, %d unaccounted; %d received by this (Python) test" %
              (stream_s, frames, published, lost, frames - published - lost, d["imu/data_raw"]), flush=True)
        print("messages: %s" % d, flush=True)
        ratio = d["imu/data"] / max(1, d["imu/data_raw"])
        print("AHRS: imu/data / imu/data_raw = %.4f (%s)" % (ratio, "keeps up" if ratio > 0.99 else "DOES NOT keep up"),
              flush=True)
        report(figures)

        self.assertGreater(frames, stream_s * 4000 * 0.9, "the board did not stream at 4 kHz")
        # The stack's own accounting: every D frame published or counted as lost. A slow
        # subscriber (this Python test at 8000 messages/s) may still miss messages in
        # roscpp's per-subscriber publisher queue; that is printed above, not asserted.
        self.assertEqual(frames, published + lost, "frames silently lost in the driver")
        self.assertGreater(d["imu/data_raw"], 0.95 * published)
        self.assertGreater(d["imu/mag"], stream_s * 70 * 0.9)
        self.assertGreater(d["altitude"], 0)
        self.assertGreater(ratio, 0.99, "the AHRS did not keep up with 4 kHz")
        for name, f in figures.items():
            self.assertLess(f["rss_kb_end"] - f["rss_kb_start"], 20000, "%s grew: %s" % (name, f))


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "faults_load_10x", Load10x)
