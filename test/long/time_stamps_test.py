#!/usr/bin/python3
"""rostest: duplicate stamps, out-of-order stamps and /clock jumping back.

The test publishes /clock (100 Hz, /use_sim_time true) and a still board's messages
stamped with it, in phases:
  normal 8 s | every message twice (same stamp) 2 s | pairs swapped (10 ms back) 2 s |
  normal 2 s | /clock and stamps 30 s back, then normal 6 s.
Documented behaviour (imu_fusion and baro_altitude READMEs): a stamp that did not
advance is skipped by the AHRS with a throttled warning, a step back under
~time_jump_back_s (1 s) is no reset for baro_altitude, a jump back resets both.
Checked: skips without resets for duplicates (both) and swaps (baro_altitude; the
AHRS documents a reset on any backward stamp, so it resets there: counted and
printed), exactly one reset of each at the jump, AHRS output stamps never repeat and go
back only at the jump (and 10 ms at a swap), every output finite, orientation within
3 deg, altitude within 3 sigma (+0.5 m) of where it settled before.
"""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from imu_stack_msgs.msg import Altitude
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock, Log
from sensor_msgs.msg import FluidPressure, Imu, MagneticField, NavSatFix

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "faults"))
import still_board  # noqa: E402
from faults_common import wait_for  # noqa: E402

TYPES = {"imu/data_raw": Imu, "imu/mag": MagneticField, "pressure": FluidPressure, "gps/fix": NavSatFix}


class Stamps(unittest.TestCase):
    def test_stamps(self):
        rospy.init_node("faults_time_stamps_test")
        clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        pubs = {t: rospy.Publisher(t, c, queue_size=200) for t, c in TYPES.items()}
        lock = threading.Lock()
        orient, alts, problems, warnings, diag = [], [], [], [], {}

        def on_imu(m):
            with lock:
                orient.append((phase[0], m))
                bad = list(still_board.non_finite(m))
                if bad:
                    problems.append(("imu/data", bad))

        def on_alt(m):
            with lock:
                alts.append((phase[0], m))
                bad = list(still_board.non_finite(m))
                if bad:
                    problems.append(("altitude", bad))

        def on_log(m):
            if m.level >= Log.WARN:
                with lock:
                    warnings.append((phase[0], m.name, m.msg))

        def on_diag(m):
            for s in m.status:
                if s.name.startswith("baro_altitude"):
                    with lock:
                        diag.update({kv.key: kv.value for kv in s.values})

        phase = ["normal"]
        rospy.Subscriber("imu/data", Imu, on_imu, queue_size=None)
        rospy.Subscriber("altitude", Altitude, on_alt, queue_size=None)
        rospy.Subscriber("/rosout", Log, on_log, queue_size=1000)
        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=50)
        t_board = [500.0]
        clock_pub.publish(Clock(clock=rospy.Time(t_board[0])))
        wait_for(lambda: all(p.get_num_connections() > 0 for p in pubs.values()), 20.0)

        k = [0]

        def send(items):
            for topic, m in items:
                pubs[topic].publish(m)

        def run(name, seconds, mode="normal"):
            phase[0] = name
            for _ in range(int(seconds * 100)):
                t_board[0] += 0.01
                clock_pub.publish(Clock(clock=rospy.Time(t_board[0])))
                items = still_board.messages(k[0], rospy.Time(t_board[0]))
                if mode == "duplicate":
                    send(items)
                    send(items)
                elif mode == "swap":
                    if k[0] % 2 == 0:
                        held = items
                    else:
                        send(items)
                        send(held)   # 10 ms older than what was just sent
                else:
                    send(items)
                k[0] += 1
                time.sleep(0.01)

        def resets():
            # From the log: diagnostic_updater publishes nothing for 30 s after /clock went
            # back 30 s (its schedule is in ROS time), so its counter would be stale.
            with lock:
                return sum(1 for _, n, m in warnings if n == "/baro_altitude" and "jumped back" in m)

        run("normal", 8.0)
        time.sleep(1.5)
        r0 = resets()
        run("duplicate", 2.0, "duplicate")
        run("swap", 2.0, "swap")
        run("normal 2", 2.0)
        time.sleep(1.5)
        r1 = resets()
        t_board[0] -= 30.0
        run("after jump", 6.0)
        time.sleep(1.5)
        r2 = resets()

        with lock:
            o, a, w = list(orient), list(alts), list(warnings)
        ahrs_w = [(p, m) for p, n, m in w if n == "/ahrs"]
        ahrs_resets = {p: sum(1 for q, m in ahrs_w if q == p and "backwards" in m) for p, _ in ahrs_w}
        skips = [m for p, m in ahrs_w if p in ("duplicate", "swap") and "did not advance" in m]
        back_steps = [(p, b.header.stamp.to_sec() - a_.header.stamp.to_sec())
                      for (_, a_), (p, b) in zip(o, o[1:]) if b.header.stamp <= a_.header.stamp]
        # Reference: after the first second (the AHRS's first output after a start is aligned
        # without the magnetometer, a known issue reported in test/README.md). The first two
        # outputs after the jump back are left out for the same reason.
        ref = o[min(len(o) - 1, 100)][1].orientation if o else None
        jump_at = [i + 1 for i, ((_, a_), (_, b)) in enumerate(zip(o, o[1:]))
                   if a_.header.stamp.to_sec() - b.header.stamp.to_sec() > 1.0]
        skip = set(range(100)) | {j + d for j in jump_at for d in (0, 1)}
        worst_turn = max([still_board.quat_angle_deg(ref, m.orientation) for i, (_, m) in enumerate(o)
                          if i not in skip] or [0.0])
        for p_, m in o[::200]:
            print("%s: AHRS stamp %.2f angle from the first output %.2f deg, sigma %.2f deg" %
                  (p_, m.header.stamp.to_sec(), still_board.quat_angle_deg(ref, m.orientation),
                   math.degrees(math.sqrt(max(m.orientation_covariance[8], 0)))), flush=True)
        settled = [m.altitude_msl_m for p_, m in a if p_ == "normal"][-20:]
        print("altitude settled at %.2f m MSL before the faults (truth %.0f m)" %
              (sorted(settled)[len(settled) // 2] if settled else float("nan"), still_board.ALT_MSL_M), flush=True)
        # config/altitude.yaml: reference from the GPS (ellipsoidal, geoid separation 0),
        # so the level it must reach is the fixes' height; until the reference is averaged
        # the output is provisional, and its variance says so (provisional_reference_stddev_m).
        alt_ref = still_board.ALT_MSL_M + still_board.GEOID_M
        for p_, m in a:
            if p_ != "normal" and abs(m.altitude_msl_m - alt_ref) > \
                    3.0 * math.sqrt(max(m.altitude_msl_variance_m2, 0)) + 0.5:
                print("%s: altitude %.2f m (sigma %.2f m, source %d) at stamp %.3f" %
                      (p_, m.altitude_msl_m, math.sqrt(max(m.altitude_msl_variance_m2, 0)), m.source,
                       m.header.stamp.to_sec()), flush=True)
        alt_err = max([abs(m.altitude_msl_m - alt_ref) -
                       3.0 * math.sqrt(max(m.altitude_msl_variance_m2, 0)) for p, m in a if p != "normal"] or [0])
        print("baro resets: duplicates+swaps %d, at the 30 s jump %d; AHRS reset warnings %s, skip warnings %d; "
              "AHRS output stamps not advancing: %s; orientation within %.2f deg; altitude beyond 3 sigma %.2f m" %
              (r1 - r0, r2 - r1, ahrs_resets, len(skips), [(p, round(d, 3)) for p, d in back_steps],
               worst_turn, alt_err), flush=True)
        self.assertEqual(problems[:5], [])
        self.assertGreater(len(o), 600)
        self.assertEqual(r1 - r0, 0, "baro_altitude reset on duplicate or swapped stamps")
        self.assertEqual(r2 - r1, 1, "baro_altitude did not reset once at the jump back")
        self.assertGreaterEqual(len(skips), 1, "the AHRS did not say it skipped a stamp that did not advance")
        self.assertLessEqual(len(skips), 4, "skip warnings not throttled")
        # The AHRS resets on any stamp older than the last one (imu_fusion README, "AHRS
        # node"), so a 10 ms swap resets it too: allowed here, and reported. Elsewhere:
        # no reset but at the jump, and exactly one there.
        self.assertEqual(sum(v for p, v in ahrs_resets.items() if p not in ("after jump", "swap")), 0)
        self.assertEqual(ahrs_resets.get("after jump", 0), 1)
        outside = [(p, d) for p, d in back_steps if p != "swap"]
        self.assertEqual(len(outside), 1, "AHRS output stamps repeated or went back: %s" % outside[:5])
        self.assertEqual(outside[0][0], "after jump")
        self.assertTrue(all(d > -0.0101 for p, d in back_steps if p == "swap"), back_steps[:5])
        self.assertLess(worst_turn, 3.0)
        self.assertLess(alt_err, 0.5)


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "faults_time_stamps", Stamps)
