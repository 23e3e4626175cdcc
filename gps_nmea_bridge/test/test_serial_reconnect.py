#!/usr/bin/python3
"""rostest: gps_nmea_bridge_node reading a GPS from a serial port (a pseudo-terminal
behind a symlink). The device appears after the node started, delivers fixes, is
pulled (pty closed, path gone for 1.5 s) and plugged back: fixes resume within 2 s."""
import os
import re
import sys
import time
import tty
import unittest

import rospy
import rostest
from sensor_msgs.msg import NavSatFix


def log_lines(path):
    with open(path, 'rb') as f:
        data = f.read()
    return [l + b'\r\n' for l in re.split(rb'\r\n|\r|\n', data) if l and not l.startswith(b'#')]


def skip(test, reason):
    """Skips `test`, marked for scripts/test_summary.py (rosunit records a skip as a pass)."""
    print("SKIPPED %s: %s" % (test._testMethodName, reason))
    test.skipTest(reason)


class SerialReconnect(unittest.TestCase):
    def plug(self):
        master, slave = os.openpty()
        tty.setraw(slave)
        if os.path.lexists(self.link):
            os.unlink(self.link)
        os.symlink(os.ttyname(slave), self.link)
        return master, slave

    def unplug(self, master, slave):
        os.unlink(self.link)
        os.close(master)
        os.close(slave)

    def send(self, master, lines, seconds):
        end = time.time() + seconds
        i = 0
        while time.time() < end and not rospy.is_shutdown():
            os.write(master, lines[i % len(lines)])
            i += 1
            time.sleep(0.02)

    def test_fixes_resume_after_replug(self):
        log = rospy.get_param('~log')
        if not os.path.exists(log):
            skip(self, 'no data: %s (set IMU_STACK_DATA_DIR)' % log)
        self.link = rospy.get_param('~port')
        lines = log_lines(log)
        fixes = []
        rospy.Subscriber('gps/fix', NavSatFix, lambda m: fixes.append((time.time(), m)))
        rospy.sleep(1.0)

        master, slave = self.plug()
        self.send(master, lines, 4.0)
        first = len(fixes)
        self.assertGreaterEqual(first, 3, 'fixes from the serial port')
        self.assertTrue(all(m.status.status >= 0 for _, m in fixes))

        self.unplug(master, slave)
        time.sleep(1.5)
        fixes_while_gone = len(fixes)
        master, slave = self.plug()
        plugged = time.time()
        self.send(master, lines, 4.0)
        after = [t for t, _ in fixes[fixes_while_gone:]]
        self.assertTrue(after, 'no fix after the port came back')
        self.assertLess(after[0] - plugged, 2.0, 'fixes resumed too late')
        self.unplug(master, slave)


if __name__ == '__main__':
    rospy.init_node('test_serial_reconnect')
    rostest.rosrun('gps_nmea_bridge', 'serial_reconnect', SerialReconnect, sys.argv)
