#!/usr/bin/python3
"""Node-level figures of the stack (issue 11); prints measured figures, is not a test.

1. The whole stack on the virtual board (a simulated flight written to a pty at 400 Hz):
   latency of imu/data and of tf (arrival in a subscriber of this script minus the
   message's header stamp, which the driver maps from the board clock onto the host
   clock, so it is the time the sample was written, up to the stamp filter's residual;
   the figure includes this subscriber's own rospy delivery, so it is an upper bound),
   median and p99; CPU time of each node from /proc/<pid>/stat (utime + stime) over the
   run as % of one core; VmRSS of each node.
2. Offline throughput: broad_eval_core (AHRS core, default filter, 9D) over every BROAD
   trial, CPU time of the child; the Navigator over a simulated flight from
   bench_output/bench_navigation.json when present.
usage: bench_nodes.py [--build-dir build/ws] [--duration 60] [--out bench_output/nodes.json]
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
    for d in [requested, "build/ws"]:
        if d and os.path.exists(os.path.join(ROOT, d, "devel/lib/imu_fusion/ahrs_node")):
            return os.path.join(ROOT, d)
    return None


def cpu_s(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK  # utime, stime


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
        # A separate process, so that this script's subscriber (rospy threads, the GIL)
        # does not delay the writes.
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
            os.write(self.master, out.encode())
            writes.append(time.time())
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


def inner(args):
    """Runs inside the workspace's ROS environment."""
    import rosgraph
    import rospy
    import xmlrpc.client
    from sensor_msgs.msg import Imu
    from tf2_msgs.msg import TFMessage

    port = 11300 + os.getpid() % 500
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port)
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    pty = "/tmp/imu_board_bench_%d" % os.getpid()
    board = None
    if args.source == "pty":
        board = PtyBoard(pty)
        cmd = ["roslaunch", "-p", str(port), os.path.join(ROOT, "launch/board.launch"), "port:=" + pty]
    else:
        cmd = ["roslaunch", "-p", str(port), os.path.join(ROOT, "launch/virtual_board.launch"),
         "port:=" + pty, "duration_s:=%d" % max(150, args.duration + args.warmup + 60), "loop:=true", "required:=false"]
    launch = subprocess.Popen(cmd,
        env=env, stdout=open(args.log, "w"), stderr=subprocess.STDOUT)
    try:
        master = rosgraph.Master("/bench_nodes")
        for _ in range(60):
            try:
                master.getPid()
                break
            except Exception:
                time.sleep(0.5)
        rospy.init_node("bench_nodes", disable_signals=True)
        lat_imu, lat_tf, arrivals = [], [], []
        recording = [False]

        def on_imu(m):
            if recording[0]:
                now = rospy.get_rostime()
                lat_imu.append((now - m.header.stamp).to_sec())
                arrivals.append((now.to_sec(), m.header.stamp.to_sec()))

        def on_tf(m):
            if recording[0]:
                now = rospy.get_rostime()
                for t in m.transforms:
                    if t.child_frame_id.endswith("base_link"):
                        lat_tf.append((now - t.header.stamp).to_sec())

        rospy.Subscriber("imu/data", Imu, on_imu, queue_size=1000, tcp_nodelay=True)
        rospy.Subscriber("/tf", TFMessage, on_tf, queue_size=1000, tcp_nodelay=True)
        time.sleep(args.warmup)  # start-up: stamp acquisition, filter alignment
        pids = {}
        state = master.getSystemState()
        names = sorted({n for group in state for _, ns in group for n in ns})
        for n in names:
            if n in ("/bench_nodes", "/rosout"):
                continue
            try:
                pid = xmlrpc.client.ServerProxy(master.lookupNode(n)).getPid("/bench_nodes")[2]
                pids[n] = pid
            except Exception:
                pass
        c0 = {n: cpu_s(p) for n, p in pids.items()}
        t0 = time.monotonic()
        recording[0] = True
        time.sleep(args.duration)
        recording[0] = False
        wall = time.monotonic() - t0
        nodes = {}
        for n, p in pids.items():
            try:
                nodes[n] = {"pid": p, "cpu_s": cpu_s(p) - c0[n], "rss_kb": rss_kb(p)}
                nodes[n]["cpu_pct_one_core"] = 100.0 * nodes[n]["cpu_s"] / wall
            except OSError:
                pass
        result = {
            "duration_s": wall,
            "imu_data_latency_ms": {"n": len(lat_imu), "median": 1e3 * pct(lat_imu, 50), "p99": 1e3 * pct(lat_imu, 99)},
            "tf_latency_ms": {"n": len(lat_tf), "median": 1e3 * pct(lat_tf, 50), "p99": 1e3 * pct(lat_tf, 99)},
            "imu_data_rate_hz": len(lat_imu) / wall,
            "nodes": nodes,
        }
        if board is not None:
            # Arrival minus our own logged write time of the frame nearest the stamp.
            import bisect
            board.close()
            w = board.writes
            lat_w = []
            for arr, st in arrivals:
                i = bisect.bisect_left(w, st)
                cands = [j for j in (i - 1, i) if 0 <= j < len(w)]
                if cands:
                    j = min(cands, key=lambda j: abs(w[j] - st))
                    if abs(w[j] - st) < 0.00125:
                        lat_w.append(arr - w[j])
            result["imu_data_latency_from_write_ms"] = {"n": len(lat_w), "median": 1e3 * pct(lat_w, 50),
                                                        "p99": 1e3 * pct(lat_w, 99)}
            result["frames_written"] = len(w)
        result["source"] = args.source
        rospy.signal_shutdown("done")
        return result
    finally:
        if board is not None:
            board.close()
        launch.terminate()
        try:
            launch.wait(20)
        except subprocess.TimeoutExpired:
            launch.kill()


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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build-dir", default="build/ws")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--warmup", type=float, default=15.0)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_output/nodes.json"))
    ap.add_argument("--source", choices=["pty", "virtual"], default="pty",
                    help="pty: this script writes the frames (timestamps its own); virtual: the virtual board's flight")
    ap.add_argument("--inner", action="store_true")
    ap.add_argument("--log", default=os.path.join(ROOT, "bench_output/nodes_launch.log"))
    args = ap.parse_args()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    if args.inner:
        json.dump(inner(args), open(args.out + ".live", "w"), indent=1)
        return
    build = pick_build_dir(args.build_dir)
    if build is None:
        sys.exit("bench_nodes: no built nodes in %s or build/ws (make build first)" % args.build_dir)
    data_dir = os.environ.get("IMU_STACK_DATA_DIR", os.path.join(os.path.dirname(ROOT), "shared/data"))
    cmd = "source %s/devel/setup.bash && exec /usr/bin/python3 %s --inner --source %s --duration %g --warmup %g --out %s --log %s" % (
        build, os.path.realpath(__file__), args.source, args.duration, args.warmup, args.out, args.log)
    env = dict(os.environ, ROS_HOME=os.path.join(ROOT, "build/ros_home_bench"))
    subprocess.check_call(["bash", "-c", cmd], env=env)
    with open(args.out + ".live") as fh:
        live = json.load(fh)
    os.remove(args.out + ".live")
    res = {"build_dir": build, "live": live, "offline": offline(build, data_dir)}
    json.dump(res, open(args.out, "w"), indent=1)

    print("node level (400 Hz, %.0f s; machine shared and loaded: pessimistic)" % live["duration_s"])
    print("  source: %s" % live["source"])
    for k, goal in (("imu_data_latency_from_write_ms", "p99 <= 1 ms"), ("imu_data_latency_ms", ""), ("tf_latency_ms", "")):
        v = live.get(k)
        if v is None:
            continue
        print("  %-22s median %.3f ms  p99 %.3f ms  (n=%d)  %s" % (k, v["median"], v["p99"], v["n"], goal))
    total_cpu = 0.0
    for n, v in sorted(live["nodes"].items()):
        simulator = n.endswith("virtual_board")  # the board's stand-in, not part of the stack
        if not simulator:
            total_cpu += v["cpu_pct_one_core"]
        print("  %-28s CPU %6.2f %% of one core  RSS %7d kB%s" % (n, v["cpu_pct_one_core"], v["rss_kb"],
                                                                 "  (simulator, not counted)" if simulator else ""))
    print("  %-28s CPU %6.2f %% of one core  (goal < 3 %%: %s)" % ("whole stack", total_cpu,
                                                                 "met" if total_cpu < 3 else "MISSED"))
    res["live"]["total_cpu_pct_one_core"] = total_cpu
    for k, v in res["offline"].items():
        print("  offline %-20s %10.0f samples/s CPU  %8.0f x real time  (goal >= 1000x: %s)" % (
            k, v["samples_per_s"], v["x_real_time"], "met" if v["x_real_time"] >= 1000 else "MISSED"))
    json.dump(res, open(args.out, "w"), indent=1)


if __name__ == "__main__":
    main()
