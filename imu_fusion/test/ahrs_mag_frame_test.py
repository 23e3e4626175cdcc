#!/usr/bin/python3
"""rostest: the AHRS honours imu/mag's frame_id.

One synthetic motion (yaw turning at 0.3 rad/s, roll and pitch swinging; exact gyro,
accelerometer and magnetometer readings) goes to three ahrs_node instances:
  /same     imu/mag in imu_link, the IMU's frame: no tf lookup;
  /rotated  imu/mag in mag_link, expressed in that frame; a static tf imu_link -> mag_link
            (yaw 2.1, pitch -0.4, roll 0.7 rad) says how: one lookup, then the same
            heading as /same;
  /missing  imu/mag in a frame no tf knows: every reading dropped and counted, a WARN on
            diagnostics, the heading never aligned from the magnetometer.
"""
import math
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import Imu, MagneticField

G = 9.80665
FIELD_ENU = np.array([0.0, 20.3e-6, -45.7e-6])  # declination 0: magnetic north is true north
RATE_HZ, MAG_EVERY, SPEEDUP, END_S, T0 = 100.0, 2, 2.0, 25.0, 1000.0
COMPARE_AFTER_S = 8.0


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def conj(q):
    return np.array([q[0], -q[1], -q[2], -q[3]])


def rot(q, v):  # frame -> parent
    return qmul(qmul(q, np.array([0.0, *v])), conj(q))[1:]


def axis_angle(axis, angle):
    return np.array([math.cos(angle / 2), *(math.sin(angle / 2) * np.asarray(axis, float))])


def truth(t):  # world (ENU) <- imu_link
    return qmul(qmul(axis_angle([0, 0, 1], 0.5 + 0.3 * t), axis_angle([0, 1, 0], 0.25 * math.sin(0.5 * t))),
                axis_angle([1, 0, 0], 0.35 * math.sin(0.7 * t)))


def body_rate(t, h=1e-5):
    dq = (truth(t + h) - truth(t - h)) / (2 * h)
    return 2.0 * qmul(conj(truth(t)), dq)[1:]


def yaw(q):
    w, x, y, z = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


class AhrsMagFrame(unittest.TestCase):
    def test_mag_frame_honoured(self):
        names = ['same', 'rotated', 'missing']
        mag_frames = {'same': 'imu_link', 'rotated': 'mag_link', 'missing': 'mag_nowhere'}
        out = {n: [] for n in names}
        diags, missing_history = {}, []

        def on_diag(arr):
            for st in arr.status:
                for n in names:
                    if ('/%s/' % n) in st.name or st.name.startswith('%s/' % n) or ('/' + n) in st.name:
                        diags[n] = st
                        if n == 'missing':
                            missing_history.append(st)

        subs = [rospy.Subscriber('/%s/imu/data' % n, Imu, lambda m, n=n: out[n].append(m), queue_size=5000)
                for n in names]
        rospy.Subscriber('/diagnostics', DiagnosticArray, on_diag)
        imu_pub = {n: rospy.Publisher('/%s/imu/data_raw' % n, Imu, queue_size=5000) for n in names}
        mag_pub = {n: rospy.Publisher('/%s/imu/mag' % n, MagneticField, queue_size=5000) for n in names}

        # The magnetometer's mounting: static tf imu_link -> mag_link (yaw, pitch, roll).
        q_imu_mag = qmul(qmul(axis_angle([0, 0, 1], 2.1), axis_angle([0, 1, 0], -0.4)), axis_angle([1, 0, 0], 0.7))
        mount = TransformStamped()
        mount.header.stamp = rospy.Time.now()
        mount.header.frame_id = 'imu_link'
        mount.child_frame_id = 'mag_link'
        mount.transform.rotation.w, mount.transform.rotation.x, mount.transform.rotation.y, \
            mount.transform.rotation.z = q_imu_mag
        broadcaster = tf2_ros.StaticTransformBroadcaster()
        broadcaster.sendTransform(mount)
        # As tf serves it back, and every node connected.
        buf = tf2_ros.Buffer()
        tf2_ros.TransformListener(buf)
        buf.lookup_transform('imu_link', 'mag_link', rospy.Time(0), rospy.Duration(10.0))
        deadline = time.time() + 20.0
        while time.time() < deadline and not all(
                imu_pub[n].get_num_connections() > 0 and mag_pub[n].get_num_connections() > 0 for n in names):
            time.sleep(0.05)
        # The three nodes' and our own listener's /tf_static connections.
        while time.time() < deadline and broadcaster.pub_tf.get_num_connections() < len(names) + 1:
            time.sleep(0.05)
        time.sleep(0.5)

        wall0 = time.time()
        for k in range(int(END_S * RATE_HZ)):
            t = k / RATE_HZ
            ahead = t / SPEEDUP - (time.time() - wall0)
            if ahead > 0:
                time.sleep(ahead)
            q = truth(t)
            w = body_rate(t)
            a = rot(conj(q), [0.0, 0.0, G])
            m_imu = rot(conj(q), FIELD_ENU)
            stamp = rospy.Time.from_sec(T0 + t)
            for n in names:
                msg = Imu()
                msg.header.stamp = stamp
                msg.header.frame_id = 'imu_link'
                msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = w
                msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = a
                msg.orientation_covariance[0] = -1.0
                imu_pub[n].publish(msg)
            if k % MAG_EVERY == 0:
                for n in names:
                    m = m_imu if n != 'rotated' else rot(conj(q_imu_mag), m_imu)  # expressed in mag_link
                    msg = MagneticField()
                    msg.header.stamp = stamp
                    msg.header.frame_id = mag_frames[n]
                    msg.magnetic_field.x, msg.magnetic_field.y, msg.magnetic_field.z = m
                    mag_pub[n].publish(msg)
        time.sleep(2.5)  # the last outputs and one more diagnostics period

        # /rotated's heading is /same's, stamp by stamp, and both are the truth's.
        by_stamp = {n: {m.header.stamp.to_nsec(): m for m in out[n]} for n in names}
        common = sorted(set(by_stamp['same']) & set(by_stamp['rotated']))
        scored = [s for s in common if s * 1e-9 - T0 >= COMPARE_AFTER_S]
        self.assertGreater(len(scored), 1000)
        worst_pair = worst_truth = worst_rotated_truth = 0.0
        for s in scored:
            t = s * 1e-9 - T0
            qs = by_stamp['same'][s].orientation
            qr = by_stamp['rotated'][s].orientation
            ys, yr = yaw([qs.w, qs.x, qs.y, qs.z]), yaw([qr.w, qr.x, qr.y, qr.z])
            worst_pair = max(worst_pair, abs(wrap(ys - yr)))
            worst_truth = max(worst_truth, abs(wrap(ys - yaw(truth(t)))))
            worst_rotated_truth = max(worst_rotated_truth, abs(wrap(yr - yaw(truth(t)))))
        print('ahrs_mag_frame: %d stamps after %.0f s: |yaw rotated - yaw same| max %.4f deg; '
              'vs truth max %.3f (same) %.3f (rotated) deg' % (len(scored), COMPARE_AFTER_S,
                                                              math.degrees(worst_pair), math.degrees(worst_truth),
                                                              math.degrees(worst_rotated_truth)))
        self.assertLess(math.degrees(worst_pair), 0.1)
        self.assertLess(math.degrees(worst_truth), 2.0)
        self.assertLess(math.degrees(worst_rotated_truth), 2.0)

        for n in names:
            self.assertIn(n, diags, 'no diagnostics from /%s/ahrs' % n)
        v = {n: {kv.key: kv.value for kv in diags[n].values} for n in names}
        print('ahrs_mag_frame diagnostics: ' + '; '.join(
            '%s: accepted %s, no_transform %s, tf_lookups %s' % (n, v[n]['mag_accepted'], v[n]['mag_no_transform'],
                                                                v[n]['mag_tf_lookups']) for n in names))
        # Identical frames: no lookup at all; a static mounting: looked up once.
        self.assertEqual(v['same']['mag_tf_lookups'], '0')
        self.assertEqual(v['same']['mag_no_transform'], '0')
        self.assertEqual(v['rotated']['mag_tf_lookups'], '1')
        self.assertEqual(v['rotated']['mag_no_transform'], '0')
        self.assertGreater(int(v['rotated']['mag_accepted']), 1000)
        # No transform: every reading dropped (never fused unrotated), said on diagnostics.
        mags_sent = int(END_S * RATE_HZ) // MAG_EVERY
        self.assertEqual(v['missing']['mag_accepted'], '0')
        self.assertEqual(int(v['missing']['mag_no_transform']), mags_sent)
        self.assertEqual(v['missing']['heading_from_mag'], 'False')
        # While readings come: WARN, saying why.
        self.assertTrue(any(st.level == DiagnosticStatus.WARN and 'no tf' in st.message for st in missing_history),
                        [st.message for st in missing_history])
        self.assertFalse(any('no tf' in st.message for n in ('same', 'rotated') for st in [diags[n]]))
        self.assertGreater(len(out['missing']), 1000)  # still published, tilt from the accelerometer


if __name__ == '__main__':
    rospy.init_node('ahrs_mag_frame_test')
    rostest.rosrun('imu_fusion', 'ahrs_mag_frame', AhrsMagFrame)
