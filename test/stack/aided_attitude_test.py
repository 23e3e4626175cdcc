#!/usr/bin/python3
"""rostest: imu/data on the virtual board through a GPS outage (aided_attitude.test).

With GPS, imu/data carries the navigation filter's attitude: its covariance is not the
AHRS's (imu/data_ahrs) and the AHRS's diagnostics say gps_aided; in the outage, once the
switch is blended, imu/data is the AHRS alone, orientation and covariance, and the
diagnostics say ahrs; with the GPS back, aided again. imu/data stays near the truth
while aided and does not jump at the switch to the AHRS. accel/filtered (base_link) is the
truth's body acceleration (its velocity differenced), with a consistent covariance.
"""
import math
import threading
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, NavSatFix


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)


def angle_deg(a, b):
    """Angle of the rotation between two unit quaternions (w, x, y, z)."""
    d = qmul((a[0], -a[1], -a[2], -a[3]), b)
    return math.degrees(2 * math.asin(min(1.0, math.sqrt(d[1] ** 2 + d[2] ** 2 + d[3] ** 2))))


def quat(o):
    return (o.w, o.x, o.y, o.z)


def rotate(q, v):
    """v rotated by the unit quaternion q (w, x, y, z)."""
    return qmul(qmul(q, (0.0,) + tuple(v)), (q[0], -q[1], -q[2], -q[3]))[1:]


class AidedAttitudeOnVirtualBoard(unittest.TestCase):
    def test_switches_through_an_outage(self):
        rospy.init_node("aided_attitude_test")
        listen_s = float(rospy.get_param("~listen_s", 50.0))
        timeout_s = float(rospy.get_param("/ahrs/aided_timeout_s", 0.5))
        blend_s = float(rospy.get_param("/ahrs/aided_blend_s", 2.0))
        max_age_s = float(rospy.get_param("/navigation/aided_attitude_max_gps_age_s", 2.5))
        lock = threading.Lock()
        imu, ahrs, truth, fixes, diag, accel = {}, {}, [], [], [], []

        def on_imu(store):
            def cb(m):
                with lock:
                    store[round(m.header.stamp.to_sec(), 6)] = (quat(m.orientation), tuple(m.orientation_covariance))
            return cb

        def on_truth(m):
            with lock:
                truth.append((m.header.stamp.to_sec(), quat(m.pose.pose.orientation),
                              (m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z)))

        def on_accel(m):
            c = m.accel.covariance
            with lock:
                accel.append((m.header.stamp.to_sec(), m.header.frame_id,
                              (m.accel.accel.linear.x, m.accel.accel.linear.y, m.accel.accel.linear.z),
                              [[c[6 * r + k] for k in range(3)] for r in range(3)]))

        def on_fix(m):
            if m.status.status >= 0:
                with lock:
                    fixes.append(m.header.stamp.to_sec())

        def on_diag(m):
            for st in m.status:
                if st.name.startswith("ahrs: "):
                    values = {kv.key: kv.value for kv in st.values}
                    with lock:
                        diag.append((rospy.get_time(), values.get("attitude_source")))

        rospy.Subscriber("imu/data", Imu, on_imu(imu), queue_size=5000, tcp_nodelay=True)
        rospy.Subscriber("imu/data_ahrs", Imu, on_imu(ahrs), queue_size=5000, tcp_nodelay=True)
        rospy.Subscriber("virtual_board/truth", Odometry, on_truth, queue_size=500)
        rospy.Subscriber("gps/fix", NavSatFix, on_fix, queue_size=50)
        rospy.Subscriber("diagnostics", DiagnosticArray, on_diag, queue_size=100)
        rospy.Subscriber("accel/filtered", AccelWithCovarianceStamped, on_accel, queue_size=5000)
        rospy.sleep(listen_s)
        with lock:
            imu, ahrs, truth, fixes, diag = dict(imu), dict(ahrs), list(truth), list(fixes), list(diag)
            accel = list(accel)
        self.checkAcceleration(accel, truth)

        self.assertGreater(len(fixes), 10, "too few GPS fixes")
        gaps = [(b - a, a, b) for a, b in zip(fixes, fixes[1:])]
        gap, t_last, t_back = max(gaps)
        self.assertGreater(gap, 5.0, "no GPS outage seen (fixes %s)" % fixes)
        t_ahrs = t_last + max_age_s + timeout_s + blend_s  # the AHRS alone, blended out
        rospy.loginfo("outage: last fix %.2f, first back %.2f; AHRS alone expected from %.2f", t_last, t_back, t_ahrs)

        def phase(t0, t1):
            return [(t, imu[t], ahrs[t]) for t in sorted(imu) if t0 <= t <= t1 and t in ahrs]

        def truth_at(t):
            best = min(truth, key=lambda x: abs(x[0] - t))
            return best[1] if abs(best[0] - t) < 0.02 else None

        # With GPS, before the outage: the navigation filter's attitude, near the truth.
        before = phase(t_last - 8.0, t_last)
        self.assertGreater(len(before), 1000)
        own = sum(1 for _, a, b in before if a[1] == b[1])
        self.assertEqual(own, 0, "imu/data had the AHRS's covariance %d times while aided" % own)
        errs = [angle_deg(a[0], truth_at(t)) for t, a, _ in before[::20] if truth_at(t)]
        rms = math.sqrt(sum(e * e for e in errs) / len(errs))
        errs_ahrs = [angle_deg(b[0], truth_at(t)) for t, _, b in before[::20] if truth_at(t)]
        rms_ahrs = math.sqrt(sum(e * e for e in errs_ahrs) / len(errs_ahrs))
        rospy.loginfo("aided: imu/data %.2f deg RMS vs the truth, AHRS alone %.2f", rms, rms_ahrs)
        self.assertLess(rms, 1.5)

        # In the outage, once blended out: the AHRS alone, orientation and covariance.
        alone = phase(t_ahrs + 0.1, t_back - 0.1)
        self.assertGreater(len(alone), 400)
        differ = [t for t, a, b in alone if a[1] != b[1] or angle_deg(a[0], b[0]) > 1e-6]
        self.assertEqual(differ, [], "imu/data not the AHRS alone in the outage at %s" % differ[:5])

        # The switch to the AHRS: no step beyond the AHRS's own (the blend).
        switch = phase(t_last + max_age_s, t_ahrs + 0.5)
        worst = 0.0
        for (t0, a0, b0), (t1, a1, b1) in zip(switch, switch[1:]):
            worst = max(worst, angle_deg(a0[0], a1[0]) - angle_deg(b0[0], b1[0]))
        rospy.loginfo("switch to the AHRS alone: largest step beyond the AHRS's own %.4f deg", worst)
        self.assertLess(worst, 0.1)

        # The GPS back: aided again (after the blend).
        after = phase(t_back + blend_s + 0.5, max(imu))
        self.assertGreater(len(after), 400, "too little data after the outage: listen longer")
        own = sum(1 for _, a, b in after if a[1] == b[1])
        self.assertEqual(own, 0, "imu/data had the AHRS's covariance %d times after the GPS returned" % own)

        # Diagnostics said which, each in its phase (1 Hz; times by the ROS clock here).
        sources = [s for _, s in diag]
        self.assertIn("gps_aided", sources)
        self.assertIn("ahrs", sources)
        first_ahrs = sources.index("ahrs")
        self.assertIn("gps_aided", sources[first_ahrs:], "not gps_aided again after the outage: %s" % sources)

    def checkAcceleration(self, accel, truth):
        """accel/filtered against the truth's body acceleration: the truth's world velocity
        differenced over its samples (board-clock spacing 1 / truth_rate_hz; the stamps are
        the publishing times), rotated into base_link."""
        rate = float(rospy.get_param("/virtual_board/truth_rate_hz", 50.0))
        self.assertGreater(len(accel), 1000, "too few accel/filtered messages")
        self.assertEqual({f for _, f, _, _ in accel}, {"base_link"})
        v_world = [rotate(q, vb) for _, q, vb in truth]
        truth_accel = []  # (stamp, body acceleration)
        for k in range(1, len(truth) - 1):
            a_world = [(v_world[k + 1][i] - v_world[k - 1][i]) * rate / 2.0 for i in range(3)]
            q = truth[k][1]
            truth_accel.append((truth[k][0], rotate((q[0], -q[1], -q[2], -q[3]), a_world)))
        times = [t for t, _ in truth_accel]
        err_sq, nees, truth_sq, n = 0.0, 0.0, 0.0, 0
        j = 0
        start = accel[0][0] + 5.0  # the accelerometer bias estimate settles
        for t, _, a, c in accel:
            while j + 1 < len(times) and abs(times[j + 1] - t) <= abs(times[j] - t):
                j += 1
            if t < start or not times or abs(times[j] - t) > 0.012:
                continue
            d = [a[i] - truth_accel[j][1][i] for i in range(3)]
            err_sq += sum(x * x for x in d)
            truth_sq += sum(x * x for x in truth_accel[j][1])
            # Normalised by the diagonal (the cross terms are small): a per-axis NEES.
            nees += sum(d[i] * d[i] / c[i][i] for i in range(3))
            n += 1
        self.assertGreater(n, 500, "too few accel/filtered messages matched to the truth")
        rmse, mean_nees = math.sqrt(err_sq / n), nees / n
        rospy.loginfo("accel/filtered vs the truth's body acceleration: %d samples, RMSE %.3f m/s^2 "
                      "(truth RMS %.3f), mean NEES %.2f (3 axes)", n, rmse, math.sqrt(truth_sq / n), mean_nees)
        self.assertLess(rmse, 0.5)
        self.assertLess(mean_nees, 9.0)


if __name__ == "__main__":
    rostest.rosrun("imu_stack_tests", "aided_attitude", AidedAttitudeOnVirtualBoard)
