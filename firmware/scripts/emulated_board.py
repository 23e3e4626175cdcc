#!/usr/bin/python3
"""The emulated board: QEMU netduinoplus2 running the firmware image, its USART1 (the
protocol) on a pseudo-terminal at a fixed path, its USART2 (the I2C emulation link) on
a unix socket for sensor_server. QEMU is started again when it exits (--respawn), the
pseudo-terminal stays, as a board reset behind a USB-serial adapter would look.

usage: emulated_board.py --link PATH --sensor-socket PATH [--image ELF] [--pidfile F]
                         [--icount] [--no-respawn] [--capture FILE] [--seconds S]
ROS launch arguments (name:=value, __name...) are ignored.
"""
import argparse
import glob
import os
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
import tty

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def find_image(name='emulated.elf'):
    """The image from `make build` (devel space) or `make firmware` (build/firmware)."""
    candidates = []
    for prefix in os.environ.get('CMAKE_PREFIX_PATH', '').split(':'):
        if prefix:
            candidates.append(os.path.join(prefix, 'share', 'imu_board_firmware', 'image', name))
    candidates.append(os.path.join(ROOT, 'build', 'firmware', name))
    for c in candidates:
        if os.path.isfile(c):
            return c
    return None


def log(msg):
    sys.stderr.write('emulated_board: %s\n' % msg)
    sys.stderr.flush()


class Board:
    def __init__(self, args):
        self.args = args
        self.tmp = tempfile.mkdtemp(prefix='emulated_board_')
        self.usart1 = os.path.join(self.tmp, 'usart1.sock')
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        tty.setraw(self.master)
        # Non-blocking: with nobody reading the terminal its buffer fills, and the bytes
        # are lost as on a serial line without a listener, instead of stalling QEMU.
        os.set_blocking(self.master, False)
        if os.path.lexists(args.link):
            os.unlink(args.link)
        os.symlink(os.ttyname(self.slave), args.link)
        log('USART1 on %s (%s)' % (args.link, os.ttyname(self.slave)))
        self.qemu = None
        self.sock = None
        self.capture = open(args.capture, 'wb') if args.capture else None
        self.stop = False
        self.lost = 0

    def start_qemu(self):
        for p in (self.usart1, self.args.sensor_socket):
            if os.path.exists(p):
                os.unlink(p)
        cmd = ['qemu-system-arm', '-M', 'netduinoplus2', '-nographic', '-monitor', 'none',
               '-chardev', 'socket,id=u1,path=%s,server=on,wait=on' % self.usart1,
               '-chardev', 'socket,id=u2,path=%s,server=on,wait=on' % self.args.sensor_socket,
               '-serial', 'chardev:u1', '-serial', 'chardev:u2', '-kernel', self.args.image]
        if self.args.icount:
            cmd[1:1] = ['-icount', 'shift=0']
        self.qemu = subprocess.Popen(cmd, stdin=subprocess.DEVNULL)
        if self.args.pidfile:
            with open(self.args.pidfile + '.tmp', 'w') as f:
                f.write('%d\n' % self.qemu.pid)
            os.replace(self.args.pidfile + '.tmp', self.args.pidfile)
        # Connect to USART1 once QEMU listens (it waits for us, then for sensor_server).
        deadline = time.time() + 20
        while time.time() < deadline and self.qemu.poll() is None:
            try:
                s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                s.connect(self.usart1)
                self.sock = s
                log('QEMU %d started (%s)' % (self.qemu.pid, os.path.basename(self.args.image)))
                return True
            except OSError:
                time.sleep(0.05)
        log('QEMU did not come up')
        return False

    def relay(self, until):
        # Bytes both ways until QEMU's socket closes or the time is up.
        while not self.stop and time.time() < until:
            r, _, _ = select.select([self.master, self.sock], [], [], 0.2)
            if self.sock in r:
                data = self.sock.recv(65536)
                if not data:
                    return
                if self.capture:
                    self.capture.write(data)
                try:
                    os.write(self.master, data)
                except (BlockingIOError, OSError):
                    self.lost += len(data)
            if self.master in r:
                try:
                    data = os.read(self.master, 4096)
                except (BlockingIOError, OSError):
                    data = b''
                if data:
                    self.sock.sendall(data)

    def run(self):
        until = time.time() + self.args.seconds if self.args.seconds else float('inf')
        while not self.stop and time.time() < until:
            if self.start_qemu():
                self.relay(until)
            if self.sock:
                self.sock.close()
                self.sock = None
            if self.qemu and self.qemu.poll() is None:
                if time.time() < until and not self.stop:
                    continue  # the socket closed under a live QEMU: wait for it to exit
            self.shutdown_qemu()
            if not self.args.respawn:
                break
            log('QEMU exited; starting it again')
            time.sleep(0.2)
        self.shutdown_qemu()
        if self.capture:
            self.capture.close()

    def shutdown_qemu(self):
        if self.qemu and self.qemu.poll() is None:
            self.qemu.terminate()
            try:
                self.qemu.wait(5)
            except subprocess.TimeoutExpired:
                self.qemu.kill()
                self.qemu.wait()

    def close(self):
        self.shutdown_qemu()
        if os.path.islink(self.args.link):
            os.unlink(self.args.link)


def main():
    argv = [a for a in sys.argv[1:] if ':=' not in a]
    p = argparse.ArgumentParser()
    p.add_argument('--link', required=True)
    p.add_argument('--sensor-socket', required=True)
    p.add_argument('--image')
    p.add_argument('--pidfile')
    p.add_argument('--capture')
    p.add_argument('--seconds', type=float, default=0)
    p.add_argument('--icount', action='store_true')
    p.add_argument('--no-respawn', dest='respawn', action='store_false')
    args = p.parse_args(argv)
    args.image = args.image or find_image()
    if not args.image or not os.path.isfile(args.image):
        log('no firmware image (make firmware, or make build with arm-none-eabi-g++)')
        return 1
    board = Board(args)

    def on_signal(*_):
        board.stop = True
    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    try:
        board.run()
    finally:
        board.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())
