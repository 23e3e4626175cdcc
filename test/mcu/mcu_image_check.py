#!/usr/bin/python3
"""rostest: runs scripts/mcu.sh (the Cortex-M4F image under QEMU, compared with the host
reference) into a temporary directory and checks its verdict and figures: quaternion
difference <= 0.01 deg for both filters, altitude <= 1 cm, frames decoded by frame_dump,
the hard-float ABI, a stack depth and the sizes reported. Skipped, with the script's
reason, when the ARM toolchain, QEMU or the BROAD data are missing."""
import os
import re
import shutil
import subprocess
import tempfile
import unittest

import rostest

ROOT = os.path.realpath(os.path.join(os.path.dirname(os.path.realpath(__file__)), '..', '..'))


def skip(test, reason):
    """Skips `test`, marked for scripts/test_summary.py (rosunit records a skip as a pass)."""
    print("SKIPPED %s: %s" % (test._testMethodName, reason))
    test.skipTest(reason)


class McuImage(unittest.TestCase):
    def test_image_matches_host(self):
        frame_dump = shutil.which('frame_dump')
        self.assertIsNotNone(frame_dump, 'frame_dump not on PATH (source the devel space)')
        out_dir = tempfile.mkdtemp(prefix='mcu_image_')
        try:
            env = dict(os.environ, FRAME_DUMP=frame_dump)
            p = subprocess.run([os.path.join(ROOT, 'scripts', 'mcu.sh'), out_dir], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=550)
            # Negative control: with impossible limits the same frames must be refused, so
            # the comparison really compares every series.
            img = os.path.join(out_dir, 'image')
            control = None
            if os.path.exists(os.path.join(img, 'host_frames.txt')):
                control = subprocess.run(
                    ['/usr/bin/python3', os.path.join(ROOT, 'mcu', 'compare.py'), frame_dump,
                     os.path.join(img, 'image_frames.txt'), os.path.join(img, 'host_frames.txt'),
                     '--max-quat-deg', '-1', '--max-alt-m', '-1'],
                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
        finally:
            shutil.rmtree(out_dir, ignore_errors=True)
        log = p.stdout
        print(log)
        skipped = re.search(r'^mcu: SKIPPED: (.*)$', log, re.M)
        if skipped:
            skip(self, skipped.group(1))
        self.assertEqual(p.returncode, 0, log)
        self.assertRegex(log, r'(?m)^mcu: OK$')
        for name in ('mahony', 'decoupled', 'mahony_6d'):
            m = re.search(r'^mcu: %s: \d+ frames, max quaternion difference ([0-9.]+) deg' % name, log, re.M)
            self.assertIsNotNone(m, name)
            self.assertLessEqual(float(m.group(1)), 0.01)
        m = re.search(r'^mcu: altitude: (\d+) frames, max \|image - host\| ([0-9.]+) m', log, re.M)
        self.assertIsNotNone(m)
        self.assertGreater(int(m.group(1)), 0)
        self.assertLessEqual(float(m.group(2)), 0.01)
        m = re.search(r'frames decoded by frame_dump: (\d+)', log)
        self.assertGreater(int(m.group(1)), 40)
        self.assertIn('Tag_ABI_VFP_args: VFP registers', log)
        self.assertRegex(log, r'worst stack depth: \d+ bytes')
        self.assertRegex(log, r'(?m)^\s*\d+\s+\d+\s+\d+\s+\d+\s+[0-9a-f]+\s+\S*image\.elf$')
        self.assertRegex(log, r'mahony: \d+ instructions per update')
        self.assertIsNotNone(control)
        self.assertEqual(control.returncode, 1, control.stdout)
        self.assertEqual(len(re.findall(r'^mcu: FAILED: .*(quaternion|altitude) difference', control.stdout,
                                        re.M)), 4, control.stdout)


if __name__ == '__main__':
    rostest.rosrun('imu_stack_tests', 'mcu_image', McuImage)
