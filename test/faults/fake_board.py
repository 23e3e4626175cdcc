"""A scripted board on a pseudo-terminal, for the driver's fault tests: D frames at a
fixed rate with the fields a test asks for, G frames once a second, an optional status
field. The device path is a symlink to the pty's slave side, as a udev rule would make.

unplug() / plug() pull the cable and put it back (the pty closed and the path removed,
then a new pty behind the same path). With answer_commands the board also reads what
the host sends: S0/S1 stop and start streaming (a board plugged back in starts quiet,
as after a power cycle), G<n> sends n samples, R1 one; PtyNmea is a GPS receiver on a
pty of its own."""
import fcntl
import os
import re
import select
import threading
import time


def checksum(body):
    x = 0
    for c in body.encode():
        x ^= c
    return "%02X" % x


class PtyDevice:
    """A device behind a symlinked pty that can be unplugged and plugged back."""

    def __init__(self, path, nonblocking=False):
        self.path = path
        self.nonblocking = nonblocking
        self.lock = threading.Lock()  # guards the descriptors and what subclasses keep
        self.master = self.slave = None
        self.dropped_bytes = 0  # nonblocking: bytes the host did not take in time
        self.stop = threading.Event()
        self.plug()

    def plug(self):
        with self.lock:
            if self.master is not None:
                return
            master, slave = os.openpty()
            if self.nonblocking:
                fcntl.fcntl(master, fcntl.F_SETFL, fcntl.fcntl(master, fcntl.F_GETFL) | os.O_NONBLOCK)
            self.master, self.slave = master, slave  # slave kept open: the pty never hangs up
            self.slave_name = os.ttyname(slave)
            if os.path.lexists(self.path):
                os.remove(self.path)
            os.symlink(self.slave_name, self.path)
            self.on_plug()

    def on_plug(self):
        """Called under the lock when a new pty appears."""

    def unplug(self):
        with self.lock:
            if os.path.lexists(self.path):
                os.remove(self.path)
            for fd in (self.master, self.slave):
                if fd is not None:
                    try:
                        os.close(fd)
                    except OSError:
                        pass
            self.master = self.slave = None

    def write(self, data):
        """Writes to the host, or drops the bytes while unplugged. False when closed."""
        with self.lock:
            master = self.master
        if master is None:
            return not self.stop.is_set()
        try:
            n = os.write(master, data)
        except BlockingIOError:
            n = 0
        except OSError:  # closed (unplugged) while writing
            return self.nonblocking and not self.stop.is_set()
        if n < len(data):
            with self.lock:
                self.dropped_bytes += len(data) - n
        return True

    def read(self, timeout_s):
        """Bytes the host sent (b"" when none within timeout_s or while unplugged)."""
        with self.lock:
            master = self.master
        if master is None:
            time.sleep(timeout_s)
            return b""
        try:
            ready, _, _ = select.select([master], [], [], timeout_s)
            if not ready:
                return b""
            with self.lock:
                if self.master != master:
                    return b""
                return os.read(master, 4096)
        except (OSError, ValueError):  # closed under us by unplug()
            return b""

    def close(self):
        # Stops the subclass's sending thread (self.thread, when it has one) first.
        self.stop.set()
        thread = getattr(self, "thread", None)
        if thread is not None:
            thread.join(2.0)
        self.unplug()


class FakeBoard(PtyDevice):
    GGA = "$GPGGA,120000.00,5003.68400,N,01956.19600,E,1,08,0.9,220.0,M,40.0,M,,*"

    def __init__(self, path, rate_hz=200.0, answer_commands=False):
        self.rate_hz = rate_hz
        self.send = {"imu": True, "mag": True, "baro": True, "gps": True}
        self.status = None  # e.g. "5555B0": sent once a second when set
        self.answer_commands = answer_commands
        self.streaming = not answer_commands  # answering: quiet until S1
        self.gather_left = 0
        self.single_left = 0
        self.commands = []  # (time, "S1"), ... as received (answer_commands)
        super().__init__(path, nonblocking=answer_commands)
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()
        if answer_commands:
            self.reader = threading.Thread(target=self.listen, daemon=True)
            self.reader.start()

    def on_plug(self):
        if self.answer_commands:
            self.streaming = False
            self.gather_left = self.single_left = 0

    def set(self, **kw):
        with self.lock:
            for k, v in kw.items():
                if k == "status":
                    self.status = v
                else:
                    self.send[k] = v

    def frame(self, code, payload):
        body = "PC" + code + payload
        return ("$" + body + "*" + checksum(body) + "\r\n").encode()

    def listen(self):
        pending = b""
        while not self.stop.is_set():
            pending += self.read(0.05)
            frames = re.findall(rb"\$CP([A-Z])([0-9]*)\*", pending)
            if b"\n" in pending:
                pending = pending.rsplit(b"\n", 1)[1]
            for code, arg in frames:
                command = code.decode() + arg.decode()
                with self.lock:
                    self.commands.append((time.time(), command))
                    if command == "S0":
                        self.streaming = False
                    elif command == "S1":
                        self.streaming = True
                    elif code == b"G" and arg:
                        self.gather_left = int(arg)
                    elif command == "R1":
                        self.single_left += 1

    def run(self):
        k = 0
        t0 = time.monotonic()
        while not self.stop.is_set():
            k += 1
            due = t0 + k / self.rate_hz
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            with self.lock:
                send, status = dict(self.send), self.status
                sample = self.streaming or self.gather_left > 0 or self.single_left > 0
                if not self.streaming and self.gather_left > 0:
                    self.gather_left -= 1
                elif not self.streaming and self.single_left > 0:
                    self.single_left -= 1
            if not sample:
                continue
            fields = "ts:%d,n:%d," % (int((due - t0) * 1e6) & 0xFFFFFFFF, k & 0xFFFF)
            if send["imu"]:
                fields += "ax:2,ay:-3,az:256,gx:1,gy:-2,gz:0,"
            if send["mag"] and k % 4 == 0:
                fields += "mx:200,my:-40,mz:-420,"
            if send["baro"] and k % 10 == 0:
                fields += "p:98725,t:215,"
            if status and k % int(self.rate_hz) == 0:
                fields += "st:%s," % status
            out = self.frame("D", fields)
            if send["gps"] and k % int(self.rate_hz) == 1:
                gga = self.GGA[1:-1]
                out += self.frame("G", "$" + gga + "*" + checksum(gga))
            if not self.write(out):
                return

class PtyNmea(PtyDevice):
    """A GPS receiver: GGA + RMC at rate_hz, standing still at the board's GGA position."""

    def __init__(self, path, rate_hz=5.0):
        self.rate_hz = rate_hz
        super().__init__(path, nonblocking=True)
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def sentence(self, body):
        return ("$" + body + "*" + checksum(body) + "\r\n").encode()

    def run(self):
        k = 0
        t0 = time.monotonic()
        while not self.stop.is_set():
            k += 1
            delay = t0 + k / self.rate_hz - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            t = time.gmtime()
            hms = "%02d%02d%02d.%02d" % (t.tm_hour, t.tm_min, t.tm_sec, (k % int(self.rate_hz)) * 100 // int(self.rate_hz))
            dmy = "%02d%02d%02d" % (t.tm_mday, t.tm_mon, t.tm_year % 100)
            out = self.sentence("GPGGA,%s,5003.68400,N,01956.19600,E,1,08,0.9,220.0,M,40.0,M,," % hms)
            out += self.sentence("GPRMC,%s,A,5003.68400,N,01956.19600,E,0.0,0.0,%s,,,A" % (hms, dmy))
            if not self.write(out):
                return
