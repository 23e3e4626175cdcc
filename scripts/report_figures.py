"""The figures of scripts/report, one function each, after the thesis's figures 27-38.

Each function takes a Flight (the bag's arrays, see scripts/report) and the output folder
and returns (png file name, figures dict) or raises Skip with the reason, which the page
shows in place of the plot. Times on the x axes are seconds from the first stamp of the
bag; angles in degrees; positions in metres in a local ENU frame.
"""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

import demo_summary as ds  # noqa: E402
import report_angles as ra  # noqa: E402

MAX_POINTS = 2500   # per line: a 150 s bag at 400 Hz would otherwise draw 60k segments
DPI = 90
COLOURS = {"raw": "tab:blue", "filtered": "tab:red", "truth": "black", "gps": "tab:green",
           "baro": "tab:purple", "fused": "tab:red", "naive": "tab:orange", "nav": "tab:cyan"}


class Skip(Exception):
    """A figure that cannot be drawn from this bag; the message says why."""


def thin(*arrays):
    """Every k-th sample so that a line has at most MAX_POINTS points."""
    n = len(arrays[0])
    k = max(1, int(math.ceil(n / float(MAX_POINTS))))
    return [np.asarray(a)[::k] for a in arrays]


def break_wraps(t, a_deg):
    """Angles with NaN inserted where they wrap by +-360 deg, so no vertical lines."""
    t, a = np.asarray(t, dtype=float), np.asarray(a_deg, dtype=float)
    if len(a) < 2:
        return t, a
    jump = np.nonzero(np.abs(np.diff(a)) > 180.0)[0] + 1
    return np.insert(t, jump, np.nan), np.insert(a, jump, np.nan)


def rmse(e):
    e = np.asarray(e, dtype=float)
    e = e[np.isfinite(e)]
    return float(np.sqrt(np.mean(e ** 2))) if e.size else None


def save(fig, out_dir, name, right=0.97):
    # Fixed margins: tight_layout measures every tick label and costs seconds per figure.
    fig.subplots_adjust(left=0.09, right=right, bottom=0.08, top=0.94, hspace=0.12)
    fig.savefig(os.path.join(out_dir, name), dpi=DPI)
    plt.close(fig)
    return name


# --- figures 27-32: roll, pitch, yaw ------------------------------------------------------

def orientation(fl, out_dir, axis):
    """Filtered (imu/data) angle against the raw accelerometer/magnetometer angle and the
    truth; below, the errors against the truth (or filtered minus raw without truth)."""
    k = ["roll", "pitch", "yaw"].index(axis)
    series = {}
    if fl.imu_euler is not None:
        series["filtered"] = (fl.imu_t, np.degrees(fl.imu_euler[:, k]))
    raw = fl.raw_angles
    if raw is not None and (axis != "yaw" or "yaw" in raw):
        t_raw = raw["t_yaw"] if axis == "yaw" else raw["t_rp"]
        series["raw"] = (t_raw, np.degrees(raw[axis]))
    if not series:
        why = "no filtered orientation (%s) and no raw %s" % (
            fl.role_text("imu"), "magnetometer" if axis == "yaw" else "accelerometer")
        raise Skip(why)
    truth = None
    if fl.truth is not None:
        truth = (fl.truth.t, np.degrees(fl.truth.euler[:, k]))

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True,
                                      gridspec_kw={"height_ratios": [2, 1]})
    labels = {"raw": "raw (accelerometer%s)" % (" + magnetometer" if axis == "yaw" else ""),
              "filtered": "filtered (%s)" % fl.topic("imu")}
    for name in ("raw", "filtered"):
        if name in series:
            t, a = thin(*series[name])
            top.plot(*break_wraps(t - fl.t0, a), color=COLOURS[name], label=labels[name],
                     lw=0.6 if name == "raw" else 1.2, alpha=0.6 if name == "raw" else 1.0)
    if truth is not None:
        t, a = thin(*truth)
        top.plot(*break_wraps(t - fl.t0, a), color=COLOURS["truth"], ls="--", lw=1.0,
                 label="truth (%s)" % fl.topic("truth"))
    top.set_ylabel("%s, deg" % axis)
    top.legend(loc="best", fontsize=8)
    top.grid(alpha=0.3)
    top.set_title("%s: filtered against raw accelerometer/magnetometer%s" %
                  (axis.capitalize(), " and truth" if truth is not None else ""))

    figures = {}
    if truth is not None:
        for name in ("raw", "filtered"):
            if name not in series:
                continue
            t, a = series[name]
            keep = (t >= fl.truth.t[0] + fl.skip_start_s) & (t <= fl.truth.t[-1])
            ref = np.degrees(fl.truth.euler_at(t[keep])[:, k])
            err = np.degrees(ra.wrap(np.radians(a[keep] - ref)))
            figures["%s_rmse_deg" % name] = rmse(err)
            te, ee = thin(t[keep], err)
            bottom.plot(te - fl.t0, ee, color=COLOURS[name], lw=0.6 if name == "raw" else 1.0,
                        alpha=0.6 if name == "raw" else 1.0, label="%s - truth" % name)
        bottom.set_ylabel("error, deg")
        bottom.set_ylim(*symmetric_limits([l.get_ydata() for l in bottom.get_lines()]))
    elif len(series) == 2:
        t_f, a_f = series["filtered"]
        t_r, a_r = series["raw"]
        diff = np.degrees(ra.wrap(np.radians(a_f[ra.nearest(t_f, t_r)] - a_r)))
        figures["filtered_minus_raw_rms_deg"] = rmse(diff)
        td, dd = thin(t_r, diff)
        bottom.plot(td - fl.t0, dd, color="tab:gray", lw=0.6, label="filtered - raw")
        bottom.set_ylabel("difference, deg")
    else:
        bottom.text(0.5, 0.5, "only the %s angle is in the bag" % list(series)[0],
                    ha="center", va="center", transform=bottom.transAxes)
    if bottom.get_lines():
        bottom.legend(loc="best", fontsize=8)
    bottom.grid(alpha=0.3)
    bottom.set_xlabel("time, s")
    return save(fig, out_dir, "orientation_%s.png" % axis), figures


def symmetric_limits(ys, floor=1.0):
    """y limits around zero from the 99th percentile, so a few spikes don't flatten it."""
    v = np.concatenate([np.abs(np.asarray(y, dtype=float)) for y in ys]) if ys else np.zeros(1)
    v = v[np.isfinite(v)]
    lim = max(floor, float(np.percentile(v, 99)) * 1.2) if v.size else floor
    return -lim, lim


# --- figures 33-34: altitude ---------------------------------------------------------------

def altitude(fl, out_dir):
    """Altitude above mean sea level from the barometer, the GPS, the baro/GPS blend and
    the navigation filter, with the truth; below, errors against truth (or GPS sigma)."""
    series = []   # (key, label, t, altitude_msl_m)
    if fl.alt_baro is not None:
        series.append(("baro", "barometer (%s)" % fl.topic("altitude_baro"), *fl.alt_baro))
    elif fl.pressure_alt is not None:
        series.append(("baro", "barometer (%s, standard atmosphere)" % fl.topic("pressure"),
                       *fl.pressure_alt))
    if fl.gps is not None:
        series.append(("gps", "GPS (%s)" % fl.topic("gps_fix"), fl.gps.t,
                       fl.gps.llh[:, 2] - fl.geoid_separation_m))
    if fl.alt_fused is not None:
        series.append(("fused", "blend (%s)" % fl.topic("altitude"), *fl.alt_fused))
    if fl.nav_fix is not None:
        series.append(("nav", "navigation filter (%s)" % fl.topic("gps_filtered"), fl.nav_fix.t,
                       fl.nav_fix.llh[:, 2] - fl.geoid_separation_m))
    if not series:
        raise Skip("no barometer, GPS or fused altitude in the bag")
    truth = fl.truth_msl()

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True,
                                      gridspec_kw={"height_ratios": [2, 1]})
    for key, label, t, a in series:
        t, a = thin(t, a)
        style = dict(ls="none", marker=".", ms=4) if key == "gps" else dict(lw=1.0)
        top.plot(t - fl.t0, a, color=COLOURS[key], label=label, **style)
    if truth is not None:
        t, a = thin(*truth)
        top.plot(t - fl.t0, a, color=COLOURS["truth"], ls="--", lw=1.0, label="truth")
    top.set_ylabel("altitude MSL, m")
    top.set_title("Altitude: barometer, GPS (ellipsoid - %.1f m geoid) and the blend" %
                  fl.geoid_separation_m)
    top.legend(loc="best", fontsize=8)
    top.grid(alpha=0.3)

    figures = {}
    if truth is not None:
        for key, label, t, a in series:
            keep = (t >= fl.truth.t[0] + fl.skip_start_s) & (t <= fl.truth.t[-1])
            err = a[keep] - np.interp(t[keep], *truth)
            figures["%s_rmse_m" % key] = rmse(err)
            te, ee = thin(t[keep], err)
            style = dict(ls="none", marker=".", ms=3) if key == "gps" else dict(lw=0.8)
            bottom.plot(te - fl.t0, ee, color=COLOURS[key], label=key + " - truth", **style)
        bottom.set_ylabel("error, m")
        bottom.set_ylim(*symmetric_limits([l.get_ydata() for l in bottom.get_lines()]))
        bottom.legend(loc="best", fontsize=8)
    elif fl.gps is not None and np.isfinite(fl.gps.alt_sigma).any():
        bottom.plot(fl.gps.t - fl.t0, fl.gps.alt_sigma, color=COLOURS["gps"], marker=".", ms=3,
                    ls="none", label="GPS altitude sigma (covariance)")
        bottom.set_ylabel("sigma, m")
        bottom.legend(loc="best", fontsize=8)
    else:
        bottom.text(0.5, 0.5, "no truth and no GPS covariance", ha="center", va="center",
                    transform=bottom.transAxes)
    bottom.grid(alpha=0.3)
    bottom.set_xlabel("time, s")
    return save(fig, out_dir, "altitude.png"), figures


# --- figures 35-36: the track on a local map ----------------------------------------------

def track(fl, out_dir):
    """GPS fixes, the fused track and the truth on a local east/north map."""
    if fl.datum is None and fl.odom is None:
        raise Skip("no GPS fix, fused odometry or truth to draw a track from")
    fig, ax = plt.subplots(figsize=(8, 8))
    figures = {}
    if fl.truth is not None:
        e, n = thin(fl.truth.p[:, 0], fl.truth.p[:, 1])
        ax.plot(e, n, color=COLOURS["truth"], ls="--", lw=1.0, label="truth")
        ax.plot(e[:1], n[:1], "k^", ms=9, label="start")
    if fl.gps is not None and fl.datum is not None:
        enu = fl.enu(fl.gps.llh)
        ax.plot(enu[:, 0], enu[:, 1], ls="none", marker=".", ms=4, color=COLOURS["gps"],
                label="GPS fixes (%s)" % fl.topic("gps_fix"))
        figures["gps_fixes"] = int(len(enu))
    if fl.nav_fix is not None and fl.datum is not None:
        enu = fl.enu(fl.nav_fix.llh)
        e, n = thin(enu[:, 0], enu[:, 1])
        ax.plot(e, n, color=COLOURS["fused"], lw=1.2, label="fused (%s)" % fl.topic("gps_filtered"))
        figures["fused_path_length_m"] = path_length(enu[:, :2])
    elif fl.odom is not None:
        e, n = thin(fl.odom.p[:, 0], fl.odom.p[:, 1])
        ax.plot(e, n, color=COLOURS["fused"], lw=1.2,
                label="fused (%s, its own map frame)" % fl.topic("odom"))
        figures["fused_path_length_m"] = path_length(fl.odom.p[:, :2])
    if not ax.get_lines():
        plt.close(fig)
        raise Skip("no GPS fix, fused position or truth in the bag")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east, m")
    ax.set_ylabel("north, m")
    where = ("truth's origin" if fl.datum_source == "truth" else "first GPS fix")
    ax.set_title("Track on a local ENU map (origin: %s)" % where)
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    return save(fig, out_dir, "track.png"), figures


def path_length(xy):
    return float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))) if len(xy) > 1 else 0.0


# --- figures 37-38: the naive double integration --------------------------------------------

NAIVE_MARKS_S = (10.0, 30.0, 60.0)


def naive_drift(fl, out_dir):
    """Position error of the naive double integration (odometry/naive) over time on a log
    scale, with the fused filter and the GPS for comparison; below, the naive position per
    axis (the thesis's figures 37-38) against the reference."""
    if fl.naive is None:
        raise Skip("no naive integration (%s) in the bag" % fl.role_text("odom_naive"))
    if fl.truth is not None:
        ref_name, ref_at = "truth", fl.truth.position_at
        ref_span = (fl.truth.t[0], fl.truth.t[-1])
    elif fl.odom is not None:
        ref_name = "fused (%s)" % fl.topic("odom")
        ref_span = (fl.odom.t[0], fl.odom.t[-1])

        def ref_at(t):
            return ds.interp_vec(fl.odom.t, fl.odom.p, t)
    else:
        raise Skip("no truth and no fused odometry to measure the naive drift against")

    def errors(t, p):
        keep = (t >= ref_span[0]) & (t <= ref_span[1])
        return t[keep], np.linalg.norm(p[keep] - ref_at(t[keep]), axis=1)

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    t_n, e_n = errors(fl.naive.t, fl.naive.p)
    if not len(t_n):
        plt.close(fig)
        raise Skip("the naive integration does not overlap the reference in time")
    tt, ee = thin(t_n, np.maximum(e_n, 1e-3))
    top.semilogy(tt - fl.t0, ee, color=COLOURS["naive"], lw=1.2, label="naive (%s)" % fl.topic("odom_naive"))
    if fl.truth is not None and fl.odom is not None:
        t_f, e_f = errors(fl.odom.t, fl.odom.p)
        tt, ee = thin(t_f, np.maximum(e_f, 1e-3))
        top.semilogy(tt - fl.t0, ee, color=COLOURS["fused"], lw=1.0, label="fused (%s)" % fl.topic("odom"))
    if fl.truth is not None and fl.gps is not None and fl.datum is not None:
        t_g, e_g = errors(fl.gps.t, fl.enu(fl.gps.llh))
        top.semilogy(t_g - fl.t0, np.maximum(e_g, 1e-3), ls="none", marker=".", ms=3,
                     color=COLOURS["gps"], label="GPS fixes")
    top.set_ylabel("position error vs %s, m" % ref_name.split(" ")[0])
    top.set_title("Naive double integration: drift against %s" % ref_name)
    top.legend(loc="best", fontsize=8)
    top.grid(alpha=0.3, which="both")

    for k, axis in enumerate("xyz"):
        tt, pp = thin(fl.naive.t, fl.naive.p[:, k])
        line, = bottom.plot(tt - fl.t0, pp, lw=1.0, label="naive %s" % axis)
        t_ref = np.linspace(ref_span[0], ref_span[1], 2000)
        bottom.plot(t_ref - fl.t0, ref_at(t_ref)[:, k], color=line.get_color(), ls="--", lw=0.8,
                    label="%s %s" % (ref_name.split(" ")[0], axis))
    bottom.set_yscale("symlog", linthresh=10.0)
    bottom.set_ylabel("position (map), m")
    bottom.set_xlabel("time, s")
    bottom.legend(loc="best", fontsize=7, ncol=3)
    bottom.grid(alpha=0.3)

    figures = {"reference": ref_name.split(" ")[0]}
    start = t_n[0]
    for mark in NAIVE_MARKS_S:
        i = np.searchsorted(t_n, start + mark)
        figures["after_%ds_m" % mark] = float(e_n[i]) if i < len(t_n) else None
    figures["end_m"] = float(e_n[-1])
    figures["duration_s"] = float(t_n[-1] - start)
    for limit in (10.0, 100.0):
        over = np.nonzero(e_n > limit)[0]
        figures["time_to_%dm_s" % limit] = float(t_n[over[0]] - start) if over.size else None
    return save(fig, out_dir, "naive_drift.png"), figures


# --- sensor rates and the driver's counters -------------------------------------------------

def rates(fl, out_dir):
    """Messages per second of every sensor and estimate topic, in 1 s bins of the stamps."""
    roles = [r for r in ("imu_raw", "mag", "pressure", "temperature", "nmea", "gps_fix",
                         "gps_vel", "imu", "altitude", "odom") if fl.data.has(r)]
    if not roles:
        raise Skip("no sensor or estimate topic in the bag")
    fig, ax = plt.subplots(figsize=(10, 5.5))
    figures = {}
    end = max(fl.data.times(r)[-1] for r in roles)
    edges = np.arange(fl.t0, end, 1.0)   # whole bins only: a partial last bin reads as a drop
    if len(edges) < 2:
        edges = np.array([fl.t0, fl.t0 + 1.0])
    for role in roles:
        t = np.sort(fl.data.times(role))
        counts, _ = np.histogram(t, bins=edges)
        ax.step(edges[:-1] - fl.t0, np.maximum(counts, 0.5), where="post", lw=1.0,
                label=fl.topic(role))
        span = t[-1] - t[0]
        gaps = np.diff(t)
        inner = counts[(edges[:-1] >= t[0]) & (edges[1:] <= t[-1])]  # whole bins only
        figures[fl.topic(role)] = {
            "messages": int(len(t)),
            "mean_hz": float((len(t) - 1) / span) if span > 0 else None,
            "min_hz_1s": int(inner.min()) if inner.size else None,
            "max_gap_s": float(gaps.max()) if gaps.size else None}
    ax.set_yscale("log")
    ax.set_ylim(0.4, None)
    ax.set_xlabel("time, s")
    ax.set_ylabel("messages per second (log)")
    ax.set_title("Sensor and estimate rates over time (1 s bins of the stamps)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return save(fig, out_dir, "rates.png", right=0.78), figures


COUNTS = ("frames decoded", "imu messages", "mag messages", "pressure messages", "gps sentences")
TROUBLE = ("frames dropped", "samples lost", "checksum errors", "bytes skipped", "bad values",
           "unknown fields", "imu messages with clipped readings",
           "imu messages missing accel or gyro", "reconnects", "board clock resets",
           "board errors (E frames)")


def counters(fl, out_dir):
    """The driver's cumulative counters (diagnostics) over time: frames and messages above,
    losses and errors below."""
    rows = {}
    times = []
    for stamp, msg in fl.data.msgs("diagnostics"):
        values = {}
        for status in msg.status:
            for kv in status.values:
                if kv.key in COUNTS or kv.key in TROUBLE:
                    try:
                        values[kv.key] = float(kv.value)
                    except ValueError:
                        pass
        if values:
            times.append(stamp)
            for key in set(rows) | set(values):
                rows.setdefault(key, [float("nan")] * (len(times) - 1)).append(values.get(key, float("nan")))
    if not times:
        why = "no diagnostics in the bag" if not fl.data.has("diagnostics") else \
            "the diagnostics carry no driver counters (frames decoded, samples lost, ...)"
        raise Skip(why)
    t = np.array(times) - fl.t0
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for key in COUNTS:
        if key in rows:
            top.plot(t, rows[key], marker=".", ms=3, lw=1.0, label=key)
    top.set_ylabel("count")
    top.set_title("Driver counters over time (diagnostics)")
    top.legend(loc="upper left", fontsize=8)
    top.grid(alpha=0.3)
    for key in TROUBLE:
        if key in rows:
            top_value = np.nanmax(rows[key]) if np.isfinite(rows[key]).any() else 0
            bottom.plot(t, rows[key], marker=".", ms=3, lw=1.0,
                        label="%s (%d)" % (key, top_value), ls="-" if top_value > 0 else ":")
    bottom.set_ylabel("count")
    bottom.set_xlabel("time, s")
    bottom.legend(loc="upper left", fontsize=7, ncol=2)
    bottom.grid(alpha=0.3)
    figures = {}
    for key, v in sorted(rows.items()):
        v = np.asarray(v)
        v = v[np.isfinite(v)]
        figures[key] = int(v[-1]) if v.size else None
    return save(fig, out_dir, "counters.png"), figures
