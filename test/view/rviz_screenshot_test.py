#!/usr/bin/python3
"""rostest: launch/view.launch (rviz with config/view.rviz) renders the estimate.

Starts a virtual X server (Xvfb, a free display chosen by Xvfb itself), then
`roslaunch launch/view.launch` on it with software OpenGL, while fake_flight.py (in the
.test file) publishes tf, odometry/filtered, gps/filtered, gps/fix and imu/data. It takes
screenshots of the X screen until one shows the rendered displays (screenshot_check.py)
or the deadline passes, and saves the last one as view_rviz.png (and its figures as
view_rviz.json) in the test results folder ($ROS_TEST_RESULTS_DIR/imu_stack_tests).
Also checks that the checker refuses a blank screen and rviz's splash-like screens.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np
import rospkg
import rospy
from nav_msgs.msg import Path
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import screenshot_check  # noqa: E402

TOP = os.path.normpath(os.path.join(HERE, "..", ".."))
PKG = "imu_stack_tests"
RENDER_DEADLINE_S = float(os.environ.get("VIEW_TEST_DEADLINE_S", "75"))


def start_xvfb():
    """Xvfb on a display it picks (-displayfd): never collides with another test's."""
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x800x24",
                             "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r) as f:
        number = f.readline().strip()
    if not number:
        proc.kill()
        raise RuntimeError("Xvfb did not start (no display number)")
    return proc, ":" + number


def screenshot(display, path):
    """PNG of the whole X screen: ImageMagick's import, else xwd + convert."""
    env = dict(os.environ, DISPLAY=display)
    try:
        subprocess.run(["import", "-window", "root", path], env=env, check=True, timeout=20,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    except (OSError, subprocess.SubprocessError):
        xwd = subprocess.run(["xwd", "-root", "-silent"], env=env, check=True, timeout=20,
                             stdout=subprocess.PIPE).stdout
        subprocess.run(["convert", "xwd:-", path], input=xwd, check=True, timeout=20)
    return np.array(Image.open(path).convert("RGB"))


def stop(proc, sig=signal.SIGINT, timeout_s=15):
    if proc is None or proc.poll() is not None:
        return
    proc.send_signal(sig)
    try:
        proc.wait(timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(5)


class ViewRendersTest(unittest.TestCase):
    def setUp(self):
        self.xvfb = self.launch = None
        self.log = tempfile.NamedTemporaryFile(prefix="view_launch_", suffix=".log", delete=False)
        self.paths = []
        rospy.Subscriber("view_track/path", Path, lambda m: self.paths.append(len(m.poses)))

    def tearDown(self):
        stop(self.launch)
        stop(self.xvfb, signal.SIGTERM)
        self.log.close()

    # The checker must be able to fail: blank and one-colour screens, a grey UI.
    def test_checker_refuses_a_blank_screen(self):
        self.assertFalse(screenshot_check.analyse(np.zeros((800, 1280, 3), np.uint8))["rendered"])

    def test_checker_refuses_the_background_alone(self):
        self.assertFalse(screenshot_check.analyse(np.full((800, 1280, 3), 48, np.uint8))["rendered"])

    def test_checker_refuses_a_ui_without_displays(self):
        rng = np.random.RandomState(3)
        img = np.full((800, 1280, 3), 48, np.uint8)
        img[:, :400] = rng.randint(0, 255, (800, 400, 1))   # a grey panel of many shades
        self.assertFalse(screenshot_check.analyse(img)["rendered"])

    def test_rviz_renders_the_estimate(self):
        self.xvfb, display = start_xvfb()
        env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1")
        self.launch = subprocess.Popen(
            ["roslaunch", "--wait", os.path.join(TOP, "launch", "view.launch")],
            env=env, stdout=self.log, stderr=subprocess.STDOUT)
        results = os.path.join(rospkg.get_test_results_dir(), PKG)
        os.makedirs(results, exist_ok=True)
        shot = os.path.join(results, "view_rviz.png")
        tmp = shot + ".tmp.png"
        start = time.time()
        figures = {"rendered": False, "why": "no screenshot taken"}
        while time.time() - start < RENDER_DEADLINE_S and not rospy.is_shutdown():
            time.sleep(2.0)
            if self.launch.poll() is not None:
                break
            try:
                figures = screenshot_check.analyse(screenshot(display, tmp))
                shutil.move(tmp, shot)
            except (OSError, subprocess.SubprocessError) as e:
                figures = {"rendered": False, "why": "screenshot failed: %s" % e}
                continue
            if figures["rendered"]:
                break
        figures["seconds_to_render"] = round(time.time() - start, 1)
        figures["path_poses"] = self.paths[-1] if self.paths else 0
        with open(os.path.join(results, "view_rviz.json"), "w") as f:
            json.dump(figures, f, indent=2, sort_keys=True)
        self.log.flush()
        with open(self.log.name) as f:
            launch_log = f.read()[-3000:]
        self.assertIsNone(self.launch.poll(), "view.launch ended early:\n" + launch_log)
        self.assertTrue(self.paths and self.paths[-1] > 10,
                        "view_track published no fused path (%s)" % self.paths[-3:])
        self.assertTrue(figures["rendered"], "rviz did not render within %.0f s: %s (screenshot %s)\n%s" %
                        (RENDER_DEADLINE_S, figures["why"], shot, launch_log))
        print("rviz rendered after %.1f s: %s" % (figures["seconds_to_render"], json.dumps(figures)))


if __name__ == "__main__":
    import rostest
    rospy.init_node("rviz_screenshot_test")
    rostest.rosrun(PKG, "view_rviz", ViewRendersTest)
