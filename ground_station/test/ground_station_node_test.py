#!/usr/bin/python3
"""rostest: the ground station node on the stack on the virtual board.

- HTTP: the index and a file of www_root are served with their types; a missing file,
  `..` (plain and percent-encoded) and a WebSocket on another path give 404;
- the WebSocket origin check: a foreign Origin gets 403;
- hello, then state frames at the default 10 Hz and at a chosen 50 Hz, carrying the
  virtual board's values: the orientation close to virtual_board/truth, the GPS fields
  filled and the position close to virtual_board/truth_fix, altitude, track, driver;
- a client message over 4 kB: an error message, then the close (1009);
- a command is refused while ~allow_commands is false, and reaches the board when true
  (R1 sent; S0 makes the board log an L frame, which comes back on the console as
  source "board"; S1 restarts the stream);
- every response (200, 404, 400, 403, 426, the WebSocket upgrade) carries the CSP,
  X-Frame-Options and nosniff headers;
- record refused by default; on the node that allows it: record on, record off (a closed
  bag with the raw topics), and a recording that reaches record_max_duration_s stops
  itself and says why.
"""
import glob
import http.client
import json
import math
import os
import shutil
import socket
import threading
import time
import unittest

import rosbag
import rospy
import rostest
import websocket
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, NavSatFix


def quat_angle_deg(a, b):
    """angle of the rotation between two unit quaternions (w, x, y, z)"""
    d = abs(sum(x * y for x, y in zip(a, b)))
    return math.degrees(2.0 * math.acos(min(1.0, d)))


class Truth:
    def __init__(self):
        self.lock = threading.Lock()
        self.odom = None
        self.fix = None
        self.imu = None
        rospy.Subscriber("imu/data", Imu, self.on_imu, queue_size=10)
        rospy.Subscriber("virtual_board/truth", Odometry, self.on_odom, queue_size=10)
        rospy.Subscriber("virtual_board/truth_fix", NavSatFix, self.on_fix, queue_size=10)

    def on_odom(self, m):
        q = m.pose.pose.orientation
        with self.lock:
            self.odom = (q.w, q.x, q.y, q.z)

    def on_imu(self, m):
        q = m.orientation
        with self.lock:
            self.imu = (q.w, q.x, q.y, q.z)

    def on_fix(self, m):
        with self.lock:
            self.fix = m


class GroundStationNode(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("ground_station_node_test")
        cls.port = rospy.get_param("~port")
        cls.cmd_port = rospy.get_param("~cmd_port")
        cls.record_dir = rospy.get_param("~record_dir")
        shutil.rmtree(cls.record_dir, ignore_errors=True)
        cls.truth = Truth()
        # the stack is up when the state carries an orientation and a GPS position
        deadline = time.time() + 90
        cls.state = None
        while time.time() < deadline:
            try:
                s = json.loads(cls.get("/api/state")[2])
                if s["orientation"]["q"] and s["gps"]["lat_deg"] is not None and s["altitude"]["fused_m"] is not None:
                    cls.state = s
                    break
            except (OSError, ValueError):
                pass
            time.sleep(0.5)
        # the filters align on the ground, then the take-off run accelerates: compare with
        # the truth once the aircraft climbs (the flight's first 15 s are ground)
        time.sleep(30)

    @classmethod
    def get(cls, target, port=None, headers=None, full=False):
        c = http.client.HTTPConnection("127.0.0.1", port or cls.port, timeout=5)
        c.putrequest("GET", target, skip_accept_encoding=True)  # target sent verbatim (no normalisation)
        for k, v in (headers or {}).items():
            c.putheader(k, v)
        c.endheaders()
        r = c.getresponse()
        body = r.read()
        c.close()
        if full:
            return r.status, {k.lower(): v for k, v in r.getheaders()}
        return r.status, r.getheader("Content-Type"), body.decode("utf-8", "replace")

    def raw_response(self, request):
        """Status line and headers of the answer to raw request bytes."""
        with socket.create_connection(("127.0.0.1", self.port), timeout=10) as s:
            s.sendall(request)
            data = b""
            while b"\r\n\r\n" not in data:
                chunk = s.recv(4096)
                if not chunk:
                    break
                data += chunk
        head = data.split(b"\r\n\r\n")[0].decode("latin-1").split("\r\n")
        return int(head[0].split()[1]), {l.split(":", 1)[0].strip().lower(): l.split(":", 1)[1].strip()
                                          for l in head[1:] if ":" in l}

    CSP = ("default-src 'self'; connect-src 'self'; frame-ancestors 'none'; object-src 'none'; "
           "base-uri 'none'")

    def assertSecurityHeaders(self, headers, what):
        self.assertEqual(headers.get("content-security-policy"), self.CSP, what)
        self.assertEqual(headers.get("x-frame-options"), "DENY", what)
        self.assertEqual(headers.get("x-content-type-options"), "nosniff", what)

    def connect(self, port=None, origin=None):
        port = port or self.port
        ws = websocket.create_connection("ws://127.0.0.1:%d/ws" % port, timeout=10,
                                         origin=origin or "http://127.0.0.1:%d" % port)
        hello = json.loads(ws.recv())
        self.assertEqual(hello["type"], "hello")
        self.assertEqual(hello["version"], 1)
        self.assertEqual(hello["rate_hz"], 10)
        return ws, hello

    def read_until(self, ws, kind, timeout_s=10.0, pred=lambda m: True):
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            m = json.loads(ws.recv())
            if m["type"] == kind and pred(m):
                return m
        self.fail("no %s message within %.0f s" % (kind, timeout_s))

    def test_1_http(self):
        self.assertIsNotNone(self.state, "the state never carried orientation, GPS and altitude")
        status, ctype, body = self.get("/")
        self.assertEqual(status, 200)
        self.assertEqual(ctype, "text/html; charset=utf-8")
        self.assertIn("ground_station rostest fixture", body)
        status, ctype, body = self.get("/sub/style.css?v=1")
        self.assertEqual((status, ctype), (200, "text/css; charset=utf-8"))
        for bad in ["/missing.html", "/../secret_outside.txt", "/sub/../../secret_outside.txt",
                    "/%2e%2e/secret_outside.txt", "/..%2fsecret_outside.txt", "/sub/", "/sub"]:
            status, _, body = self.get(bad)
            self.assertEqual(status, 404, bad)
            self.assertNotIn("must never be served", body)
        status, ctype, body = self.get("/api/state")
        self.assertEqual((status, ctype), (200, "application/json; charset=utf-8"))
        self.assertEqual(json.loads(body)["type"], "state")

    def test_1b_security_headers_on_every_response(self):
        p = self.port
        host = "127.0.0.1:%d" % p
        cases = [
            ("200 page", b"GET / HTTP/1.1\r\nHost: %s\r\n\r\n" % host.encode(), 200),
            ("200 state", b"GET /api/state HTTP/1.1\r\nHost: %s\r\n\r\n" % host.encode(), 200),
            ("404", b"GET /missing.html HTTP/1.1\r\nHost: %s\r\n\r\n" % host.encode(), 404),
            ("400", b"GET / HTTP/1.1\r\nHost: %s\r\nBad Header\r\n\r\n" % host.encode(), 400),
            ("403 host", b"GET / HTTP/1.1\r\nHost: evil.example:%d\r\n\r\n" % p, 403),
            ("403 origin", b"GET /ws HTTP/1.1\r\nHost: %s\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
             b"Origin: http://evil.example\r\n\r\n" % host.encode(), 403),
            ("426", b"GET /ws HTTP/1.1\r\nHost: %s\r\n\r\n" % host.encode(), 426),
            ("101 upgrade", b"GET /ws HTTP/1.1\r\nHost: %s\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n" % host.encode(), 101),
            ("400 upgrade", b"GET /ws HTTP/1.1\r\nHost: %s\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             b"Sec-WebSocket-Version: 13\r\n\r\n" % host.encode(), 400),
        ]
        for what, request, status in cases:
            got, headers = self.raw_response(request)
            self.assertEqual(got, status, what)
            self.assertSecurityHeaders(headers, what)

    def test_2_origin_refused(self):
        for origin in ["http://evil.example", "http://localhost:%d" % (self.port + 1), "null"]:
            with self.assertRaises(websocket.WebSocketBadStatusException) as cm:
                websocket.create_connection("ws://127.0.0.1:%d/ws" % self.port, timeout=5, origin=origin)
            self.assertEqual(cm.exception.status_code, 403, origin)
        ws, _ = self.connect(origin="http://localhost:%d" % self.port)
        ws.close()

    def test_3_state_rate_and_values(self):
        ws, hello = self.connect()
        self.assertFalse(hello["allow_commands"])
        for hz, seconds in [(10, 3.0), (50, 3.0)]:
            ws.send(json.dumps({"type": "rate", "hz": hz}))
            self.read_until(ws, "state")
            self.read_until(ws, "state")  # the first frame at the new rate starts the count
            n, t0 = 0, time.time()
            while time.time() - t0 < seconds:
                if json.loads(ws.recv())["type"] == "state":
                    n += 1
            rate = n / (time.time() - t0)
            rospy.loginfo("state frames at %d Hz requested: %.1f Hz received", hz, rate)
            self.assertGreater(rate, 0.7 * hz)
            self.assertLess(rate, 1.1 * hz + 1)

        # the state relays imu/data (the AHRS) faithfully, and its tilt is the truth's
        relay, total, tilt = [], [], []
        for _ in range(30):
            s = self.read_until(ws, "state")
            with self.truth.lock:
                truth_q, imu_q = self.truth.odom, self.truth.imu
            self.assertIsNotNone(truth_q, "no virtual_board/truth")
            self.assertIsNotNone(imu_q, "no imu/data")
            q = s["orientation"]["q"]
            self.assertAlmostEqual(sum(x * x for x in q), 1.0, places=3)
            relay.append(quat_angle_deg(q, imu_q))
            total.append(quat_angle_deg(q, truth_q))
            # tilt: the angle between the body z axes (independent of yaw)
            def z_axis(w, x, y, z):
                return (2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y))
            a, b = z_axis(*q), z_axis(*truth_q)
            tilt.append(math.degrees(math.acos(max(-1.0, min(1.0, sum(u * v for u, v in zip(a, b)))))))
        for v in (relay, total, tilt):
            v.sort()
        rospy.loginfo("orientation: state vs imu/data median %.2f max %.2f deg; vs truth median %.2f deg, "
                      "tilt vs truth median %.2f max %.2f deg", relay[15], relay[-1], total[15], tilt[15], tilt[-1])
        self.assertLess(relay[15], 2.0)
        self.assertLess(relay[-1], 10.0)
        self.assertLess(total[15], 8.0)  # yaw included: the AHRS has converged by now
        self.assertLess(tilt[15], 6.0)
        self.assertLess(tilt[-1], 15.0)
        rpy = s["orientation"]["rpy_deg"]
        self.assertTrue(all(-180.0 <= a <= 180.0 for a in rpy))
        raw = s["raw_angles"]["rpy_deg"]
        self.assertEqual(len(raw), 3)
        self.assertTrue(all(a is not None and -180.0 <= a <= 180.0 for a in raw), raw)

        imu = s["imu"]
        self.assertGreater(math.sqrt(sum(a * a for a in imu["accel_mps2"])), 5.0)
        self.assertEqual(len(imu["gyro_rads"]), 3)
        b = math.sqrt(sum(m * m for m in imu["mag_t"]))
        self.assertGreater(b, 30e-6)  # the virtual board's field is 50 uT
        self.assertLess(b, 70e-6)

        g = s["gps"]
        for k in ["time_utc", "lat_deg", "lon_deg", "alt_msl_m", "sats", "hdop", "vdop", "fix_quality",
                  "fix_mode", "speed_mps", "course_deg", "status"]:
            self.assertIsNotNone(g[k], k)
        self.assertRegex(g["time_utc"], r"^\d\d:\d\d:\d\d\.\d\d$")
        with self.truth.lock:
            fix = self.truth.fix
        self.assertIsNotNone(fix)
        north_m = (g["lat_deg"] - fix.latitude) * 111200.0
        east_m = (g["lon_deg"] - fix.longitude) * 111200.0 * math.cos(math.radians(fix.latitude))
        # GPS noise a few metres; the aircraft moves up to 20 m/s between the fixes (1 Hz)
        self.assertLess(math.hypot(north_m, east_m), 60.0)
        self.assertGreaterEqual(g["sats"], 4)
        self.assertIn(g["fix_mode"], [1, 2, 3])
        self.assertIn(g["status"], ["fix", "sbas_fix", "gbas_fix", "no_fix"])
        self.assertEqual(len(s["track"]["gps_enu_m"]), 3)
        self.assertEqual(len(s["track"]["fused_enu_m"]), 3)
        alt = s["altitude"]
        for k in ["baro_m", "gps_m", "fused_m"]:
            self.assertIsNotNone(alt[k], k)
        self.assertLess(abs(alt["fused_m"] - alt["gps_m"]), 25.0)
        d = s["driver"]
        self.assertIn(d["level"], [0, 1, 2, 3])
        self.assertGreater(d["counters"]["frames decoded"], 1000)
        self.assertIn("connection", d["message"])
        self.assertFalse(s["recording"]["on"])
        ws.close()

    def test_4_oversize_closes(self):
        ws, _ = self.connect()
        ws.send(json.dumps({"type": "rate", "hz": 1, "pad": "x" * 5000}))
        saw_error = False
        deadline = time.time() + 10
        while time.time() < deadline:
            opcode, data = ws.recv_data(control_frame=True)
            if opcode == websocket.ABNF.OPCODE_TEXT:
                m = json.loads(data)
                if m["type"] == "error":
                    saw_error = True
                    self.assertIn("too large", m["message"])
            elif opcode == websocket.ABNF.OPCODE_CLOSE:
                self.assertTrue(saw_error, "closed without an error message first")
                self.assertEqual(int.from_bytes(data[:2], "big"), 1009)
                break
        else:
            self.fail("the connection was not closed")
        # the server goes on serving others
        ws2, _ = self.connect()
        self.read_until(ws2, "state")
        ws2.close()

    def test_5_command_refused_when_not_allowed(self):
        ws, hello = self.connect()
        self.assertFalse(hello["allow_commands"])
        ws.send(json.dumps({"type": "command", "frame": "R1"}))
        r = self.read_until(ws, "command_result")
        self.assertEqual(r["frame"], "R1")
        self.assertFalse(r["ok"])
        self.assertIn("allow_commands", r["message"])
        ws.close()

    def test_6_command_reaches_the_board(self):
        ws, hello = self.connect(port=self.cmd_port)
        self.assertTrue(hello["allow_commands"])
        # R1, R2: the driver's result and the board's answer, in either order; the frame
        # console's messages meanwhile.
        frames = []
        for request in ("R1", "R2"):
            ws.send(json.dumps({"type": "command", "frame": request}))
            result, answer = None, None
            deadline = time.time() + 10
            while time.time() < deadline and (result is None or answer is None):
                m = json.loads(ws.recv())
                if m["type"] == "command_result" and m["frame"] == request:
                    result = m
                elif m["type"] == "command_answer" and m["frame"] == request:
                    answer = m
                    with self.truth.lock:
                        truth_q = self.truth.odom
                elif m["type"] == "frame":
                    frames.append(m)
            self.assertIsNotNone(result, "no command_result for " + request)
            self.assertTrue(result["ok"], result)
            self.assertIn("$CP%s*" % request, result["message"])
            self.assertIsNotNone(answer, "no command_answer for " + request)
            self.assertTrue(answer["text"].startswith("$PCD"), answer)
            fields = dict(p.split(":", 1) for p in answer["text"][4:-1].split(",") if ":" in p)
            if request == "R1":
                self.assertIn("ax", fields)
            else:  # the virtual board answers R2 with its true orientation
                self.assertNotIn("ax", fields)
                q = [float(fields[k]) for k in ("q1", "q2", "q3", "q4")]
                rospy.loginfo("R2 answer %s vs truth %s: %.2f deg", q, truth_q, quat_angle_deg(q, truth_q))
                self.assertLess(quat_angle_deg(q, truth_q), 5.0)
        self.assertTrue(any(f["code"] == "D" and f["text"].startswith("$PCD") for f in frames), frames[:3])
        ws.send(json.dumps({"type": "command", "frame": "R9"}))  # the driver validates
        r = self.read_until(ws, "command_result", pred=lambda m: m["frame"] == "R9")
        self.assertFalse(r["ok"])
        # S0: the board stops streaming and says so in an L frame -> console, source board
        ws.send(json.dumps({"type": "command", "frame": "S0"}))
        try:
            # the L frame can come back before or after the driver's answer
            result, console = None, None
            deadline = time.time() + 10
            while time.time() < deadline and (result is None or console is None):
                m = json.loads(ws.recv())
                if m["type"] == "command_result" and m["frame"] == "S0":
                    result = m
                elif m["type"] == "console" and m["source"] == "board":
                    console = m
            self.assertIsNotNone(result, "no command_result for S0")
            self.assertTrue(result["ok"], result)
            self.assertIsNotNone(console, "no board console line after S0")
            rospy.loginfo("board console line after S0: %s", console["text"])
            self.assertIn(console["level"], ["info", "error"])
        finally:
            ws.send(json.dumps({"type": "command", "frame": "S1"}))
        self.assertTrue(self.read_until(ws, "command_result", pred=lambda m: m["frame"] == "S1")["ok"])
        # streaming again: the state's stamp moves on
        s0 = self.read_until(ws, "state")["stamp"]
        self.read_until(ws, "state", timeout_s=10, pred=lambda m: m["stamp"] > s0 + 0.5)
        ws.close()

    def test_7a_record_refused_by_default(self):
        bags = set(glob.glob(self.record_dir + "/*.bag*"))  # the other node records there too
        ws, _ = self.connect()
        ws.send(json.dumps({"type": "record", "on": True}))
        r = self.read_until(ws, "record_result")
        self.assertFalse(r["ok"], r)
        self.assertIn("allow_record:=true", r["message"])
        self.read_until(ws, "state", pred=lambda m: not m["recording"]["on"])
        self.assertEqual(set(glob.glob(self.record_dir + "/*.bag*")), bags)
        ws.close()

    def test_7_record(self):
        ws, _ = self.connect(port=self.cmd_port)
        ws.send(json.dumps({"type": "record", "on": True}))
        r = self.read_until(ws, "record_result")
        self.assertTrue(r["ok"], r)
        self.assertTrue(r["on"])
        path = r["file"]
        self.assertTrue(path.startswith(self.record_dir + "/"), path)
        s = self.read_until(ws, "state", pred=lambda m: m["recording"]["on"])
        self.assertEqual(s["recording"]["file"], path)
        ws.send(json.dumps({"type": "record", "on": True}))  # already recording: refused
        self.assertFalse(self.read_until(ws, "record_result")["ok"])
        time.sleep(4.0)
        ws.send(json.dumps({"type": "record", "on": False}))
        r = self.read_until(ws, "record_result", timeout_s=20)
        self.assertTrue(r["ok"], r)
        self.assertFalse(r["on"])
        self.assertEqual(r["file"], path)
        self.read_until(ws, "state", pred=lambda m: not m["recording"]["on"])
        self.assertTrue(os.path.exists(path), glob.glob(self.record_dir + "/*"))
        with rosbag.Bag(path) as bag:
            topics = bag.get_type_and_topic_info().topics
            self.assertIn("/imu/data_raw", topics)
            self.assertGreater(topics["/imu/data_raw"].message_count, 100)
            self.assertIn("/gps/nmea_sentence", topics)
        ws.close()

    def test_8_record_stops_itself_at_its_bound(self):
        ws, _ = self.connect(port=self.cmd_port)
        ws.send(json.dumps({"type": "record", "on": True}))
        r = self.read_until(ws, "record_result", timeout_s=20)
        self.assertTrue(r["ok"], r)
        path = r["file"]
        started = time.time()
        # record_max_duration_s is 8 on that node: the node stops the bag and says why
        r = self.read_until(ws, "record_result", timeout_s=40)
        self.assertFalse(r["on"], r)
        self.assertFalse(r["ok"], r)
        self.assertIn("record_max_duration_s", r["message"])
        self.assertEqual(r["file"], path)
        self.assertGreater(time.time() - started, 6.0)
        self.read_until(ws, "state", pred=lambda m: not m["recording"]["on"])
        self.assertTrue(os.path.exists(path), glob.glob(self.record_dir + "/*"))
        ws.close()


if __name__ == "__main__":
    rostest.rosrun("ground_station", "ground_station_node", GroundStationNode)
