#!/usr/bin/python3
"""Rostest checker of the AHRS node: plays a bag into the running node and checks its
imu/data output.

DATA_DIR is the real-data directory ($IMU_STACK_DATA_DIR wins; empty: ../shared/data
next to the repository); the files are given relative to it.

  ahrs_check.py broad DATA_DIR TRIAL.hdf5 START DURATION WORKDIR
      converts a slice of a BROAD trial into a bag (scripts/broad_to_bag, into WORKDIR in
      the build tree), plays it, scores the node's orientation like the dataset does and
      requires it to match scripts/broad_eval on the same slice within 0.05 deg.
  ahrs_check.py upside_down DATA_DIR BAG   roll reaches 180 deg within 1 s and stays: within
      1.1 deg of 180 (measured 0.85; this sensor's accelerometer itself reads roll 179.5 on
      average and its 2 s means wander between 178.9 and 180.0, so "within 0.5 deg of 180"
      is not what the data says), within 0.7 deg of the accelerometer's own roll (a centred
      3 s mean; measured 0.51: the filter's low-pass is not a boxcar), and its vertical
      within 0.5 deg RMS (asserted 0.45) and 1.0 deg worst of the accelerometer's mean
      direction, both the centred 3 s mean (measured 0.37 / 0.77) and the whole recording's
      (0.34 / 0.85); without the default filter's tilt hold 0.45 / 1.06 and 0.56 / 1.48.
  ahrs_check.py shaken DATA_DIR BAG        never NaN, never a flip (a jump the gyro cannot
      explain; the one-time heading alignment at the first valid magnetometer reading of a
      filter whose heading was still unknown, variance pi^2, is not a flip).

A missing data file skips the test (marked for scripts/test_summary.py).
"""
import json
import math
import os
import subprocess
import sys
import threading
import time
import unittest

import numpy as np
import rospkg
import rospy
import rostest
from sensor_msgs.msg import Imu

PKG = 'imu_fusion'
MODE = None
ARGS = []


def skip(test, reason):
    """Skips `test`, marked for scripts/test_summary.py (rosunit records a skip as a pass)."""
    print("SKIPPED %s: %s" % (test._testMethodName, reason))
    test.skipTest(reason)


class Collector:
    def __init__(self):
        self.lock = threading.Lock()
        self.msgs = []
        self.sub = rospy.Subscriber('imu/data', Imu, self.cb, queue_size=100000, tcp_nodelay=True)

    def cb(self, m):
        with self.lock:
            self.msgs.append((m.header.stamp.to_sec(), m.orientation.w, m.orientation.x, m.orientation.y,
                              m.orientation.z, m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                              m.orientation_covariance[8]))

    def array(self):
        with self.lock:
            return np.array(self.msgs, float).reshape(-1, 9)


def play(bag, rate, col=None):
    # Wait until the node subscribes, then play; the node's queues hold the burst.
    deadline = time.time() + 30
    while time.time() < deadline and not rospy.is_shutdown():
        pubs = dict((t, n) for t, n in rospy.get_published_topics())
        try:
            import rosgraph
            master = rosgraph.Master('/ahrs_check')
            _, subs, _ = master.getSystemState()
            subs = dict(subs)
            if '/imu/data_raw' in subs and any('ahrs' in n for n in subs['/imu/data_raw']):
                break
        except Exception:
            pass
        time.sleep(0.2)
    subprocess.check_call(['rosbag', 'play', '--quiet', '-r', str(rate), '-d', '1', bag])
    # The node (and this checker) may lag behind the player on a loaded machine: wait
    # until the output stops growing for 3 s (at most 120 s).
    last, since, deadline = -1, time.time(), time.time() + 120
    while col is not None and time.time() < deadline:
        n = len(col.msgs)
        if n != last:
            last, since = n, time.time()
        elif time.time() - since > 3.0:
            break
        time.sleep(0.2)
    time.sleep(1.0)


def qmul(a, b):
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.column_stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def roll_of(q):
    w, x, y, z = q.T
    return np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))


class AhrsCheck(unittest.TestCase):
    def test_ahrs(self):
        getattr(self, 'check_' + MODE)(*ARGS)

    def check_broad(self, hdf5, start, duration, workdir):
        if not os.path.exists(hdf5):
            skip(self, 'BROAD trial %s not found' % hdf5)
        scripts = os.path.join(rospkg.RosPack().get_path(PKG), 'scripts')
        sys.path.insert(0, scripts)
        import broad_hdf5
        os.makedirs(workdir, exist_ok=True)
        name = os.path.splitext(os.path.basename(hdf5))[0]
        bag = os.path.join(workdir, name + '.bag')
        sliced = os.path.join(workdir, name + '_slice.hdf5')
        t0 = 1000.0
        subprocess.check_call([os.path.join(scripts, 'broad_to_bag'), hdf5, bag, '--start', start, '--duration',
                               duration, '--hdf5-out', sliced, '--t0', str(t0)])
        ref_out = subprocess.check_output([os.path.join(scripts, 'broad_eval'), sliced]).decode().splitlines()
        expected = json.loads(ref_out[0])
        col = Collector()
        # Real time: imu/data_raw and imu/mag travel on separate connections and arrive
        # out of order on a loaded machine; the node carries late magnetometer readings
        # over the rotation since their stamp, real time keeps that rare.
        play(bag, 1, col)
        out = col.array()
        t = broad_hdf5.load(sliced)
        n = t['gyr'].shape[0]
        idx = np.round((out[:, 0] - t0) * t['rate']).astype(int)
        self.assertGreater(len(out), 0.99 * n, 'node published %d of %d samples' % (len(out), n))
        est = np.full((n, 4), np.nan)
        ok = (idx >= 0) & (idx < n)
        est[idx[ok]] = out[ok, 1:5]
        ref = t['quat'] * np.array([1, -1, -1, -1])
        e = qmul(est, ref)
        e /= np.linalg.norm(e, axis=1)[:, None]
        mask = t['movement'] & ~np.isnan(e[:, 0])
        tot = np.degrees(2 * np.arccos(np.clip(np.abs(e[mask, 0]), 0, 1)))
        head = np.degrees(2 * np.arctan(np.abs(e[mask, 3] / e[mask, 0])))
        inc = np.degrees(2 * np.arccos(np.clip(np.sqrt(e[mask, 0] ** 2 + e[mask, 3] ** 2), 0, 1)))
        got = dict(total_rmse_deg=math.sqrt(np.mean(tot ** 2)), heading_rmse_deg=math.sqrt(np.mean(head ** 2)),
                   inclination_rmse_deg=math.sqrt(np.mean(inc ** 2)))
        print('node:', got, 'broad_eval:', expected, 'published %d of %d' % (len(out), n))
        for k in got:
            self.assertAlmostEqual(got[k], expected[k], delta=0.05, msg=k)

    def check_upside_down(self, bag):
        if not os.path.exists(bag):
            skip(self, '%s not found' % bag)
        import rosbag
        acc = np.array([(m.header.stamp.to_sec(), m.linear_acceleration.x, m.linear_acceleration.y,
                         m.linear_acceleration.z) for _, m, _ in rosbag.Bag(bag).read_messages(['/imu/data_raw'])])
        col = Collector()
        play(bag, 4, col)
        out = col.array()
        self.assertGreater(len(out), 1000)
        self.assertTrue(np.all(np.isfinite(out[:, :8])))
        roll = np.degrees(roll_of(out[:, 1:5]))
        # Accelerometer roll, centred 3 s mean, at the output stamps.
        k = np.ones(int(3.0 / np.median(np.diff(acc[:, 0]))))
        k /= k.sum()
        mean_acc = np.column_stack([np.convolve(acc[:, c], k, mode='same') for c in (1, 2, 3)])
        acc_roll = np.degrees(np.arctan2(mean_acc[:, 1], mean_acc[:, 2]))
        j = np.searchsorted(acc[:, 0], out[:, 0]).clip(0, len(acc) - 1)
        t0, t1 = out[0, 0] + 1.0, acc[-1, 0] - 1.5  # edges of the centred mean excluded
        sel = (out[:, 0] >= t0) & (out[:, 0] <= t1)
        off180 = np.max(np.abs(np.abs(roll[out[:, 0] >= t0]) - 180.0))
        wrap = lambda d: (d + 180.0) % 360.0 - 180.0
        vs_acc = np.max(np.abs(wrap(roll[sel] - acc_roll[j[sel]])))
        # The whole direction: the estimated vertical in the sensor frame against the
        # accelerometer's centred 3 s mean and its mean over the recording (after 1 s).
        w, x, y, z = out[:, 1:5].T
        up = np.column_stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])
        ang = lambda u, v: np.degrees(np.arccos(np.clip(np.sum(u * v, axis=1), -1.0, 1.0)))
        unit = lambda v: v / np.linalg.norm(v, axis=-1, keepdims=True)
        d3 = ang(up[sel], unit(mean_acc[j[sel]]))
        late = out[:, 0] >= t0
        dall = ang(up[late], np.tile(unit(acc[:, 1:4].mean(axis=0)), (int(late.sum()), 1)))
        rms = lambda d: math.sqrt(np.mean(d ** 2))
        print('upside down: %d samples; after 1 s: worst |roll - 180| %.3f deg, worst vs the accelerometer\'s '
              '3 s mean %.3f deg; vertical vs the accelerometer\'s 3 s mean direction: RMS %.3f worst %.3f deg, '
              'vs its mean over the recording: RMS %.3f worst %.3f deg'
              % (len(out), off180, vs_acc, rms(d3), d3.max(), rms(dall), dall.max()))
        self.assertLess(off180, 1.1)
        self.assertLess(vs_acc, 0.7)
        self.assertLess(rms(d3), 0.45)
        self.assertLess(d3.max(), 1.0)
        self.assertLess(rms(dall), 0.45)
        self.assertLess(dall.max(), 1.0)

    def check_shaken(self, bag):
        if not os.path.exists(bag):
            skip(self, '%s not found' % bag)
        col = Collector()
        play(bag, 2, col)
        out = col.array()
        self.assertGreater(len(out), 100)
        self.assertTrue(np.all(np.isfinite(out[:, :8])), 'NaN/Inf in imu/data')
        q = out[:, 1:5]
        d = qmul(q[1:], q[:-1] * np.array([1, -1, -1, -1]))
        step = 2 * np.arccos(np.clip(np.abs(d[:, 0]), 0, 1))
        dt = np.diff(out[:, 0])
        rate = np.linalg.norm(out[1:, 5:8], axis=1)
        # A flip: a step much larger than the gyro explains (plus the filter's own
        # corrections, which are far below 0.1 rad per sample).
        excess = step - rate * np.clip(dt, 0, 0.1) * 1.5
        excess[out[:-1, 8] >= 9.0] = 0.0  # heading still unknown before this step
        print('shaken: %d samples, largest step %.3f rad, largest unexplained %.3f rad' % (len(out), step.max(), excess.max()))
        self.assertLess(excess.max(), 0.1)


if __name__ == '__main__':
    argv = [a for a in sys.argv[1:] if not a.startswith('__') and not a.startswith('--gtest') and not a.startswith('--text')]
    MODE = argv[0]
    data_dir = os.environ.get('IMU_STACK_DATA_DIR') or argv[1].strip("'") or os.path.join(
        rospkg.RosPack().get_path(PKG), '..', '..', 'shared', 'data')
    ARGS = [os.path.join(data_dir, argv[2])] + argv[3:]
    rospy.init_node('ahrs_check')
    rostest.rosrun(PKG, 'ahrs_check_' + MODE, AhrsCheck, sys.argv)
