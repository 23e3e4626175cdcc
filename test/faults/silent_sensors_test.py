#!/usr/bin/python3
"""rostest: a sensor whose fields stop arriving turns its diagnostics status to WARN
within 1 s and to ERROR within 5 s, and back to OK when it returns; a sensor the board
flags as not found (`st`) is ERROR. Times are measured here, from the moment the scripted
board stops sending to the first /diagnostics message with the new level."""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fake_board import FakeBoard  # noqa: E402
from faults_common import wait_for  # noqa: E402

OK, WARN, ERROR = 0, 1, 2
SENSORS = {"imu": "accelerometer/gyroscope", "mag": "magnetometer", "baro": "barometer", "gps": "GPS"}


def level_of(s):
    return ord(s.level) if isinstance(s.level, bytes) else s.level


class SilentSensors(unittest.TestCase):
    def setUp(self):
        rospy.init_node("faults_silent_test")
        self.lock = threading.Lock()
        self.history = {name: [] for name in SENSORS.values()}  # (time, level, message)
        self.ahrs = []  # (time, level, message) of the AHRS node's status
        rospy.Subscriber("diagnostics", DiagnosticArray, self.on_diag, queue_size=100)
        self.board = FakeBoard(rospy.get_param("port"))

    def tearDown(self):
        self.board.close()

    def on_diag(self, m):
        now = time.time()
        with self.lock:
            for s in m.status:
                if s.hardware_id == "ahrs":
                    self.ahrs.append((now, level_of(s), s.message))
                for name in SENSORS.values():
                    if s.name.endswith(": " + name):
                        self.history[name].append((now, level_of(s), s.message))

    def level(self, name):
        with self.lock:
            h = self.history[name]
            return h[-1][1] if h else None

    def first_at(self, name, level, after):
        with self.lock:
            for t, lvl, msg in self.history[name]:
                if t > after and lvl == level:
                    return t, msg
        return None

    def ahrs_says(self, text, after):
        with self.lock:
            for t, _, msg in self.ahrs:
                if t > after and text in msg:
                    return t
        return None

    def test_each_sensor_falls_silent_and_returns(self):
        for name in SENSORS.values():
            self.assertTrue(wait_for(lambda: self.level(name) == OK, 20.0),
                            "%s never OK: %s" % (name, self.history[name][-3:]))
        figures = []
        for key, name in SENSORS.items():
            stopped = time.time()
            self.board.set(**{key: False})
            limit = 5.0 if key != "gps" else 11.0  # the GPS, ~1 Hz, has its own thresholds
            self.assertTrue(wait_for(lambda: self.first_at(name, ERROR, stopped), limit + 2.0),
                            "%s never ERROR: %s" % (name, self.history[name][-5:]))
            warn_t, _ = self.first_at(name, WARN, stopped) or (None, None)
            error_t, error_msg = self.first_at(name, ERROR, stopped)
            self.assertIsNotNone(warn_t, "%s: no WARN before ERROR" % name)
            warn_s, error_s = warn_t - stopped, error_t - stopped
            self.assertLess(warn_s, 1.0 if key != "gps" else 4.0, "%s WARN after %.2f s" % (name, warn_s))
            self.assertLess(error_s, limit, "%s ERROR after %.2f s" % (name, error_s))
            self.assertIn("no readings", error_msg)
            # The others stay OK while one is silent.
            for other in SENSORS.values():
                if other != name:
                    self.assertEqual(self.level(other), OK, "%s not OK while %s silent" % (other, name))
            if key == "mag":
                # The AHRS says it runs 6D (within its 1.5 s hold and a 1 s diagnostics period).
                self.assertTrue(wait_for(lambda: self.ahrs_says("6D", stopped), 3.5),
                                "AHRS never said 6D: %s" % self.ahrs[-3:])
                figures.append("AHRS: 6D said %.2f s after the magnetometer fell silent"
                               % (self.ahrs_says("6D", stopped) - stopped))
            back = time.time()
            self.board.set(**{key: True})
            self.assertTrue(wait_for(lambda: self.first_at(name, OK, back), 3.0),
                            "%s not OK again: %s" % (name, self.history[name][-3:]))
            if key == "mag":
                self.assertTrue(wait_for(lambda: any(t > back + 0.5 and "6D" not in msg for t, _, msg in self.ahrs), 4.0),
                                "AHRS still 6D after the magnetometer returned: %s" % self.ahrs[-3:])
            figures.append("%s WARN %.2f s, ERROR %.2f s, OK %.2f s after it returned" %
                           (name, warn_s, error_s, self.first_at(name, OK, back)[0] - back))
        # The board's own flag: barometer "not found" while its fields still arrive.
        flagged = time.time()
        self.board.set(status="555B55")
        hit = None
        self.assertTrue(wait_for(lambda: self.first_at("barometer", ERROR, flagged), 4.0),
                        "board flag ignored: %s" % self.history["barometer"][-3:])
        hit = self.first_at("barometer", ERROR, flagged)
        self.assertIn("not found", hit[1])
        self.board.set(status="555555")
        again = time.time()
        self.assertTrue(wait_for(lambda: self.first_at("barometer", OK, again), 4.0))
        for line in figures:
            print(line)
            rospy.loginfo(line)


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "faults_silent_sensors", SilentSensors)
