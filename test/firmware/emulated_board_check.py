#!/usr/bin/python3
"""The emulated board (launch/emulated_board.launch) checked from outside: the stream's
rate and no lost frame by n, S0/S1, G600 through the gather service, R3 answered, a bad
command refused with an E frame while streaming goes on, the driver resuming after QEMU
is killed and started again, board/imu against the host's run of the same filter on
the same frames (filter_replay), and a sensor the server stops answering showing in the
driver's diagnostics within 1 s."""
import glob
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from imu_stack_msgs.msg import RawSample
from imu_stack_msgs.srv import Gather, SendFrame
from sensor_msgs.msg import Imu

PKG = 'imu_stack_tests'


def find_image():
    for prefix in os.environ.get('CMAKE_PREFIX_PATH', '').split(':'):
        p = os.path.join(prefix, 'share', 'imu_board_firmware', 'image', 'emulated.elf')
        if prefix and os.path.isfile(p):
            return p
    return None


def find_replay():
    for prefix in os.environ.get('CMAKE_PREFIX_PATH', '').split(':'):
        p = os.path.join(prefix, 'lib', 'imu_board_firmware', 'filter_replay')
        if prefix and os.path.isfile(p):
            return p
    return None


SKIP = None
if not shutil.which('qemu-system-arm'):
    SKIP = 'qemu-system-arm not installed'
elif not find_image():
    SKIP = 'no firmware image (arm-none-eabi-g++ missing at build time)'


class EmulatedBoard(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('emulated_board_check')
        cls.rate = None
        cls.raw = []       # (stamp, n, counts...)
        cls.imu_stamps = []
        cls.board = []     # (stamp, q)
        cls.diag = []      # (wall time, status list)
        rospy.Subscriber('imu/data_raw', Imu, lambda m: cls.imu_stamps.append((time.time(), m.header.stamp.to_sec())),
                         queue_size=1000)
        rospy.Subscriber('board/raw', RawSample, lambda m: cls.raw.append(m), queue_size=1000)
        rospy.Subscriber('board/imu', Imu, lambda m: cls.board.append(m), queue_size=1000)
        rospy.Subscriber('/diagnostics', DiagnosticArray, lambda m: cls.diag.append((time.time(), m.status)),
                         queue_size=100)

    @classmethod
    def tearDownClass(cls):
        # The run's capture, pid file, control FIFO and socket (the processes keep theirs open).
        run = rospy.get_param('~run', '')
        for p in glob.glob(run + '_*') if run else []:
            if not os.path.islink(p):
                os.unlink(p)

    def setUp(self):
        if SKIP:
            print('SKIPPED %s: %s' % (self._testMethodName, SKIP))  # marker for scripts/test_summary.py
            self.skipTest(SKIP)
        if self.rate is None:
            type(self).rate = self.configured_rate()

    def configured_rate(self):
        """The image's rate: the rate_hz param, else firmware_rate_hz of its first L frame."""
        if rospy.has_param('~rate_hz'):
            return float(rospy.get_param('~rate_hz'))
        found = []

        def reported():
            m = re.search(r'\$PCLfirmware_rate_hz:(\d+),', self.capture()) if os.path.exists(
                rospy.get_param('~capture')) else None
            found[:] = [float(m.group(1))] if m else []
            return bool(found)
        self.wait_for(reported, 90, 'the firmware_rate_hz L frame of the emulated board')
        print('emulated_board: the image reports firmware_rate_hz %g' % found[0])
        return found[0]

    def wait_for(self, cond, timeout, what):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            if cond():
                return
            time.sleep(0.05)
        self.fail('timed out after %.0f s waiting for %s' % (timeout, what))

    def capture(self):
        with open(rospy.get_param('~capture'), 'rb') as f:
            return f.read().decode('ascii', 'replace')

    def connection_status(self):
        for _, statuses in reversed(self.diag):
            for s in statuses:
                if s.name.endswith('connection'):
                    return s
        return None

    def counter(self, key):
        for _, statuses in reversed(self.diag):
            for s in statuses:
                for kv in s.values:
                    if kv.key == key:
                        return float(kv.value)
        return None

    def test_1_rate_and_no_lost_frame(self):
        self.wait_for(lambda: len(self.imu_stamps) > 20, 90, 'imu/data_raw from the emulated board')
        # The rate over a 60 s window of wall time (QEMU's clock is the host's without -icount).
        window = 60.0
        t0 = time.time()
        n0 = len(self.imu_stamps)
        c0 = len(self.capture())
        time.sleep(window)
        n1 = len(self.imu_stamps)
        # The firmware's own cost reports of the window (late: steps it could not catch up).
        for line in self.capture()[c0:].split('\n'):
            if line.startswith('$PCLsteps:'):
                print('emulated_board: firmware %s' % line.strip())
        rate = (n1 - n0) / (time.time() - t0)
        first, last = self.imu_stamps[n0], self.imu_stamps[n1 - 1]
        stamp_rate = (n1 - n0 - 1) / (last[1] - first[1])
        print('emulated_board: imu/data_raw %.3f Hz by wall clock, %.3f Hz by stamps over %.0f s (configured %.0f)'
              % (rate, stamp_rate, window, self.rate))
        self.assertLess(abs(stamp_rate - self.rate) / self.rate, 0.01)
        self.assertLess(abs(rate - self.rate) / self.rate, 0.02)
        lost = self.counter('samples lost')
        print('emulated_board: samples lost (driver diagnostics): %s' % lost)
        self.assertEqual(lost, 0.0)

    def test_2_commands(self):
        self.wait_for(lambda: len(self.imu_stamps) > 5, 90, 'the stream')
        send = rospy.ServiceProxy('imu_board_driver/send_frame', SendFrame)
        # S0 stops the stream, S1 starts it again.
        self.assertTrue(send('S0').success)
        time.sleep(1.0)
        n = len(self.imu_stamps)
        time.sleep(1.0)
        self.assertEqual(len(self.imu_stamps), n, 'frames after S0')
        self.assertTrue(send('S1').success)
        self.wait_for(lambda: len(self.imu_stamps) > n + 5, 5, 'frames after S1')
        # R3: one D frame with the raw and filtered angles (mrad) and altP.
        before = len(self.capture())
        self.assertTrue(send('R3').success)
        self.wait_for(lambda: 'x_c:' in self.capture()[before:], 5, 'the answer to R3')
        answer = [l for l in self.capture()[before:].split('\n') if 'x_c:' in l][0]
        print('emulated_board: R3 -> %s' % answer.strip())
        for field in ('x:', 'y:', 'z:', 'y_c:', 'z_c:', 'altP:'):
            self.assertIn(field, answer)
        # A command outside the protocol, written straight onto the line: an E frame,
        # and the stream goes on.
        before = len(self.capture())
        n = len(self.imu_stamps)
        with open(rospy.get_param('~port'), 'wb', buffering=0) as line:
            line.write(b'$CPX9*\r\n')
        self.wait_for(lambda: '$PCEbad command' in self.capture()[before:], 5, 'an E frame for $CPX9*')
        self.wait_for(lambda: len(self.imu_stamps) > n + 10, 5, 'frames after the bad command')
        # G600: the driver's gather service (600 raw samples at the gather rate).
        gather = rospy.ServiceProxy('imu_board_driver/gather', Gather)
        t = time.time()
        res = gather(600, 90.0)
        print('emulated_board: G600 -> %s (%.1f s)' % (res.message, time.time() - t))
        self.assertTrue(res.success, res.message)
        self.assertEqual(len(res.samples), 600)
        self.assertTrue(all(s.has_accel and s.has_gyro for s in res.samples))

    def test_3_restart_and_on_board_filter(self):
        self.wait_for(lambda: len(self.imu_stamps) > 5, 90, 'the stream')
        # Kill QEMU; emulated_board.py starts it again, the driver must resume.
        with open(rospy.get_param('~pidfile')) as f:
            pid = int(f.read())
        del self.raw[:]
        del self.board[:]
        os.kill(pid, signal.SIGKILL)
        t_kill = time.time()
        self.wait_for(lambda: any(m.n == 1 for m in self.raw), 60, 'the restarted board (n = 1)')
        print('emulated_board: streaming again %.1f s after QEMU was killed' % (time.time() - t_kill))
        time.sleep(30.0)
        start = [i for i, m in enumerate(self.raw) if m.n == 1][-1]
        raw = self.raw[start:]
        ns = [m.n for m in raw]
        self.assertEqual(ns, list(range(1, len(ns) + 1)), 'a frame of the restarted board was lost')
        # The host's same filter on the same frames.
        lines = ''.join('%d %d %d %d %d %d %d %d %d %d %d\n' % ((m.n,) + tuple(m.accel_counts) + tuple(m.gyro_counts) +
                                                                (int(m.has_mag),) + tuple(m.mag_counts)) for m in raw)
        out = subprocess.run([find_replay(), '--rate-hz', '%g' % self.rate], input=lines.encode(),
                             stdout=subprocess.PIPE, check=True).stdout.decode().split('\n')
        host = {}
        for l in out:
            p = l.split()
            if len(p) == 5:
                host[int(p[0])] = [float(v) for v in p[1:]]
        n_of_stamp = {m.header.stamp.to_nsec(): m.n for m in raw}
        worst, count = 0.0, 0
        for b in self.board:
            n = n_of_stamp.get(b.header.stamp.to_nsec())
            if n is None or n not in host:
                continue
            q = host[n]
            dot = abs(q[0] * b.orientation.w + q[1] * b.orientation.x + q[2] * b.orientation.y + q[3] * b.orientation.z)
            worst = max(worst, math.degrees(2.0 * math.acos(min(1.0, dot))))
            count += 1
        print('emulated_board: board/imu vs the host filter on the same %d frames: worst %.4f deg over %d quaternions'
              % (len(raw), worst, count))
        self.assertGreater(count, 100)
        self.assertLess(worst, 0.5)

    def test_4_silenced_sensor_in_diagnostics(self):
        self.wait_for(lambda: len(self.imu_stamps) > 5, 90, 'the stream')
        control = rospy.get_param('~control')
        with open(control, 'w') as f:
            f.write('silence mag\n')
        t0 = time.time()
        try:
            def shown():
                s = self.connection_status()
                return s is not None and 'HMC5883L' in s.message and self.diag[-1][0] > t0
            self.wait_for(shown, 5, 'HMC5883L in the driver diagnostics')
            delay = time.time() - t0
            print('emulated_board: silenced magnetometer in diagnostics after %.2f s: %s'
                  % (delay, self.connection_status().message))
            self.assertLess(delay, 1.0)
        finally:
            with open(control, 'w') as f:
                f.write('answer mag\n')


if __name__ == '__main__':
    rostest.rosrun(PKG, 'emulated_board', EmulatedBoard, sys.argv)
