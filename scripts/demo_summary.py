#!/usr/bin/python3
"""Scores a bag of the stack on the virtual board against the virtual board's truth.

    demo_summary.py BAG [--out summary.json] [--geoid-separation-m 40]

Reads the truth the virtual board publishes (virtual_board/truth: nav_msgs/Odometry in
the local ENU `map` frame around the start; virtual_board/truth_fix: NavSatFix with the
ellipsoidal altitude) and the stack's outputs, and writes:

  frames:   sent by the board, decoded/dropped/lost by the driver (last diagnostics)
  messages: count per topic
  orientation_rmse_deg: {roll, pitch, yaw, total}     imu/data vs truth
  altitude_rmse_m:      {baro, gps, fused}            altitude/baro, gps/fix, altitude (MSL; the
                        barometer's and altitude's from their first message whose variance
                        claims the level, below (10 m)^2: msl_claimed_after_s)
  position_rmse_m:      {gps, fused, naive}           3-D, against the truth position
  velocity_rmse_mps:    {fused, naive}
  outage_drift_m:       fused position error when the GPS comes back after its longest gap
  attitude_rmse_deg:    {imu_data, odometry}           total angle, imu/data and odometry/filtered
  horizontal_rmse_m:    {gps, fused}                   gps/fix and gps/filtered, horizontal
  vertical_rmse_m:      {gps, fused}                   the same, vertical (absolute)
  height_rmse_m:        {gps, fused, altitude, baro}   height above the take-off point: each
                        estimate less its own mean on the ground before the take-off run
                        (altitude and altitude/baro: altitude_relative_m; altitude/baro so
                        levelled is the barometer alone)

Estimates are compared at their own stamps with the truth interpolated there. A figure
whose inputs are not in the bag is null, with the reason under "notes".
"""
import argparse
import json
import math
import sys

import numpy as np
import rosbag

EARTH_RADIUS_M = 6378137.0
MSL_VALID_VARIANCE_M2 = 100.0  # altitude_msl_m is scored once its variance is below (10 m)^2


def stamp(msg, t):
    h = getattr(msg, "header", None)
    if h is not None and h.stamp.to_sec() > 0:
        return h.stamp.to_sec()
    return t.to_sec()


def read_bag(path):
    data = {}
    counts = {}
    with rosbag.Bag(path) as bag:
        for topic, msg, t in bag.read_messages():
            counts[topic] = counts.get(topic, 0) + 1
            data.setdefault(topic, []).append((stamp(msg, t), msg))
    return data, counts


def quat_mul(a, b):
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=1)


def quat_conj(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def euler_xyz(q):
    """Roll, pitch, yaw (rad) of body->world quaternions (w, x, y, z), thesis 3.1."""
    w, x, y, z = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=1)


def rotate(q, v):
    """Rotates vectors v (N x 3) by quaternions q (N x 4)."""
    qv = np.concatenate([np.zeros((len(v), 1)), v], axis=1)
    return quat_mul(quat_mul(q, qv), quat_conj(q))[:, 1:]


def interp_quat(t_ref, q_ref, t):
    """Normalised linear interpolation of reference quaternions at times t."""
    i = np.clip(np.searchsorted(t_ref, t), 1, len(t_ref) - 1)
    t0, t1 = t_ref[i - 1], t_ref[i]
    a = np.clip((t - t0) / np.maximum(t1 - t0, 1e-9), 0, 1)[:, None]
    q0, q1 = q_ref[i - 1], q_ref[i]
    q1 = np.where((np.sum(q0 * q1, axis=1) < 0)[:, None], -q1, q1)
    q = (1 - a) * q0 + a * q1
    return q / np.linalg.norm(q, axis=1)[:, None]


def interp_vec(t_ref, v_ref, t):
    return np.stack([np.interp(t, t_ref, v_ref[:, k]) for k in range(v_ref.shape[1])], axis=1)


def regular_stamps(t, max_residual_s=0.05):
    """The truth is sampled at a fixed board period but stamped when its batch was
    written (jitter of a few ms, some duplicates): a straight line through the stamps
    recovers the sampling instants. Kept as they are if they do not fit a line (a pause)."""
    if len(t) < 3:
        return t
    i = np.arange(len(t))
    b, a = np.polyfit(i, t, 1)
    fitted = a + b * i
    return fitted if np.max(np.abs(fitted - t)) < max_residual_s else t


def inside(t_ref, t):
    return (t >= t_ref[0]) & (t <= t_ref[-1])


def rmse(e):
    e = np.asarray(e)
    return float(np.sqrt(np.mean(e ** 2))) if e.size else None


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def geodetic_to_enu(lat, lon, alt, lat0, lon0, alt0):
    """Local tangent plane with the WGS 84 radii of curvature at the datum (meridian M,
    prime vertical N): centimetre-exact over the few km of a flight."""
    a, f = 6378137.0, 1.0 / 298.257223563
    e2 = f * (2 - f)
    s = math.sin(math.radians(lat0))
    w = math.sqrt(1 - e2 * s * s)
    m_radius = a * (1 - e2) / w ** 3 + alt0
    n_radius = a / w + alt0
    e = np.radians(lon - lon0) * n_radius * math.cos(math.radians(lat0))
    n = np.radians(lat - lat0) * m_radius
    return np.stack([e, n, alt - alt0], axis=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bag")
    ap.add_argument("--out", default=None)
    ap.add_argument("--geoid-separation-m", type=float, default=40.0,
                    help="ellipsoid height minus MSL height of the simulated site (default 40)")
    ap.add_argument("--skip-start-s", type=float, default=5.0,
                    help="seconds of alignment at the start left out of the scores (default 5)")
    args = ap.parse_args()

    data, counts = read_bag(args.bag)
    summary = score(data, counts, args.bag, args.geoid_separation_m, args.skip_start_s)
    return finish(summary, args.out)


def score(data, counts, bag_path, geoid_separation_m=40.0, skip_start_s=5.0, series=None):
    """The figures of the module docstring from data = {topic: [(stamp_s, msg)]} (as
    read_bag returns; scripts/report passes its own reading of the bag) and the message
    counts per topic. series: a dict to receive the error time series (name: (t, e))."""
    notes = []
    if series is None:
        series = {}
    summary = {"bag": bag_path, "messages": counts}

    def topic(name):
        return data.get(name) or data.get("/" + name) or []

    # --- frames ---------------------------------------------------------------------
    frames = {"sent": None, "decoded": None, "dropped": None, "lost": None}
    sent = topic("virtual_board/frames_sent")
    if sent:
        frames["sent"] = int(sent[-1][1].data)
    for _, msg in reversed(topic("diagnostics")):
        found = False
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if "frames decoded" in values:
                frames["decoded"] = int(values["frames decoded"])
                frames["dropped"] = int(values["frames dropped"])
                frames["lost"] = int(values["samples lost"])
                found = True
        if found:
            break
    summary["frames"] = frames

    truth = topic("virtual_board/truth")
    if not truth:
        notes.append("no virtual_board/truth in the bag: no accuracy figures")
        summary["notes"] = notes
        return summary
    t_truth = regular_stamps(np.array([t for t, _ in truth]))
    p_truth = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                        for _, m in truth])
    q_truth = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x,
                         m.pose.pose.orientation.y, m.pose.pose.orientation.z] for _, m in truth])
    # The truth's twist is in base_link (nav_msgs/Odometry): rotate it into the world.
    v_body_truth = np.array([[m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z]
                             for _, m in truth])
    v_truth = rotate(q_truth, v_body_truth)
    t_begin = t_truth[0] + skip_start_s

    truth_fix = topic("virtual_board/truth_fix")
    datum = None
    if truth_fix:
        # Datum: the geodetic point of the truth's local origin, from the first pair.
        t_f = np.array([t for t, _ in truth_fix])
        llh = np.array([[m.latitude, m.longitude, m.altitude] for _, m in truth_fix])
        p0 = interp_vec(t_truth, p_truth, t_f[:1])[0]
        lat0 = llh[0, 0] - math.degrees(p0[1] / EARTH_RADIUS_M)
        lon0 = llh[0, 1] - math.degrees(p0[0] / (EARTH_RADIUS_M * math.cos(math.radians(llh[0, 0]))))
        datum = (lat0, lon0, llh[0, 2] - p0[2])
    else:
        notes.append("no virtual_board/truth_fix: GPS figures unavailable")

    def keep(t):
        return inside(t_truth, t) & (t >= t_begin)

    # --- orientation ----------------------------------------------------------------
    imu = topic("imu/data")
    if imu:
        t = np.array([s for s, _ in imu])
        q = np.array([[m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z]
                      for _, m in imu])
        k = keep(t)
        qt = interp_quat(t_truth, q_truth, t[k])
        err = quat_mul(q[k], quat_conj(qt))
        total = 2 * np.degrees(np.arccos(np.clip(np.abs(err[:, 0]), 0, 1)))
        d = np.degrees(wrap(euler_xyz(q[k]) - euler_xyz(qt)))
        summary["orientation_rmse_deg"] = {"roll": rmse(d[:, 0]), "pitch": rmse(d[:, 1]),
                                           "yaw": rmse(d[:, 2]), "total": rmse(total)}
        series["attitude imu/data (deg)"] = (t[k], total)
    else:
        notes.append("no imu/data")

    # --- altitude (MSL) -------------------------------------------------------------
    alt = {}
    if datum is not None:
        alt0_msl = datum[2] - geoid_separation_m

        def alt_rmse(name, values):
            if not values:
                notes.append("no %s" % name)
                return None
            t = np.array([s for s, _ in values])
            a = np.array([v for _, v in values])
            k = keep(t)
            truth_msl = interp_vec(t_truth, p_truth[:, 2:3], t[k])[:, 0] + alt0_msl
            return rmse(a[k] - truth_msl)

        # MSL from the first message that claims it (variance below MSL_VALID_VARIANCE_M2:
        # a gps-referenced barometer carries a provisional level until its reference is set).
        # A node whose level never claims that precision (its GPS reports a larger vertical
        # error) is scored over the whole flight, and the summary says it never claimed it.
        def claimed(msgs):
            valid = [i for i, (_, m) in enumerate(msgs) if m.altitude_msl_variance_m2 < MSL_VALID_VARIANCE_M2]
            return msgs[valid[0]:] if valid else msgs

        for key, name in (("baro", "altitude/baro"), ("fused", "altitude")):
            msgs = topic(name)
            valid = [s for s, m in msgs if m.altitude_msl_variance_m2 < MSL_VALID_VARIANCE_M2]
            summary.setdefault("msl_claimed_after_s", {})[key] = valid[0] - t_truth[0] if valid else None
            if msgs and not valid:
                notes.append("%s never claimed its MSL level (variance >= %.0f m^2): scored throughout"
                             % (name, MSL_VALID_VARIANCE_M2))
        alt["baro"] = alt_rmse("altitude/baro",
                               [(s, m.altitude_msl_m) for s, m in claimed(topic("altitude/baro"))])
        alt["gps"] = alt_rmse("gps/fix", [(s, m.altitude - geoid_separation_m)
                                          for s, m in topic("gps/fix")
                                          if m.status.status >= 0 and math.isfinite(m.altitude)])
        alt["fused"] = alt_rmse("altitude", [(s, m.altitude_msl_m) for s, m in claimed(topic("altitude"))])
        summary["altitude_rmse_m"] = alt

    # --- position and velocity ------------------------------------------------------
    pos, vel = {}, {}
    if datum is not None:
        fix_vectors = {}

        def fix_errors(name):
            fixes = [(s, m) for s, m in topic(name) if m.status.status >= 0]
            if not fixes:
                return None, None
            t = np.array([s for s, _ in fixes])
            llh = np.array([[m.latitude, m.longitude, m.altitude] for _, m in fixes])
            k = keep(t)
            enu_all = geodetic_to_enu(llh[:, 0], llh[:, 1], llh[:, 2], *datum)
            enu = enu_all[k]
            # kept errors, and every position (the ground phase levels the height above take-off)
            fix_vectors[name] = (t[k], enu - interp_vec(t_truth, p_truth, t[k]), (t, enu_all))
            return t[k], np.linalg.norm(enu - interp_vec(t_truth, p_truth, t[k]), axis=1)

        _, e = fix_errors("gps/fix")
        pos["gps"] = rmse(e) if e is not None else None
        t_fused, e_fused = fix_errors("gps/filtered")
        pos["fused"] = rmse(e_fused) if e_fused is not None else None
        if e_fused is None:
            notes.append("no gps/filtered")

        # Outage drift: the fused error just before the GPS returns from its longest gap.
        gps = [s for s, m in topic("gps/fix") if m.status.status >= 0]
        if len(gps) > 2 and e_fused is not None:
            gaps = np.diff(gps)
            i = int(np.argmax(gaps))
            if gaps[i] > 3.0:
                back = gps[i + 1]
                before = (t_fused < back) & (t_fused > back - 1.0)
                summary["outage_s"] = float(gaps[i])
                summary["outage_drift_m"] = float(np.max(e_fused[before])) if before.any() else None
            else:
                notes.append("no GPS outage in the bag: outage_drift_m unavailable")

    def odom_errors(name):
        odom = topic(name)
        if not odom:
            return None, None
        t = np.array([s for s, _ in odom])
        p = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                      for _, m in odom])
        q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x,
                       m.pose.pose.orientation.y, m.pose.pose.orientation.z] for _, m in odom])
        v_body = np.array([[m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z]
                           for _, m in odom])
        k = keep(t)
        v_world = rotate(q[k], v_body[k])
        ep = np.linalg.norm(p[k] - interp_vec(t_truth, p_truth, t[k]), axis=1)
        ev = np.linalg.norm(v_world - interp_vec(t_truth, v_truth, t[k]), axis=1)
        return ep, ev

    odom = topic("odometry/filtered")
    if odom:
        t = np.array([s for s, _ in odom])
        q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x,
                       m.pose.pose.orientation.y, m.pose.pose.orientation.z] for _, m in odom])
        k = keep(t)
        err = quat_mul(q[k], quat_conj(interp_quat(t_truth, q_truth, t[k])))
        total = 2 * np.degrees(np.arccos(np.clip(np.abs(err[:, 0]), 0, 1)))
        series["attitude odometry/filtered (deg)"] = (t[k], total)
    attitude = {"imu_data": summary.get("orientation_rmse_deg", {}).get("total"),
                "odometry": rmse(series["attitude odometry/filtered (deg)"][1]) if odom else None}
    summary["attitude_rmse_deg"] = attitude

    if datum is not None:
        horizontal, vertical = {}, {}
        for key, name in (("gps", "gps/fix"), ("fused", "gps/filtered")):
            if name in fix_vectors:
                t, e, _ = fix_vectors[name]
                horizontal[key] = rmse(np.linalg.norm(e[:, :2], axis=1))
                # A 2D fix has no altitude (NaN): the raw GPS's vertical row skips it; an
                # estimate's NaN stays in and shows as no figure.
                up = e[np.isfinite(e[:, 2]), 2] if key == "gps" else e[:, 2]
                vertical[key] = rmse(up)
                series["horizontal %s (m)" % name] = (t, np.linalg.norm(e[:, :2], axis=1))
                series["vertical %s (m)" % name] = (t, e[:, 2])
            else:
                horizontal[key] = vertical[key] = None
        summary["horizontal_rmse_m"] = horizontal
        summary["vertical_rmse_m"] = vertical
        summary["height_rmse_m"] = height_above_takeoff(
            t_truth, p_truth, v_truth, {
                "gps": fix_vectors["gps/fix"][2] if "gps/fix" in fix_vectors else None,
                "fused": fix_vectors["gps/filtered"][2] if "gps/filtered" in fix_vectors else None,
                "altitude": altitude_series(topic("altitude")),
                "baro": altitude_series(topic("altitude/baro"))}, notes, series)

    ep, ev = odom_errors("odometry/filtered")
    if ev is not None:
        vel["fused"] = rmse(ev)
        if pos.get("fused") is None:
            pos["fused"] = rmse(ep)
    ep, ev = odom_errors("odometry/naive")
    if ep is not None:
        pos["naive"] = rmse(ep)
        vel["naive"] = rmse(ev)
    else:
        notes.append("no odometry/naive")
    summary["position_rmse_m"] = pos
    summary["velocity_rmse_mps"] = vel
    summary["notes"] = notes
    return summary


def altitude_series(msgs):
    """(t, N x 3 array with the height above the start point in the last column) of
    baro_altitude's messages."""
    if not msgs:
        return None
    t = np.array([s for s, _ in msgs])
    a = np.array([m.altitude_relative_m for _, m in msgs])
    return t, np.stack([np.zeros_like(a), np.zeros_like(a), a], axis=1)


def height_above_takeoff(t_truth, p_truth, v_truth, estimates, notes, series):
    """RMS error of the height above the take-off point: each estimate (t, N x 3 positions,
    up last) levelled by its own mean on the ground before the take-off run, the truth by
    its own. The ground window: from 2 s after the start to 0.5 s before the first motion."""
    moving = np.nonzero(np.linalg.norm(v_truth, axis=1) > 0.2)[0]
    if not len(moving):
        notes.append("the truth never moves: height above take-off unavailable")
        return {}
    t0, t1 = t_truth[0] + 2.0, t_truth[moving[0]] - 0.5
    ground = (t_truth >= t0) & (t_truth <= t1)
    z0 = float(np.mean(p_truth[ground, 2])) if ground.any() else 0.0
    out = {}
    for key, value in estimates.items():
        if value is None:
            out[key] = None
            continue
        t, p = value
        if key == "gps":  # a 2D fix has no altitude
            t, p = t[np.isfinite(p[:, 2])], p[np.isfinite(p[:, 2])]
        on_ground = (t >= t0) & (t <= t1)
        if not on_ground.any():
            notes.append("no %s on the ground before the take-off: its height above take-off unavailable" % key)
            out[key] = None
            continue
        after = (t > t1) & inside(t_truth, t)
        h = p[after, 2] - np.mean(p[on_ground, 2])
        e = h - (np.interp(t[after], t_truth, p_truth[:, 2]) - z0)
        out[key] = rmse(e)
        series["height above take-off %s (m)" % key] = (t[after], e)
    return out


def json_safe(value):
    """NaN and infinities are not JSON: a figure that could not be computed is null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def finish(summary, out):
    text = json.dumps(json_safe(summary), indent=2, sort_keys=True)
    if out:
        with open(out, "w") as f:
            f.write(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
