"""A scripted board on a pseudo-terminal, for the driver's fault tests: D frames at a
fixed rate with the fields a test asks for, G frames once a second, an optional status
field. The device path is a symlink to the pty's slave side, as a udev rule would make."""
import os
import threading
import time


def checksum(body):
    x = 0
    for c in body.encode():
        x ^= c
    return "%02X" % x


class FakeBoard:
    GGA = "$GPGGA,120000.00,5003.68400,N,01956.19600,E,1,08,0.9,220.0,M,40.0,M,,*"

    def __init__(self, path, rate_hz=200.0):
        self.path = path
        self.rate_hz = rate_hz
        self.send = {"imu": True, "mag": True, "baro": True, "gps": True}
        self.status = None  # e.g. "5555B0": sent once a second when set
        self.lock = threading.Lock()
        self.master, slave = os.openpty()
        self.slave_name = os.ttyname(slave)
        self.slave = slave  # kept open so the pty never hangs up
        if os.path.lexists(path):
            os.remove(path)
        os.symlink(self.slave_name, path)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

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
            try:
                os.write(self.master, out)
            except OSError:
                return

    def close(self):
        self.stop.set()
        self.thread.join(2.0)
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass
        if os.path.lexists(self.path):
            os.remove(self.path)
