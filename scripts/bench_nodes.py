#!/usr/bin/python3
"""Node-level figures of the stack (issue 11); prints measured figures, is not a test.

1. The whole stack on a board of this script's own (D frames written to a pty at 400 Hz,
   each write's wall time logged), run three times: (a) one process per node, (b) the
   nodelet stack (launch nodelets:=true: the driver and the estimators in one nodelet
   manager), (c) the single-process stack (launch single_process:=true: imu_stack, every
   estimator served on the driver's reader thread).
   Latency from the C++ probe imu_fusion/latency_probe (bench/latency_probe.cpp), which
   writes receive time and header stamp of every imu/data and tf (odom -> base_link)
   message to a file: as a process of its own (an external subscriber, TCP, tcpNoDelay)
   in both runs and, in (b), also loaded into the manager (what the stack's own nodelets
   see). Figures: frame written -> imu/data received (matched to our write log through
   the stamp, which the driver maps from the board clock onto the host clock), received
   minus stamp for imu/data and tf; median, p99, max. CPU time of every process of the
   stack from /proc/<pid>/stat (utime + stime) over the run as % of one core (in (b) the
   manager plus the `nodelet load` clients); VmRSS. The probes are not counted; the
   external one makes the stack serialise imu/data and /tf for one TCP subscriber, as
   rviz or a recorder would.
2. Offline throughput: broad_eval_core (AHRS core, default filter, 9D) over every BROAD
   trial, CPU time of the child; the Navigator over a simulated flight from
   bench_output/bench_navigation.json when present.
usage: bench_nodes.py [--build-dir build/ws] [--duration 60] [--mode all|both|separate|nodelets|single]
                      [--source pty|virtual] [--realtime-priority N] [--no-offline]
                      [--out bench_output/nodes.json]
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
CLK = os.sysconf("SC_CLK_TCK")


def pick_build_dir(requested):
    # The nodes may not be built in the Release bench tree; fall back to the main tree.
    needed = ["devel/lib/imu_fusion/ahrs_node", "devel/lib/imu_fusion/latency_probe",
              "devel/lib/libimu_fusion_nodelets.so", "devel/lib/libimu_board_driver_nodelets.so",
              "devel/lib/imu_stack/imu_stack"]
    for d in [requested, "build/ws"]:
        if d and all(os.path.exists(os.path.join(ROOT, d, f)) for f in needed):
            return os.path.join(ROOT, d)
    return None


def cpu_s(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK  # utime, stime


def ctx_switches(pid):
    """Voluntary + involuntary context switches of all threads of a process so far."""
    n = 0
    for tid in os.listdir("/proc/%d/task" % pid):
        try:
            with open("/proc/%d/task/%s/status" % (pid, tid)) as f:
                for line in f:
                    if line.startswith(("voluntary_ctxt_switches", "nonvoluntary_ctxt_switches")):
                        n += int(line.split()[1])
        except OSError:
            pass  # a thread that ended
    return n


def rss_kb(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def pct(values, p):
    v = sorted(values)
    if not v:
        return float("nan")
    return v[min(len(v) - 1, int(round(p / 100.0 * (len(v) - 1))))]


def nmea(body):
    c = 0
    for ch in body:
        c ^= ord(ch)
    return "$%s*%02X" % (body, c)


class PtyBoard:
    """Our own board on a pty: D frames at 400 Hz whose `ts` is this script's monotonic
    clock in microseconds, each write's wall time logged; mag every 6th frame, baro every
    13th, a GGA + RMC once a second (a board at rest)."""

    def __init__(self, link):
        # A separate process, so that this script's own work (the launch, reading the
        # probes' files) does not delay the writes.
        import multiprocessing
        self.master, self.slave = os.openpty()
        self.link = link
        if os.path.lexists(link):
            os.remove(link)
        os.symlink(os.ttyname(self.slave), link)
        self.log = link + ".writes"
        self.writes = []  # wall time (s) of each D frame, in order (after close())
        self.stop_event = multiprocessing.Event()
        self.proc = multiprocessing.Process(target=self.run, daemon=True)
        self.proc.start()

    def run(self):
        import select
        import datetime
        period = 1.0 / 400.0
        t0 = time.monotonic()
        k = 0
        writes = []
        while not self.stop_event.is_set():
            k += 1
            target = t0 + k * period
            dt = target - time.monotonic()
            if dt > 0:
                time.sleep(dt)
            while select.select([self.master], [], [], 0)[0]:
                os.read(self.master, 4096)  # the driver's S1 and any command
            ts = int((time.monotonic() - t0) * 1e6) & 0xFFFFFFFF
            f = "PCDts:%d,n:%d,ax:-3,ay:12,az:256,gx:-2,gy:1,gz:3," % (ts, k & 0xFFFF)
            if k % 6 == 0:
                f += "mx:-183,my:77,mz:-402,"
            if k % 13 == 0:
                f += "p:101325,t:231,"
            out = "$" + f + "*\r\n"
            if k % 400 == 0:
                u = datetime.datetime.utcnow()
                hms = u.strftime("%H%M%S") + ".00"
                gga = nmea("GPGGA,%s,5213.0000,N,02100.0000,E,1,09,0.9,110.0,M,34.0,M,," % hms)
                rmc = nmea("GPRMC,%s,A,5213.0000,N,02100.0000,E,0.0,0.0,%s,,," % (hms, u.strftime("%d%m%y")))
                out += "$PCG" + gga + "*\r\n$PCG" + rmc + "*\r\n"
            data = out.encode()
            # The time before the write: a reader on the other core can publish (and an
            # in-process probe receive) before os.write returns to this loop.
            writes.append(time.time())
            os.write(self.master, data)
        import array
        with open(self.log, "wb") as fh:
            array.array("d", writes).tofile(fh)

    def close(self):
        if self.proc is None:
            return
        import array
        self.stop_event.set()
        self.proc.join(5)
        self.proc = None
        a = array.array("d")
        with open(self.log, "rb") as fh:
            a.frombytes(fh.read())
        self.writes = list(a)
        os.remove(self.log)
        os.remove(self.link)


def probe_records(path, t0, t1):
    """(kind, receive_s, stamp_s) lines of a latency probe inside [t0, t1] (receive time)."""
    imu, tf = [], []
    if not os.path.exists(path):
        return imu, tf
    with open(path) as fh:
        for line in fh:
            parts = line.split()
            if len(parts) != 3:
                continue  # a line being written when the file was read
            recv, stamp = float(parts[1]), float(parts[2])
            if t0 <= recv <= t1:
                (imu if parts[0] == "i" else tf).append((recv, stamp))
    return imu, tf


def latency_summary(pairs):
    lat = [r - s for r, s in pairs]
    return {"n": len(lat), "median": 1e3 * pct(lat, 50), "p99": 1e3 * pct(lat, 99), "max": 1e3 * max(lat) if lat else float("nan")}


def latency_from_write(pairs, writes):
    """Receive time minus our own logged write time of the frame nearest the stamp."""
    import bisect
    lat = []
    for recv, st in pairs:
        i = bisect.bisect_left(writes, st)
        cands = [j for j in (i - 1, i) if 0 <= j < len(writes)]
        if cands:
            j = min(cands, key=lambda j: abs(writes[j] - st))
            if abs(writes[j] - st) < 0.00125:
                lat.append(recv - writes[j])
    return {"n": len(lat), "median": 1e3 * pct(lat, 50), "p99": 1e3 * pct(lat, 99), "max": 1e3 * max(lat) if lat else float("nan")}


def find_node(pkg, name):
    # rosrun's lookup (Debian's ROS has no rosrun script).
    import roslib.packages
    found = roslib.packages.find_node(pkg, name)
    if not found:
        raise RuntimeError("bench_nodes: no executable %s in package %s" % (name, pkg))
    return found[0]


def inner(args):
    """Runs inside the workspace's ROS environment: one stack (separate, nodelets or single)."""
    import rosgraph
    import xmlrpc.client

    port = 11300 + os.getpid() % 500
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port,
               IMU_STACK_NODELETS="true" if args.mode == "nodelets" else "false",
               IMU_STACK_SINGLE_PROCESS="true" if args.mode == "single" else "false")
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    tag = "/tmp/imu_board_bench_%d" % os.getpid()
    pty = tag
    board = None
    if args.source == "pty":
        board = PtyBoard(pty)
        cmd = ["roslaunch", "-p", str(port), os.path.join(ROOT, "launch/board.launch"), "port:=" + pty,
               "manager_threads:=%d" % args.manager_threads, "realtime_priority:=%d" % args.realtime_priority,
               "latency_probe:=%s" % ("true" if args.mode == "single" else "false")]
    else:
        cmd = ["roslaunch", "-p", str(port), os.path.join(ROOT, "launch/virtual_board.launch"),
         "port:=" + pty, "duration_s:=%d" % max(150, 2 * args.duration + args.warmup + 60), "loop:=true", "required:=false"]
    launch = subprocess.Popen(cmd, env=env, stdout=open(args.log, "w"), stderr=subprocess.STDOUT)
    probes = []  # (name, process, output file)
    try:
        master = rosgraph.Master("/bench_nodes")
        for _ in range(60):
            try:
                master.getPid()
                break
            except Exception:
                time.sleep(0.5)
        time.sleep(args.warmup)  # start-up: stamp acquisition, filter alignment

        def node_pids():
            pids = {}
            state = master.getSystemState()
            for n in sorted({n for group in state for _, ns in group for n in ns}):
                if n in ("/bench_nodes", "/rosout"):
                    continue
                try:
                    pids[n] = xmlrpc.client.ServerProxy(master.lookupNode(n)).getPid("/bench_nodes")[2]
                except Exception:
                    pass
            return pids

        def window():
            """CPU and RSS of every node over args.duration; (nodes, wall start, wall end, s)."""
            pids = node_pids()
            c0 = {n: cpu_s(p) for n, p in pids.items()}
            x0 = {n: ctx_switches(p) for n, p in pids.items()}
            t0, w0 = time.monotonic(), time.time()
            time.sleep(args.duration)
            w1, wall = time.time(), time.monotonic() - t0
            nodes = {}
            for n, p in pids.items():
                try:
                    nodes[n] = {"pid": p, "cpu_s": cpu_s(p) - c0[n], "rss_kb": rss_kb(p)}
                    nodes[n]["cpu_pct_one_core"] = 100.0 * nodes[n]["cpu_s"] / wall
                    nodes[n]["ctx_switches_per_s"] = (ctx_switches(p) - x0[n]) / wall
                except OSError:
                    pass
            return nodes, w0, w1, wall

        # Window 1: the stack alone (nobody outside subscribes imu/data or /tf).
        nodes_alone, _, _, wall = window()
        # Window 2: with the C++ latency probe (imu_fusion/bench/latency_probe.cpp) as a
        # process of its own (the view of an external subscriber: rviz, a recorder) and,
        # for the nodelet stack, the same probe loaded into the manager (the view of the
        # stack's own nodelets).
        probe_files = {"external": tag + ".probe_external"}
        # With --realtime-priority the probe (the consumer, as an autopilot would be) gets
        # the driver's SCHED_FIFO priority too: else its own wait for a core is measured.
        rt = ["chrt", "-f", str(args.realtime_priority)] if args.realtime_priority > 0 else []
        probes.append(("/latency_probe_external", subprocess.Popen(
            rt + [find_node("imu_fusion", "latency_probe"), "__name:=latency_probe_external",
             "_output:=" + probe_files["external"]], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)))
        if args.mode == "nodelets":
            probe_files["in_manager"] = tag + ".probe_in_manager"
            probes.append(("/latency_probe_in_manager", subprocess.Popen(
                [find_node("nodelet", "nodelet"), "load", "imu_fusion/LatencyProbe", "imu_stack_manager",
                 "__name:=latency_probe_in_manager", "_output:=" + probe_files["in_manager"]],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)))
        if args.mode == "single" and args.source == "pty":
            # imu_stack's own probe (~latency_probe, launched with the stack, idle until
            # now): served with the estimators right after each publish, so its receive
            # time is the publishing time, "frame written -> imu/data published".
            probe_files["in_process"] = tag + ".probe_in_process"
            master.setParam("/latency_probe_in_process/output", probe_files["in_process"])
        time.sleep(3.0)  # the probes connect
        nodes_probed, w0, w1, wall2 = window()
        time.sleep(1.5)  # the probes flush every 0.5 s
        result = {"duration_s": wall, "mode": args.mode, "source": args.source, "nodes": nodes_alone,
                  "realtime_priority": args.realtime_priority,
                  "nodes_with_probes": nodes_probed, "latency_ms": {}}
        writes = None
        if board is not None:
            board.close()
            writes = board.writes
            result["frames_written"] = len(writes)
        for view, path in probe_files.items():
            imu, tf = probe_records(path, w0, w1)
            lat = {"imu_data": latency_summary(imu), "tf": latency_summary(tf),
                   "imu_data_rate_hz": len(imu) / wall2}
            if writes is not None:
                lat["imu_data_from_write"] = latency_from_write(imu, writes)
                lat["tf_from_write"] = latency_from_write(tf, writes)
            result["latency_ms"][view] = lat
        return result
    finally:
        if board is not None:
            board.close()
        for _, proc in probes:
            proc.terminate()
        launch.terminate()
        try:
            launch.wait(20)
        except subprocess.TimeoutExpired:
            launch.kill()
        for _, proc in probes:
            try:
                proc.wait(5)
            except subprocess.TimeoutExpired:
                proc.kill()
        for suffix in (".probe_external", ".probe_in_manager", ".probe_in_process"):
            if os.path.exists(tag + suffix):
                os.remove(tag + suffix)


def offline(build_dir, data_dir):
    out = {}
    broad = os.path.join(data_dir, "broad")
    flat_dir = os.path.join(build_dir, "bench_broad")
    trials = []
    if os.path.isdir(broad):
        os.makedirs(flat_dir, exist_ok=True)
        for f in sorted(os.listdir(broad)):
            if f.endswith(".hdf5"):
                flat = os.path.join(flat_dir, f[:2] + ".bin")
                if not os.path.exists(flat):
                    subprocess.check_call(["/usr/bin/python3", os.path.join(ROOT, "imu_fusion/scripts/broad_to_flat"),
                                           os.path.join(broad, f), flat])
                trials.append((f[:-5], flat))
    exe = os.path.join(build_dir, "devel/lib/imu_fusion/broad_eval_core")
    if trials and os.path.exists(exe):
        samples, duration = 0, 0.0
        for _, flat in trials:
            with open(flat, "rb") as fh:
                head = fh.read(24)
            n = int.from_bytes(head[8:16], "little")
            import struct
            rate = struct.unpack("<d", head[16:24])[0]
            samples += n
            duration += n / rate
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.check_call([exe, "--filter", "decoupled"] + ["%s=%s" % t for t in trials], stdout=subprocess.DEVNULL)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        out["ahrs_broad"] = {"trials": len(trials), "samples": samples, "data_s": duration, "cpu_s": cpu,
                             "samples_per_s": samples / cpu, "x_real_time": duration / cpu,
                             "note": "includes loading the flat files and scoring"}
    nav_json = os.path.join(ROOT, "bench_output/bench_navigation.json")
    if os.path.exists(nav_json):
        with open(nav_json) as fh:
            for b in json.load(fh)["benchmarks"]:
                if b.get("run_name", b["name"]) == "BM_NavigatorFlight" and b.get("aggregate_name") == "median":
                    out["navigator_sim_flight"] = {"samples_per_s": b["items_per_second"],
                                                   "x_real_time": b["items_per_second"] / 400.0,
                                                   "sim_duration_s": b.get("sim_duration_s")}
    return out


def counted(name):
    """A process of the stack (not the board simulator, not the probes)."""
    return not (name.endswith("virtual_board") or name.startswith("/latency_probe"))


def print_live(live):
    title = {"separate": "(a) separate node processes", "nodelets": "(b) nodelet stack, one manager",
             "single": "(c) single process (imu_stack), one thread"}[live["mode"]]
    rt = live.get("realtime_priority", 0)
    print("%s (%s source, 400 Hz, 2 x %.0f s%s):" % (title, live["source"], live["duration_s"],
                                                   ", reader and probe SCHED_FIFO %d" % rt if rt else ""))
    for view, lat in sorted(live["latency_ms"].items()):
        label = {"external": "external probe (own process, TCP)",
                 "in_manager": "probe in the manager (intra-process)",
                 "in_process": "probe in imu_stack (served with the estimators: the publishing time)"}[view]
        print("  latency, %s:" % label)
        for k, goal in (("imu_data_from_write", "frame written -> imu/data received (goal p99 <= 1 ms)"),
                        ("imu_data", "imu/data received - header stamp"),
                        ("tf_from_write", "frame written -> tf odom->base_link received (goal p99 <= 1 ms)"),
                        ("tf", "tf odom->base_link received - stamp")):
            v = lat.get(k)
            if v is None:
                continue
            print("    %-20s median %.3f ms  p99 %.3f ms  max %.3f ms  (n=%d)  %s" % (
                k, v["median"], v["p99"], v["max"], v["n"], goal))
    print("  %-28s %12s %13s %9s %10s" % ("CPU % of one core:", "stack alone", "with probes", "RSS kB", "ctxsw/s"))
    alone, probed = live["nodes"], live["nodes_with_probes"]
    for n in sorted(set(alone) | set(probed)):
        note = ""
        if n.endswith("virtual_board"):
            note = "  (simulator, not counted)"
        elif n.startswith("/latency_probe"):
            note = "  (measurement, not counted)"
        elif n == "/imu_stack_manager":
            note = "  (all nodelets)"
        elif n == "/imu_stack":
            note = "  (driver and estimators)"
        elif live["mode"] == "nodelets":
            note = "  (nodelet load client)"
        a = "%6.2f" % alone[n]["cpu_pct_one_core"] if n in alone else "-"
        p = "%6.2f" % probed[n]["cpu_pct_one_core"] if n in probed else "-"
        rss = (probed.get(n) or alone.get(n))["rss_kb"]
        sw = (alone.get(n) or probed.get(n))["ctx_switches_per_s"]
        print("  %-28s %12s %13s %9d %10.0f%s" % (n, a, p, rss, sw, note))
    total = sum(v["cpu_pct_one_core"] for n, v in alone.items() if counted(n))
    total_p = sum(v["cpu_pct_one_core"] for n, v in probed.items() if counted(n))
    rss = sum(v["rss_kb"] for n, v in alone.items() if counted(n))
    sw = sum(v["ctx_switches_per_s"] for n, v in alone.items() if counted(n))
    print("  %-28s %12.2f %13.2f %9d %10.0f  (goal < 3 %% of one core: %s)" % (
        "whole stack", total, total_p, rss, sw, "met" if total < 3 else "MISSED"))
    live["total_cpu_pct_one_core"] = total
    live["total_cpu_pct_one_core_with_probes"] = total_p
    live["total_rss_kb"] = rss
    live["total_ctx_switches_per_s"] = sw


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build-dir", default="build/ws")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--warmup", type=float, default=15.0)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_output/nodes.json"))
    ap.add_argument("--source", choices=["pty", "virtual"], default="pty",
                    help="pty: this script writes the frames (timestamps its own); virtual: the virtual board's flight")
    ap.add_argument("--mode", choices=["all", "both", "separate", "nodelets", "single"], default="all",
                    help="separate: one process per node; nodelets: the stack in one nodelet manager "
                         "(launch nodelets:=true); single: imu_stack, one process and thread (launch "
                         "single_process:=true); both: separate and nodelets; all: the three, one after the other")
    ap.add_argument("--manager-threads", type=int, default=4,
                    help="worker threads of the nodelet manager (board.launch manager_threads, pty source)")
    ap.add_argument("--realtime-priority", type=int, default=0,
                    help="SCHED_FIFO priority of the driver's reader thread (board.launch realtime_priority, pty "
                         "source) and of the external probe; 0: normal scheduling")
    ap.add_argument("--no-offline", action="store_true", help="skip the offline throughput figures")
    ap.add_argument("--inner", action="store_true")
    ap.add_argument("--log", default=os.path.join(ROOT, "bench_output/nodes_launch.log"))
    args = ap.parse_args()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    if args.inner:
        json.dump(inner(args), open(args.out + ".live", "w"), indent=1)
        return
    build = pick_build_dir(args.build_dir)
    if build is None:
        sys.exit("bench_nodes: no built nodes, nodelets and latency_probe in %s or build/ws (make build first)"
                 % args.build_dir)
    data_dir = os.environ.get("IMU_STACK_DATA_DIR", os.path.join(os.path.dirname(ROOT), "shared/data"))
    env = dict(os.environ, ROS_HOME=os.path.join(ROOT, "build/ros_home_bench"))
    modes = {"all": ["separate", "nodelets", "single"], "both": ["separate", "nodelets"]}.get(args.mode, [args.mode])
    res = {"build_dir": build, "load_average_at_start": os.getloadavg(), "live": {}}
    for mode in modes:
        log = args.log if len(modes) == 1 else args.log.replace(".log", "_%s.log" % mode)
        cmd = ("source %s/devel/setup.bash && exec /usr/bin/python3 %s --inner --mode %s --source %s "
               "--duration %g --warmup %g --manager-threads %d --realtime-priority %d --out %s --log %s") % (
            build, os.path.realpath(__file__), mode, args.source, args.duration, args.warmup, args.manager_threads,
            args.realtime_priority, args.out, log)
        subprocess.check_call(["bash", "-c", cmd], env=env)
        with open(args.out + ".live") as fh:
            res["live"][mode] = json.load(fh)
        os.remove(args.out + ".live")
    res["load_average_at_end"] = os.getloadavg()
    res["offline"] = {} if args.no_offline else offline(build, data_dir)

    print("node level: %s; load average %.2f at start, %.2f at end (a loaded machine is pessimistic)" % (
        build, res["load_average_at_start"][0], res["load_average_at_end"][0]))
    for mode in modes:
        print_live(res["live"][mode])
    for k, v in res["offline"].items():
        print("  offline %-20s %10.0f samples/s CPU  %8.0f x real time  (goal >= 1000x: %s)" % (
            k, v["samples_per_s"], v["x_real_time"], "met" if v["x_real_time"] >= 1000 else "MISSED"))
    json.dump(res, open(args.out, "w"), indent=1)


if __name__ == "__main__":
    main()
