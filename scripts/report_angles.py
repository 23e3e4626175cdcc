"""Orientation from the accelerometer and magnetometer alone (the thesis's "Raw" curves,
figures 27-32), in the XYZ (roll, pitch, yaw) convention of demo_summary.euler_xyz:
body->world = Rz(yaw) Ry(pitch) Rx(roll), world ENU, body FLU (REP 103).

At rest the accelerometer measures the specific force f = R^T (0, 0, g), so
f = g (-sin(pitch), cos(pitch) sin(roll), cos(pitch) cos(roll)). The magnetometer,
levelled with that roll and pitch, gives the heading: in ENU the horizontal field points
to magnetic north (+y turned east by the declination), so
yaw = atan2(m_level_x, m_level_y) - declination.
"""
import numpy as np


def roll_pitch_from_accel(f):
    """Roll and pitch (rad) from specific force vectors f (N x 3, m/s^2, FLU)."""
    f = np.asarray(f, dtype=float).reshape(-1, 3)
    roll = np.arctan2(f[:, 1], f[:, 2])
    pitch = np.arctan2(-f[:, 0], np.hypot(f[:, 1], f[:, 2]))
    return roll, pitch


def tilt_compensated_yaw(m, roll, pitch, declination_rad=0.0):
    """Heading (rad, ENU: 0 = x axis east, counter-clockwise positive) from magnetic field
    vectors m (N x 3, any unit) levelled by roll and pitch (rad)."""
    m = np.asarray(m, dtype=float).reshape(-1, 3)
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    # Ry(pitch) Rx(roll) m: the field in the yaw-only (level) frame.
    y_roll = cr * m[:, 1] - sr * m[:, 2]
    z_roll = sr * m[:, 1] + cr * m[:, 2]
    x_level = cp * m[:, 0] + sp * z_roll
    return wrap(np.arctan2(x_level, y_roll) - declination_rad)


def wrap(a):
    """Angles into [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def nearest(t_ref, t):
    """Index into the sorted t_ref of the sample nearest to each t."""
    t_ref = np.asarray(t_ref)
    i = np.clip(np.searchsorted(t_ref, t), 1, max(len(t_ref) - 1, 1))
    if len(t_ref) == 1:
        return np.zeros(len(np.atleast_1d(t)), dtype=int)
    left = t_ref[i - 1]
    right = t_ref[np.minimum(i, len(t_ref) - 1)]
    return np.where(np.abs(t - left) <= np.abs(right - t), i - 1, i)


def raw_angles(t_acc, f, t_mag=None, m=None, declination_rad=0.0):
    """Raw roll/pitch at the accelerometer's stamps and, when a magnetometer is given, raw
    yaw at the magnetometer's stamps (levelled with the accelerometer sample nearest in
    time). Returns dict with t_rp, roll, pitch and, if m is given, t_yaw, yaw (rad)."""
    roll, pitch = roll_pitch_from_accel(f)
    out = {"t_rp": np.asarray(t_acc, dtype=float), "roll": roll, "pitch": pitch}
    if m is not None and len(m) and len(t_acc):
        k = nearest(t_acc, np.asarray(t_mag, dtype=float))
        out["t_yaw"] = np.asarray(t_mag, dtype=float)
        out["yaw"] = tilt_compensated_yaw(m, roll[k], pitch[k], declination_rad)
    return out
