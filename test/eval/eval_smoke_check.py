#!/usr/bin/python3
"""rostest: scripts/eval.py on one seed of 90 s (calibration session at the gather rate,
flight at speed 3) into a temporary directory. Checks: exit 0; eval.json with every
table row's estimate finite and positive for the one seed; the per-seed summary's
figures finite; the six calibration tool runs present; and the YAML the tools wrote
close to the board's hidden truth (virtual_board_capture --print-truth-calibration),
while the flight ran on that YAML and the shipped barometer reference (no oracle file)."""
import json
import math
import os
import shutil
import subprocess
import tempfile
import unittest

import rostest
import yaml

ROOT = os.path.realpath(os.path.join(os.path.dirname(os.path.realpath(__file__)), '..', '..'))
SEED = 2


def build_dir():
    """The workspace this test runs from (its devel space is sourced)."""
    for p in os.environ.get('CMAKE_PREFIX_PATH', '').split(':'):
        if p.endswith('/devel') and os.path.exists(os.path.join(p, 'lib', 'imu_board_driver', 'virtual_board_capture')):
            return os.path.dirname(p)
    return os.path.join(ROOT, 'build', 'ws')


class EvalSmoke(unittest.TestCase):
    def test_one_seed(self):
        out = tempfile.mkdtemp(prefix='eval_smoke_')
        try:
            p = subprocess.run(['/usr/bin/python3', os.path.join(ROOT, 'scripts', 'eval.py'), '--seeds', '1',
                                '--first-seed', str(SEED), '--duration-s', '90', '--speed', '3',
                                '--session-rate-hz', '100', '--no-plots', '--out', out,
                                '--build-dir', build_dir()],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=380)
            print(p.stdout)
            self.assertEqual(p.returncode, 0, p.stdout)
            with open(os.path.join(out, 'eval.json')) as f:
                report = json.load(f)
            with open(os.path.join(out, 'seed_%02d' % SEED, 'calibration.yaml')) as f:
                made = yaml.safe_load(f)['calibration']
            launch_log = open(os.path.join(out, 'seed_%02d' % SEED, 'roslaunch.log')).read()
            truth = yaml.safe_load(subprocess.run(
                [os.path.join(build_dir(), 'devel', 'lib', 'imu_board_driver', 'virtual_board_capture'),
                 '--hidden=true', '--unit=%d' % SEED, '--seed=%d' % SEED, '--print-truth-calibration'],
                stdout=subprocess.PIPE, text=True, check=True).stdout)['calibration']
        finally:
            shutil.rmtree(out, ignore_errors=True)
        self.assertEqual(len(report['seeds']), 1)
        seed = report['seeds'][0]
        self.assertNotIn('error', seed)
        for row in report['table']:
            value = row['estimate']['mean']
            self.assertIsNotNone(value, row['figure'])
            self.assertTrue(math.isfinite(value) and value > 0, row)
        s = seed['summary']
        for key in ('attitude_rmse_deg', 'horizontal_rmse_m', 'vertical_rmse_m', 'height_rmse_m', 'altitude_rmse_m'):
            for name, value in s[key].items():
                self.assertTrue(value is not None and math.isfinite(value), '%s/%s: %s' % (key, name, value))
        self.assertEqual([t['sensor'] for t in seed['calibration_tools']],
                         ['acc', 'gyro', 'gyro', 'gyro', 'gyro', 'mag', 'baro'])
        # The tools found the hidden errors (not the shipped defaults, not an oracle file).
        for i in range(3):
            self.assertAlmostEqual(made['accel']['offset_counts'][i], truth['accel']['offset_counts'][i], delta=0.5)
            self.assertAlmostEqual(made['accel']['gain'][i], truth['accel']['gain'][i], delta=0.003)
            self.assertAlmostEqual(made['gyro']['gain'][i], truth['gyro']['gain'][i], delta=0.003)
            self.assertAlmostEqual(made['gyro']['offset_counts'][i], truth['gyro']['offset_counts'][i], delta=1.5)
            self.assertAlmostEqual(made['mag']['offset_counts'][i], truth['mag']['offset_counts'][i], delta=2.0)
        self.assertAlmostEqual(made['baro']['temperature_coefficient_pa_per_degc'],
                               truth['baro']['temperature_coefficient_pa_per_degc'], delta=0.5)
        # The flight ran on the shipped barometer reference (the oracle site file says
        # known_altitude) and the tools' YAML (roslaunch prints the start of its path).
        self.assertIn(' * /baro_altitude/reference_mode: gps', launch_log)
        calibration_line = [l for l in launch_log.splitlines() if '/imu_board_driver/calibration_file:' in l]
        self.assertEqual(len(calibration_line), 1, launch_log)
        self.assertIn(out[:12], calibration_line[0])


if __name__ == '__main__':
    rostest.rosrun('imu_stack_tests', 'eval_smoke', EvalSmoke)
