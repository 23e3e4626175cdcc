#!/usr/bin/env python3
"""scripts/test_summary.py counts what ran: skips as skips, rostest's wrappers not at all.

The Python fixture is written by rosunit's own XML runner, so a change in how rosunit
records a skip shows up here.
"""
import os
import subprocess
import sys
import tempfile
import unittest
from io import StringIO

import rosunit
from rosunit.xmlrunner import XMLTestRunner

SUMMARY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                       "test_summary.py")

GTEST_XML = """<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="4" failures="1" name="AllTests">
  <testsuite name="Core" tests="4" failures="1">
    <testcase name="one" status="run" result="completed" classname="Core"/>
    <testcase name="two" status="run" result="completed" classname="Core"/>
    <testcase name="data" status="run" result="skipped" classname="Core">
      <skipped message="no BROAD data"/>
    </testcase>
    <testcase name="broken" status="run" result="completed" classname="Core">
      <failure message="expected 1, got 2"/>
    </testcase>
  </testsuite>
</testsuites>
"""
# rostest's wrapper: one case per test node; the first node wrote its results, the
# second crashed before it could.
WRAPPER_PASS = """<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="0" failures="0" name="unittest.suite.TestSuite" tests="1">
  <testcase classname="pkg.rostest-test_a" name="test_a" time="1.0"/>
</testsuite>
"""
WRAPPER_FAIL = """<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="1" failures="0" name="unittest.suite.TestSuite" tests="1">
  <testcase classname="pkg.rostest-test_b" name="test_b" time="1.0">
    <error type="AssertionError">test [test_b] did not generate test results</error>
  </testcase>
</testsuite>
"""


def skip(test, reason):
    print("SKIPPED %s: %s" % (test._testMethodName, reason))
    test.skipTest(reason)


class NodeCheck(unittest.TestCase):
    def test_runs(self):
        self.assertTrue(True)

    def test_needs_data(self):
        skip(self, "real data not found")

    def test_unmarked_skip(self):
        self.skipTest("no marker")  # rosunit records this as a pass: the marker is needed


def run_summary(folder):
    p = subprocess.run([sys.executable, SUMMARY, folder], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, universal_newlines=True)
    return p.returncode, p.stdout


class TestSummary(unittest.TestCase):
    def write(self, folder, name, text):
        os.makedirs(folder, exist_ok=True)
        with open(os.path.join(folder, name), "w") as f:
            f.write(text)

    def test_counts_skips_and_ignores_wrapper_passes(self):
        with tempfile.TemporaryDirectory() as d:
            pkg = os.path.join(d, "pkg")
            self.write(pkg, "gtest-core.xml", GTEST_XML)
            self.write(pkg, "rostest-test_a.xml", WRAPPER_PASS)
            self.write(pkg, "rostest-test_b.xml", WRAPPER_FAIL)
            stream = StringIO()
            suite = unittest.TestLoader().loadTestsFromTestCase(NodeCheck)
            XMLTestRunner(stream).run(suite)
            self.write(pkg, "rosunit-node_check.xml", stream.getvalue())
            rc, out = run_summary(d)
        lines = out.strip().splitlines()
        # gtest: one, two; rosunit: test_runs, test_unmarked_skip. Failed: broken, test_b.
        self.assertEqual(lines[-1], "4 passed, 2 failed, 2 skipped", out)
        self.assertEqual(rc, 1)
        self.assertTrue(any(l.startswith("SKIPPED Core.data") and "no BROAD data" in l
                            for l in lines), out)
        self.assertTrue(any(l.startswith("SKIPPED") and "test_needs_data" in l
                            and "real data not found" in l for l in lines), out)
        self.assertTrue(any(l.startswith("FAILED") and "test_b" in l for l in lines), out)
        self.assertFalse(any("test_a" in l for l in lines[:-1]), out)

    def test_all_passing_exits_zero(self):
        with tempfile.TemporaryDirectory() as d:
            self.write(os.path.join(d, "pkg"), "rostest-test_a.xml", WRAPPER_PASS)
            self.write(os.path.join(d, "pkg"), "gtest-ok.xml", GTEST_XML.replace(
                '<failure message="expected 1, got 2"/>', ""))
            rc, out = run_summary(d)
        self.assertEqual(out.strip().splitlines()[-1], "3 passed, 0 failed, 1 skipped", out)
        self.assertEqual(rc, 0)

    def test_no_results_is_a_failure(self):
        with tempfile.TemporaryDirectory() as d:
            rc, out = run_summary(d)
        self.assertEqual(out.strip().splitlines()[-1], "0 passed, 1 failed, 0 skipped", out)
        self.assertEqual(rc, 1)


if __name__ == "__main__":
    rosunit.unitrun("imu_stack_tests", "test_summary", TestSummary)
