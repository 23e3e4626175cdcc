#!/usr/bin/python3
"""rostest: a short bag played in a loop (rosbag play -l --clock, /use_sim_time true).

The test writes a 6 s recording of a still board (imu/data_raw, imu/mag, pressure,
gps/fix) and plays it three times over. At each loop /clock and every stamp jump back
by 6 s. Documented behaviour: the AHRS resets its filter ("time jumped backwards",
imu_fusion README) and baro_altitude resets its estimator (~time_jump_back_s 1 s,
counter resets_on_time_jump), and the navigation filter resets ("ROS time jumped back" in its
log; its counters start over with it) with a history that stays bounded. Checked: all three reset at every loop,
no output is ever
non-finite, the orientation never jumps more than its reported uncertainty allows, and
every altitude lies within 3 sigma (+0.5 m) of the altitude of the first loop.
"""
import math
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
from imu_stack_msgs.msg import Altitude
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Log
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import still_board  # noqa: E402
from faults_common import wait_for  # noqa: E402

BAG_S = 6.0
LOOPS = 3


class BagLoop(unittest.TestCase):
    def test_bag_loop(self):
        tmp = tempfile.mkdtemp(prefix="imu_faults_bag_loop_")
        path = os.path.join(tmp, "still.bag")
        with rosbag.Bag(path, "w") as bag:
            for k in range(int(BAG_S * 100)):
                stamp = rospy.Time(1000.0 + k * 0.01)
                for topic, m in still_board.messages(k, stamp):
                    bag.write(topic, m, stamp)

        rospy.init_node("faults_time_bag_loop_test")
        lock = threading.Lock()
        orient, alts, problems, warnings, diag, nav_diag, odoms = [], [], [], [], {}, {}, []

        def on_imu(m):
            with lock:
                orient.append(m)
                bad = list(still_board.non_finite(m))
                if bad:
                    problems.append(("imu/data", bad))

        def on_alt(m):
            with lock:
                alts.append(m)
                bad = list(still_board.non_finite(m))
                if bad:
                    problems.append(("altitude", bad))

        def on_odom(m):
            with lock:
                odoms.append(m)
                bad = list(still_board.non_finite(m))
                if bad:
                    problems.append(("odometry/filtered", bad))

        def on_log(m):
            if m.level >= Log.WARN:
                with lock:
                    warnings.append((m.name, m.msg))

        def on_diag(m):
            for s in m.status:
                if s.name.startswith("baro_altitude"):
                    with lock:
                        diag.update({kv.key: kv.value for kv in s.values})
                if s.name.startswith("navigation"):
                    with lock:
                        nav_diag.update({kv.key: kv.value for kv in s.values})

        rospy.Subscriber("imu/data", Imu, on_imu, queue_size=None)
        rospy.Subscriber("altitude", Altitude, on_alt, queue_size=None)
        rospy.Subscriber("odometry/filtered", Odometry, on_odom, queue_size=None)
        rospy.Subscriber("/rosout", Log, on_log, queue_size=1000)
        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=50)
        time.sleep(2.0)  # the nodes subscribe (rosbag play has no wait for subscribers)
        player = subprocess.Popen(["rosbag", "play", "-l", "--clock", "-q", "--hz=200", path,
                                   "__name:=faults_player"], stdout=subprocess.DEVNULL)
        try:
            # Until every loop has come round (slower than real time on a loaded machine).
            time.sleep(BAG_S * LOOPS)
            wait_for(lambda: sum(1 for n, w in warnings if n == "/ahrs" and "backwards" in w) >= LOOPS - 1 and
                     sum(1 for n, w in warnings if n == "/baro_altitude" and "jumped back" in w) >= LOOPS - 1 and
                     sum(1 for n, w in warnings if n == "/navigation" and "jumped back" in w) >= LOOPS - 1, 60.0)
            time.sleep(1.0)
        finally:
            player.send_signal(signal.SIGINT)
            player.wait(20)
            os.remove(path)
            os.rmdir(tmp)

        with lock:
            resets_baro = sum(1 for n, w in warnings if n == "/baro_altitude" and "jumped back" in w)
            resets_ahrs = sum(1 for n, w in warnings if n == "/ahrs" and "backwards" in w)
            o, a = list(orient), list(alts)
            nav_resets = sum(1 for n, w in warnings if n == "/navigation" and "ROS time jumped back" in w)
            nav_history = int(float(nav_diag.get("history entries", -1)))
            n_odom = len(odoms)
        jumps = [max(0.0, a_.header.stamp.to_sec() - b_.header.stamp.to_sec()) for a_, b_ in zip(o, o[1:])]
        steps = [still_board.quat_angle_deg(p.orientation, q.orientation) for p, q in zip(o, o[1:])]
        sigma_deg = [math.degrees(math.sqrt(max(m.orientation_covariance[0], m.orientation_covariance[4],
                                                m.orientation_covariance[8]))) for m in o]
        # The first output after a (re)start is the accelerometer + magnetometer alignment
        # (imu_fusion README, "Time, clipping, magnets"), so the steps across a restart are
        # held to 3 sigma like every other (they used to be exempt: the first output was
        # yaw 0 and the next one turned by the true heading).
        first_after_start = {0} | {i + d for i, j in enumerate(jumps) if j > 1.0 for d in (0, 1)}
        unaligned = sum(1 for i, (st, sd) in enumerate(zip(steps, sigma_deg[1:]))
                        if i in first_after_start and st > 3.0 * max(sd, 0.1))
        worst = max([st / max(sd, 0.1) for st, sd in zip(steps, sigma_deg[1:])] or [0.0])
        print("AHRS steps beyond 3 sigma right after a (re)start: %d of %d starts" %
              (unaligned, len(first_after_start)), flush=True)
        # Against the altitude the node settled at in the first loop (its absolute value is
        # a separate, reported question: 0 m here for a 220 m field, see test/README.md).
        alt_ref = sorted(m.altitude_msl_m for m in a[:len(a) // LOOPS])[len(a) // LOOPS // 2] if a else 0.0
        alt_err = [abs(m.altitude_msl_m - alt_ref) - 3.0 * math.sqrt(max(m.altitude_msl_variance_m2, 0))
                   for m in a]
        print("altitude settled at %.2f m MSL (truth %.0f m)" % (alt_ref, still_board.ALT_MSL_M), flush=True)
        print("%d loops of a %.0f s bag: %d imu/data, %d altitude; resets: AHRS %d, baro_altitude %d; "
              "stamp jumps back: %d; largest orientation step %.3f deg (%.2f of its sigma); "
              "largest altitude error beyond 3 sigma %.2f m" %
              (LOOPS, BAG_S, len(o), len(a), resets_ahrs, resets_baro, sum(1 for j in jumps if j > 1.0),
               max(steps or [0]), worst, max(alt_err or [0])), flush=True)
        for i, (st, sd) in enumerate(zip(steps, sigma_deg[1:])):
            if st > 3.0 * max(sd, 0.1):
                print("orientation step %.2f deg (sigma %.2f deg) at stamp %.3f -> %.3f" %
                      (st, sd, o[i].header.stamp.to_sec(), o[i + 1].header.stamp.to_sec()), flush=True)
        for m in a:
            if abs(m.altitude_msl_m - alt_ref) > 3.0 * math.sqrt(max(m.altitude_msl_variance_m2, 0)) + 0.5:
                print("altitude %.2f m (sigma %.2f m, source %d) at stamp %.3f" %
                      (m.altitude_msl_m, math.sqrt(max(m.altitude_msl_variance_m2, 0)), m.source,
                       m.header.stamp.to_sec()), flush=True)
        self.assertEqual(problems[:5], [])
        self.assertGreater(len(o), BAG_S * 100 * 0.5)
        self.assertGreater(len(a), BAG_S * 20 * 0.25)
        self.assertGreaterEqual(resets_ahrs, LOOPS - 1, warnings[-10:])
        self.assertGreaterEqual(resets_baro, LOOPS - 1, diag)
        self.assertEqual(unaligned, 0, "an unaligned output after a (re)start")
        self.assertLess(worst, 3.0, "an orientation step beyond 3 sigma")
        self.assertLess(max(alt_err or [0]), 0.5, "an altitude jump outside 3 sigma")
        print("navigation: %d odometry/filtered, %d resets on time jumps, history %d entries" %
              (n_odom, nav_resets, nav_history), flush=True)
        self.assertGreaterEqual(nav_resets, LOOPS - 1, warnings[-10:])
        self.assertTrue(0 <= nav_history <= 8192, nav_diag)
        self.assertGreater(n_odom, 0, "the navigation filter published nothing")


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "faults_time_bag_loop", BagLoop)
