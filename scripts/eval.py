#!/usr/bin/python3
"""make eval: the stack's accuracy on flights it has never seen (docs/eval.md).

    scripts/eval.py [--seeds 10] [--first-seed 1] [--duration-s 150] [--speed 2]
                    [--build-dir build/ws] [--out eval_output] [--keep-bags] [--no-plots]

For each seed k (hardware unit k, flight seed k, calibration session seed 1000 + k):
  1. imu_fusion/scripts/calibrate_session plays the thesis's calibration session on the
     virtual board (--hidden=true) and writes the calibration YAML with the project's
     own tools;
  2. the virtual board (hidden:=true: sensor errors, misalignment, temperature drifts,
     mounting, site, weather, correlated GPS errors and latency drawn from k) flies
     through the shipped launch files and config/*.yaml, live through the nodes, with
     that YAML and the field's charted declination (virtual_board ~site_yaml) and
     nothing else: the board publishes /clock and runs --speed times faster than real
     time (the whole stack on use_sim_time);
  3. scripts/demo_summary.py scores the recorded bag against the board's truth.
Then a table of mean and worst per figure, each beside the raw GPS and the barometer
alone, to stdout and eval_output/eval.md; everything in eval_output/eval.json; the
worst seed's bag kept and plotted (eval_output/worst/: scripts/report's figures and
the error time series). Wall time: about duration/speed + 40 s per seed.
"""
import argparse
import json
import math
import os
import shutil
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import demo_summary  # noqa: E402  (the scorer of make demo)

# (label, estimate key, raw GPS key, barometer key): keys into demo_summary's summary.
ROWS = [
    ("imu/data attitude (deg)", ("attitude_rmse_deg", "imu_data"), None, None),
    ("odometry/filtered attitude (deg)", ("attitude_rmse_deg", "odometry"), None, None),
    ("gps/filtered horizontal (m)", ("horizontal_rmse_m", "fused"), ("horizontal_rmse_m", "gps"), None),
    ("gps/filtered vertical, absolute (m)", ("vertical_rmse_m", "fused"), ("vertical_rmse_m", "gps"), None),
    ("height above take-off, gps/filtered (m)", ("height_rmse_m", "fused"), ("height_rmse_m", "gps"),
     ("height_rmse_m", "baro")),
    ("height above take-off, altitude (m)", ("height_rmse_m", "altitude"), ("height_rmse_m", "gps"),
     ("height_rmse_m", "baro")),
    ("altitude_msl_m (m)", ("altitude_rmse_m", "fused"), ("altitude_rmse_m", "gps"), ("altitude_rmse_m", "baro")),
    ("odometry/filtered velocity (m/s)", ("velocity_rmse_mps", "fused"), None, None),
    ("drift after the 10 s GPS outage (m)", ("outage_drift_m",), None, None),
]


def log(text):
    sys.stderr.write("eval: %s\n" % text)
    sys.stderr.flush()


def lookup(summary, key):
    value = summary
    for k in key:
        if not isinstance(value, dict):
            return None
        value = value.get(k)
    return value if isinstance(value, (int, float)) and math.isfinite(value) else None


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def read_truth(capture, unit, seed, site_yaml):
    """The board's world (for scoring only) and the site file a user would have."""
    import yaml
    r = subprocess.run([capture, "--hidden=true", "--unit=%d" % unit, "--seed=%d" % seed,
                        "--site_yaml=" + site_yaml, "--print-truth-calibration"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True, check=True)
    return yaml.safe_load(r.stdout)


def fly(a, k, seed_dir, calibration, site_yaml, bag):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port,
               ROS_HOME=os.path.join(seed_dir, "ros_home"))
    cmd = ["roslaunch", "-p", str(port), os.path.join(TOP, "launch", "virtual_board.launch"),
           "hidden:=true", "unit:=%d" % k, "seed:=%d" % k, "duration_s:=%g" % a.duration_s,
           "speed:=%g" % a.speed, "publish_clock:=true", "calibration:=" + calibration, "site:=" + site_yaml,
           "record:=true", "bag:=" + bag,
           # A pty path of its own: another stack (a test, a demo) never takes this board.
           "port:=/tmp/imu_board_eval_%d" % port]
    timeout = a.duration_s / a.speed + 120.0
    with open(os.path.join(seed_dir, "roslaunch.log"), "w") as out:
        p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            log("seed %d: roslaunch still running after %.0f s: stopped" % (k, timeout))
            os.killpg(p.pid, 2)
            p.wait(timeout=30)
    # rosbag record is stopped with SIGINT: give it a moment to close the bag.
    for _ in range(40):
        if os.path.exists(bag):
            return True
        time.sleep(0.5)
    return False


def run_seed(a, k, capture):
    seed_dir = os.path.join(a.out, "seed_%02d" % k)
    shutil.rmtree(seed_dir, ignore_errors=True)
    os.makedirs(seed_dir)
    result = {"seed": k, "unit": k, "session_seed": 1000 + k}
    calibration = os.path.join(seed_dir, "calibration.yaml")
    with open(os.path.join(seed_dir, "calibrate_session.log"), "w") as err:
        r = subprocess.run([sys.executable, os.path.join(TOP, "imu_fusion", "scripts", "calibrate_session"),
                            "--unit", str(k), "--seed", str(1000 + k), "--out", calibration,
                            "--work", os.path.join(seed_dir, "session"), "--build-dir", a.build_dir] +
                           (["--", "--rate_hz=%g" % a.session_rate_hz] if a.session_rate_hz else []),
                           stdout=subprocess.PIPE, stderr=err, universal_newlines=True)
    result["calibration_tools"] = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]
    if r.returncode != 0:
        result["error"] = "calibrate_session exit %d (see %s)" % (r.returncode, err.name)
        return result
    shutil.rmtree(os.path.join(seed_dir, "session"), ignore_errors=True)
    site_yaml = os.path.join(seed_dir, "site.yaml")
    truth = read_truth(capture, k, k, site_yaml)
    result["world"] = truth.get("world")
    bag = os.path.join(seed_dir, "flight.bag")
    if not fly(a, k, seed_dir, calibration, site_yaml, bag):
        result["error"] = "no bag recorded (see %s)" % os.path.join(seed_dir, "roslaunch.log")
        return result
    data, counts = demo_summary.read_bag(bag)
    series = {}
    geoid = truth["world"]["site"]["geoid_separation_m"]
    result["summary"] = demo_summary.score(data, counts, bag, geoid, series=series)
    result["bag"] = bag
    result["_series"] = series
    return result


def rescore_seed(r):
    """A seed of a previous run scored again from its bag."""
    if not os.path.exists(r.get("bag") or ""):
        r = dict(r, error="no bag kept (run with --keep-bags)")
        r.pop("summary", None)
        return r
    data, counts = demo_summary.read_bag(r["bag"])
    series = {}
    r = dict(r)
    r["summary"] = demo_summary.score(data, counts, r["bag"], r["world"]["site"]["geoid_separation_m"],
                                      series=series)
    r["_series"] = series
    return r


def aggregate(results):
    table = []
    good = [r for r in results if "summary" in r]
    for label, est, gps, baro in ROWS:
        row = {"figure": label}
        for name, key in (("estimate", est), ("gps", gps), ("baro", baro)):
            if key is None:
                continue
            values = [lookup(r["summary"], key) for r in good]
            values = [v for v in values if v is not None]
            row[name] = {"mean": sum(values) / len(values) if values else None,
                         "worst": max(values) if values else None, "seeds": len(values)}
        table.append(row)
    return table


def markdown(table, results, a):
    def cell(row, name):
        s = row.get(name)
        if not s or s["mean"] is None:
            return "| – | – "
        return "| %.3g | %.3g " % (s["mean"], s["worst"])
    lines = ["RMS errors over %d seeds (%d scored), flights of %g s, mean and worst seed:" %
             (len(results), sum(1 for r in results if "summary" in r), a.duration_s), "",
             "| figure | estimate mean | worst | raw GPS mean | worst | barometer mean | worst |",
             "|---|---|---|---|---|---|---|"]
    scored = sum(1 for r in results if "summary" in r)
    for row in table:
        n = row["estimate"]["seeds"]
        label = row["figure"] + ("" if n == scored else " [%d of %d seeds]" % (n, scored))
        lines.append("| %s %s%s%s|" % (label, cell(row, "estimate"), cell(row, "gps"), cell(row, "baro")))
    lines += ["", "altitude_msl_m is scored from the first message whose variance claims the level "
                  "(below (10 m)^2); a seed where it never does counts out of that row."]
    lost = [r["summary"]["frames"].get("lost") for r in results if "summary" in r]
    lines += ["", "Samples lost by the driver per seed: %s." % ", ".join("n/a" if v is None else str(v) for v in lost)]
    for r in results:
        if "error" in r:
            lines.append("Seed %d not scored: %s." % (r["seed"], r["error"]))
    return "\n".join(lines) + "\n"


def worst_seed(results, table):
    """The seed whose estimate figures, each divided by its mean over the seeds, sum highest."""
    means = {row["figure"]: row["estimate"]["mean"] for row in table if row.get("estimate", {}).get("mean")}
    best, worst = -1.0, None
    for r in results:
        if "summary" not in r:
            continue
        score = sum((lookup(r["summary"], est) or 0.0) / means[label]
                    for label, est, _, _ in ROWS if label in means)
        if score > best:
            best, worst = score, r
    return worst


def plot_series(series, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    groups = [("attitude", "deg"), ("horizontal", "m"), ("vertical", "m"), ("height above take-off", "m")]
    fig, axes = plt.subplots(len(groups), 1, figsize=(11, 11), sharex=True)
    t0 = min(float(t[0]) for t, _ in series.values() if len(t))
    for ax, (prefix, unit) in zip(axes, groups):
        for name, (t, e) in sorted(series.items()):
            if name.startswith(prefix) and len(t):
                ax.plot(t - t0, e, lw=0.8, label=name.replace(" (%s)" % unit, ""))
        ax.set_ylabel("error (%s)" % unit)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10, help="number of seeds (default 10)")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--duration-s", type=float, default=150.0, help="flight length (default 150, at least 90)")
    ap.add_argument("--speed", type=float, default=2.0, help="board seconds per wall second (default 2)")
    ap.add_argument("--build-dir", default=os.path.join(TOP, "build", "ws"))
    ap.add_argument("--out", default=os.path.join(TOP, "eval_output"))
    ap.add_argument("--session-rate-hz", type=float, default=None,
                    help="IMU rate of the calibration session's recording (default: the board's 400 Hz; "
                         "100 = the driver's gather rate, four times less to decode)")
    ap.add_argument("--keep-bags", action="store_true", help="keep every seed's bag (default: the worst only)")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--rescore", action="store_true",
                    help="score the bags of a previous run in --out again (kept with --keep-bags), no flights")
    a = ap.parse_args()
    a.out = os.path.abspath(a.out)
    a.build_dir = os.path.abspath(a.build_dir)
    if os.environ.get("IMU_EVAL_SOURCED") != a.build_dir:
        # roslaunch, rosbag and the nodes come from the build's devel space and its ROS
        setup = os.path.join(a.build_dir, "devel", "setup.bash")
        if not os.path.exists(setup):
            log("%s missing (make build)" % setup)
            return 3
        os.environ["IMU_EVAL_SOURCED"] = a.build_dir
        os.execvp("bash", ["bash", "-c", 'set +u; source "$0" && exec /usr/bin/python3 "$@"', setup,
                           os.path.abspath(__file__)] + sys.argv[1:])
    capture = os.path.join(a.build_dir, "devel", "lib", "imu_board_driver", "virtual_board_capture")
    if not os.access(capture, os.X_OK):
        log("%s not built (make build)" % capture)
        return 3
    os.makedirs(a.out, exist_ok=True)
    results = []
    t_start = time.time()
    previous = {}
    if a.rescore:
        with open(os.path.join(a.out, "eval.json")) as f:
            previous = {r["seed"]: r for r in json.load(f)["seeds"]}
    for k in range(a.first_seed, a.first_seed + a.seeds):
        t_seed = time.time()
        r = rescore_seed(previous[k]) if a.rescore else run_seed(a, k, capture)
        results.append(r)
        figures = r.get("summary", {})
        log("seed %d: %s in %.0f s" % (k, "imu/data %.2f deg, gps/filtered horizontal %.2f m, height %.2f m" % (
            lookup(figures, ("attitude_rmse_deg", "imu_data")) or float("nan"),
            lookup(figures, ("horizontal_rmse_m", "fused")) or float("nan"),
            lookup(figures, ("height_rmse_m", "fused")) or float("nan")) if figures else r.get("error"),
            time.time() - t_seed))
    table = aggregate(results)
    text = markdown(table, results, a)
    worst = worst_seed(results, table)
    report = {"seeds": [{k: v for k, v in r.items() if k != "_series"} for r in results], "table": table,
              "duration_s": a.duration_s, "speed": a.speed, "wall_s": time.time() - t_start,
              "worst_seed": worst["seed"] if worst else None,
              "estimator_knew": "shipped config/*.yaml and launch files; the calibration YAML the tools made "
                                "from the seed's calibration session; the charted declination of the field"}
    if worst and not a.no_plots:
        wdir = os.path.join(a.out, "worst")
        shutil.rmtree(wdir, ignore_errors=True)
        os.makedirs(wdir)
        plot_series(worst["_series"], os.path.join(wdir, "errors.png"),
                    "seed %d: errors against the truth" % worst["seed"])
        geoid = worst["world"]["site"]["geoid_separation_m"]
        subprocess.run([os.path.join(TOP, "scripts", "report"), worst["bag"], "--out", os.path.join(wdir, "report"),
                        "--geoid-separation-m", str(geoid)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if not a.keep_bags and not a.rescore:
        for r in results:
            if "bag" in r and r is not worst and os.path.exists(r["bag"]):
                os.remove(r["bag"])
    with open(os.path.join(a.out, "eval.json"), "w") as f:
        json.dump(demo_summary.json_safe(report), f, indent=2, sort_keys=True)
        f.write("\n")
    with open(os.path.join(a.out, "eval.md"), "w") as f:
        f.write(text)
    sys.stdout.write(text)
    log("%s/eval.json, eval.md%s; %.0f s" % (a.out, ", worst/ (seed %d)" % worst["seed"] if worst else "",
                                             time.time() - t_start))
    return 0 if all("summary" in r for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
