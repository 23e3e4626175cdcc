"""Helpers shared by the fault rostests: waiting, diagnostics, /proc figures of a node."""
import os
import threading
import time
import xmlrpc.client

import rosgraph
import rosnode
import rospy
from diagnostic_msgs.msg import DiagnosticArray

CLOCK_TICKS = 100.0  # os.sysconf("SC_CLK_TCK") on Linux


def wait_for(predicate, timeout_s, step_s=0.02):
    end = time.time() + timeout_s
    while time.time() < end and not rospy.is_shutdown():
        if predicate():
            return True
        time.sleep(step_s)
    return predicate()


def node_pid(name, timeout_s=20.0):
    """The pid of a ROS node, asked from the node itself (getPid over XML-RPC)."""
    end = time.time() + timeout_s
    while time.time() < end:
        try:
            uri = rosnode.get_api_uri(rosgraph.Master("/faults_test"), name)
            if uri:
                code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/faults_test")
                if code == 1:
                    return int(pid)
        except Exception:  # not registered yet
            pass
        time.sleep(0.2)
    raise AssertionError("node %s never came up" % name)


def rss_kb(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS for pid %d" % pid)


def cpu_s(pid):
    """utime + stime of a process, seconds."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


class ProcessMeter:
    """CPU % and resident memory of some nodes between start() and stop()."""

    def __init__(self, names):
        self.pids = {n: node_pid(n) for n in names}

    def start(self):
        self.t0 = time.time()
        self.cpu0 = {n: cpu_s(p) for n, p in self.pids.items()}
        self.rss0 = {n: rss_kb(p) for n, p in self.pids.items()}

    def stop(self):
        wall = time.time() - self.t0
        out = {}
        for n, p in self.pids.items():
            out[n] = {"cpu_percent": 100.0 * (cpu_s(p) - self.cpu0[n]) / wall,
                      "rss_kb_start": self.rss0[n], "rss_kb_end": rss_kb(p)}
        return out


def report(figures):
    for n, f in sorted(figures.items()):
        line = "%-24s CPU %5.1f %%  RSS %6d kB -> %6d kB" % (n, f["cpu_percent"], f["rss_kb_start"], f["rss_kb_end"])
        rospy.loginfo(line)
        print(line, flush=True)


class DriverDiagnostics:
    """The driver's 'connection' and 'frames' statuses, as last published, plus the
    history of connection levels with their wall times."""

    def __init__(self):
        self.lock = threading.Lock()
        self.frames = {}
        self.connection = {}
        self.levels = []  # (wall time, level, message)
        rospy.Subscriber("diagnostics", DiagnosticArray, self.on_diag, queue_size=50)

    def on_diag(self, m):
        now = time.time()
        with self.lock:
            for s in m.status:
                values = {kv.key: kv.value for kv in s.values}
                if s.name.endswith("frames") and "frames decoded" in values:
                    self.frames = values
                if s.name.endswith("connection") and "reconnects" in values:
                    self.connection = dict(values, level=ord(s.level) if isinstance(s.level, bytes) else s.level,
                                           message=s.message)
                    self.levels.append((now, self.connection["level"], s.message))

    def counter(self, name):
        with self.lock:
            return int(float(self.frames.get(name, 0)))

    def snapshot(self):
        with self.lock:
            return dict(self.frames)


def open_files(pid):
    """What the process's descriptors point at now. A descriptor closed between the
    listing and its readlink (a driver retrying a port opens and closes them all the
    time) is skipped: it is not open any more."""
    names = []
    for fd in os.listdir("/proc/%d/fd" % pid):
        try:
            names.append(os.readlink("/proc/%d/fd/%s" % (pid, fd)))
        except FileNotFoundError:
            pass
    return names
