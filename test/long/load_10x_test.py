#!/usr/bin/python3
"""rostest: the board at 4 kHz (10x) for 60 s with the driver and the estimators on it.

- Every D frame the board wrote is decoded and published, or counted by the driver as
  lost (decoder 'samples lost'): data_frames_sent == imu/data_raw received + counted.
  Counted between two quiet moments (streaming stopped with S0, counts settled), the
  trick of imu_board_driver's driver_virtual_board test.
- CPU % (utime+stime over wall time) and VmRSS of every node are printed.
- The AHRS keeps up: imu/data received ~ imu/data_raw received (it has no diagnostics,
  so the counts are the evidence); the figures are printed either way.
- The navigation filter keeps up: its diagnostics' IMU counters (accepted, rejected,
  gaps bridged) grow by as many samples as the driver published (a subscriber that
  falls behind loses messages from its queue silently), read at each quiet point after
  one R1 sample made it publish them; odometry/filtered comes at its publish_rate_hz,
  and its history ("history entries") never exceeds its bound.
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
from diagnostic_msgs.msg import DiagnosticArray
from imu_stack_msgs.srv import SendFrame
from rospy.msg import AnyMsg
from std_msgs.msg import UInt64
from std_srvs.srv import SetBool

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "faults"))
from faults_common import DriverDiagnostics, ProcessMeter, report, wait_for  # noqa: E402

TOPICS = ["imu/data_raw", "imu/data", "imu/mag", "pressure", "altitude", "gps/nmea_sentence", "gps/fix",
          "odometry/filtered"]
NAV_HISTORY_MAX = 8192  # imu_fusion's nav::Navigator::kMaxHistory


class NavigationDiagnostics:
    """The navigation filter's status: IMU samples it handled, the largest history seen."""

    def __init__(self):
        self.lock = threading.Lock()
        self.imu_handled = None
        self.history_max = -1
        self.statuses = 0
        rospy.Subscriber("diagnostics", DiagnosticArray, self.on_diag, queue_size=50)

    def on_diag(self, m):
        for s in m.status:
            values = {kv.key: kv.value for kv in s.values}
            if not s.name.startswith("navigation") or "history entries" not in values:
                continue
            with self.lock:
                self.statuses += 1
                self.imu_handled = sum(int(float(values[k])) for k in ("imu accepted", "imu rejected",
                                                                       "imu gaps bridged"))
                self.history_max = max(self.history_max, int(float(values["history entries"])))

    def handled(self):
        with self.lock:
            return self.imu_handled

    def status_count(self):
        with self.lock:
            return self.statuses


class Load10x(unittest.TestCase):
    def test_load(self):
        rospy.init_node("faults_load_test")
        stream_s = float(rospy.get_param("stream_s", 60.0))
        lock = threading.Lock()
        counts = {t: 0 for t in TOPICS}
        sent = [None]
        diag = DriverDiagnostics()
        nav = NavigationDiagnostics()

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
        meter = ProcessMeter(["/imu_board_driver", "/virtual_board", "/ahrs", "/baro_altitude", "/gps_nmea_bridge",
                              "/navigation"])
        stream = rospy.ServiceProxy("imu_board_driver/set_streaming", SetBool)
        stream.wait_for_service(20.0)
        request = rospy.ServiceProxy("imu_board_driver/send_frame", SendFrame)
        self.assertTrue(wait_for(lambda: counts["imu/data_raw"] > 4000, 30.0), "no data from the driver")
        # The navigation filter initialised (rest window, first fix) before the window opens.
        self.assertTrue(wait_for(lambda: counts["odometry/filtered"] > 0, 60.0), "no odometry/filtered")

        def stable():
            # The board's D frames, the driver's own counts and the IMU topics stand still
            # once streaming stopped (the GPS goes on: its sentences do not take part).
            # Three equal readings 0.5 s apart: the driver's diagnostics (published at
            # least once a second) have been sent since the last sample.
            last, same = None, 0
            for _ in range(60):
                time.sleep(0.5)
                with lock:
                    now = (sent[0], {t: counts[t] for t in ("imu/data_raw", "imu/data")},
                           diag.counter("samples lost"), diag.counter("imu messages"), nav.handled())
                same = same + 1 if now == last else 0
                if same >= 2 and now[0] is not None:
                    with lock:
                        return now[0], dict(counts), now[2], now[3], now[4]
                last = now
            self.fail("counts never settled: %s" % (last,))

        def settled():
            stable()
            # The navigation filter publishes its diagnostics from its IMU callback, at most
            # once a second: one more sample (an R1 answer), over a second after the last,
            # makes it publish its count up to there.
            statuses = nav.status_count()
            self.assertTrue(request(frame="R1").success)
            self.assertTrue(wait_for(lambda: nav.status_count() > statuses, 10.0),
                            "no navigation diagnostics after R1")
            return stable()

        self.assertTrue(stream(False).success)
        sent0, c0, lost0, pub0, nav0 = settled()
        meter.start()
        self.assertTrue(stream(True).success)
        time.sleep(stream_s)
        self.assertTrue(stream(False).success)
        figures = meter.stop()
        sent1, c1, lost1, pub1, nav1 = settled()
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
        nav_handled = nav1 - nav0
        nav_ratio = nav_handled / max(1, published)
        odom_hz = d["odometry/filtered"] / stream_s
        print("navigation: %d IMU samples handled of %d published (%.4f, %s), odometry/filtered %.1f Hz, "
              "history at most %d entries (bound %d)" %
              (nav_handled, published, nav_ratio, "keeps up" if nav_ratio > 0.999 else "DOES NOT keep up", odom_hz,
               nav.history_max, NAV_HISTORY_MAX), flush=True)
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
        self.assertGreater(nav_ratio, 0.999, "the navigation filter did not keep up with 4 kHz")
        # publish_rate_hz 50 (config/navigation.yaml), on the IMU stamps
        self.assertGreater(odom_hz, 45.0, "odometry/filtered below its 50 Hz")
        self.assertGreaterEqual(nav.history_max, 0, "no navigation diagnostics with 'history entries'")
        self.assertLessEqual(nav.history_max, NAV_HISTORY_MAX, "the navigation history grew past its bound")
        for name, f in figures.items():
            self.assertLess(f["rss_kb_end"] - f["rss_kb_start"], 20000, "%s grew: %s" % (name, f))


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "faults_load_10x", Load10x)
