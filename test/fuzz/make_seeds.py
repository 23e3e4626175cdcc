#!/usr/bin/python3
"""Seed corpora of the fuzz targets from real captures (scripts/fuzz.sh runs this).

make_seeds.py OUT_DIR DATA_DIR REPO_DIR [CAPTURE_FILE ...]

OUT_DIR/<target>/ receives inputs no longer than the target's -max_len:
  fuzz_nmea_parser        the NMEA logs of DATA_DIR/nmea (gpsd's receiver logs, the
                          nmea_navsat_driver log), cut at line ends into 1 KB pieces
                          (and one 4 KB piece per log)
  fuzz_frame_decoder      the virtual board's frame captures (CAPTURE_FILE...), cut at
                          line ends, the real NMEA logs wrapped in G frames as the
                          board forwards them, and the commands of board-protocol.md
  fuzz_calibration_loader config/*.yaml of the repository, YAML files of DATA_DIR and
                          calibration YAML the virtual board printed (*.yaml among
                          the CAPTURE_FILEs)
  fuzz_ulog_reader        prefixes of DATA_DIR/flight/*.ulg (a cut log is a valid one)
  fuzz_csv_table          the magnetometer CSVs of DATA_DIR, 1 KB pieces cut at line
                          ends, after the byte that picks min_columns
  fuzz_stamp_mapper       400 Hz sample sequences: steady, jittered, a wrap, a board
                          reset, the host clock stepped back, at host time 0 and 1.7e9 s
  fuzz_ground_station_request  the page's requests (files of ground_station/www, the
                          protocol's client messages, Host/Origin values, token forms)
  fuzz_json_writer        writer programs: bytes of the protocol's messages and the
                          page's files (every byte is a call)
Seeds are rewritten on every run (the fuzzer's own corpus lives elsewhere).
"""
import hashlib
import os
import struct
import sys

MAX_LEN = {"fuzz_nmea_parser": 4096, "fuzz_frame_decoder": 4096,
           "fuzz_calibration_loader": 16384, "fuzz_ulog_reader": 65536,
           "fuzz_csv_table": 4096, "fuzz_stamp_mapper": 4096,
           "fuzz_ground_station_request": 4096, "fuzz_json_writer": 4096}


def write(out_dir, target, data):
    data = data[:MAX_LEN[target]]
    if not data:
        return
    name = hashlib.sha1(data).hexdigest()[:16]
    with open(os.path.join(out_dir, target, name), "wb") as f:
        f.write(data)


def pieces(data, limit, max_pieces):
    """Cuts data at line ends into pieces of at most `limit` bytes."""
    out, start = [], 0
    while start < len(data) and len(out) < max_pieces:
        end = min(start + limit, len(data))
        if end < len(data):
            cut = data.rfind(b"\n", start, end)
            if cut > start:
                end = cut + 1
        out.append(data[start:end])
        start = end
    return out


def frame(dst, src, code, payload, checksum=True, crlf=True):
    body = dst + src + code + payload
    text = b"$" + body + b"*"
    if checksum:
        x = 0
        for c in body:
            x ^= c
        text += b"%02X" % x
    return text + (b"\r\n" if crlf else b"")


def stamp_sequences():
    """Samples of fuzz_stamp_mapper: {uint16 step, int16 delay ms, uint16 raw ts high}."""
    def sample(step, delay_ms=0, hi=0):
        return struct.pack("<HhH", step, delay_ms, hi)
    steady = b"".join(sample(2500) for _ in range(600))          # 400 Hz, 1 us units
    jitter = b"".join(sample(25, (k * 7) % 5) for k in range(600))  # 100 us units
    # a raw ts 131 ms before 2^32, then steady samples across the wrap
    wrap = sample(0x8000, 0, 0xFFFE) + b"".join(sample(2500) for _ in range(400))
    reset = b"".join(sample(2500) for _ in range(200)) + sample(0x8000 | 100, 0, 0) + \
        b"".join(sample(2500) for _ in range(200))
    step_back = b"".join(sample(2500) for _ in range(200)) + sample(2500, -3000) + \
        b"".join(sample(2500) for _ in range(200))
    out = []
    for mode in (0x00, 0x80):  # host time 0, host time 1.7e9 s
        for seq in (steady, jitter, wrap, reset, step_back):
            out.append(bytes([mode]) + seq)
    out.append(bytes([0x82]) + step_back)  # 10 ms units
    return out


def files_under(path, suffixes):
    for root, _dirs, names in os.walk(path):
        for n in sorted(names):
            if n.endswith(suffixes):
                yield os.path.join(root, n)


def main():
    out_dir, data_dir, repo = sys.argv[1:4]
    captures = sys.argv[4:]
    for t in MAX_LEN:
        os.makedirs(os.path.join(out_dir, t), exist_ok=True)
        for old in os.listdir(os.path.join(out_dir, t)):
            os.remove(os.path.join(out_dir, t, old))

    nmea_logs = list(files_under(os.path.join(data_dir, "nmea"), (".log",)))
    for path in nmea_logs:
        data = open(path, "rb").read()
        # Mostly 1 KB pieces (short inputs run faster, the fuzzer grows them up to
        # -max_len), one whole 4 KB piece per log.
        for p in pieces(data, 1024, 24) + pieces(data, 4096, 1):
            write(out_dir, "fuzz_nmea_parser", p)
        # The same sentences as G frames (with and without frame checksum / CR LF).
        lines = [l.rstrip(b"\r\n") for l in data.splitlines() if l.startswith(b"$")]
        for variant, (ck, crlf) in enumerate([(True, True), (False, True), (True, False)]):
            chunk = lines[variant * 40:(variant + 1) * 40]
            wrapped = b"".join(frame(b"P", b"C", b"G", l, ck, crlf) for l in chunk
                               if len(l) <= 240)
            for p in pieces(wrapped, 4096, 2):
                write(out_dir, "fuzz_frame_decoder", p)

    for path in captures:
        data = open(path, "rb").read()
        if path.endswith(".yaml"):
            write(out_dir, "fuzz_calibration_loader", data)
            continue
        for p in pieces(data, 1024, 12) + pieces(data, 4096, 1):
            write(out_dir, "fuzz_frame_decoder", p)
    # Host -> board commands, in every form the ~send_frame parser accepts.
    for cmd in [frame(b"C", b"P", b"R", b"1"), frame(b"C", b"P", b"G", b"600"),
                frame(b"C", b"P", b"S", b"0", checksum=False), b"R2", b"G100000", b"S1",
                frame(b"P", b"C", b"E", b"unknown code X"), frame(b"P", b"C", b"L", b"hello")]:
        write(out_dir, "fuzz_frame_decoder", cmd)

    yamls = list(files_under(os.path.join(repo, "config"), (".yaml",)))
    yamls += list(files_under(data_dir, (".yaml",)))
    for path in yamls:
        write(out_dir, "fuzz_calibration_loader", open(path, "rb").read())

    for path in files_under(os.path.join(data_dir, "flight"), (".ulg",)):
        data = open(path, "rb").read()
        for n in (4096, 16384, 65536):
            write(out_dir, "fuzz_ulog_reader", data[:n])

    for path in files_under(os.path.join(data_dir, "magnetometer"), (".csv",)):
        data = open(path, "rb").read()
        for columns, p in enumerate(pieces(data, 1024, 4)):
            write(out_dir, "fuzz_csv_table", bytes([columns + 2]) + p)

    for seed in stamp_sequences():
        write(out_dir, "fuzz_stamp_mapper", seed)

    requests = [b"/", b"/index.html", b"/app.js?x=1", b"/sub/page.css", b"/%2e%2e/secret.txt",
                b"/leak.txt", b"/up/secret.txt", b"/sub/", b"//index.html", b"/a%00b",
                b"/?token=0123456789abcdef0123456789abcdef",
                b"/ws?token=abc%20def\x00Bearer abc\x00http://127.0.0.1:8080",
                b"/\x00127.0.0.1:8080\x00", b"/\x00LOCALHOST:8080/\x00http://192.168.1.5:8080, *",
                b'{"type":"rate","hz":50}', b'{"type":"command","frame":"R1"}',
                b'{"type":"record","on":true}', b'{"type":"rate","hz":1e400}',
                b'{"type":"command","frame":"\\u0000"}']
    www = os.path.join(repo, "ground_station", "www")
    for path in files_under(www, (".html", ".js", ".css")):
        if "node_modules" in path or "vendor" in path:
            continue
        rel = os.path.relpath(path, www).encode()
        requests.append(b"/" + rel)
        for p in pieces(open(path, "rb").read(), 1024, 3):
            write(out_dir, "fuzz_json_writer", p)
    for r in requests:
        write(out_dir, "fuzz_ground_station_request", r)
        write(out_dir, "fuzz_json_writer", r)

    for t in MAX_LEN:
        n = len(os.listdir(os.path.join(out_dir, t)))
        print("seeds: %-24s %4d files" % (t, n))
        if n == 0:
            print("warning: no seeds for %s (is %s there?); fuzzing from scratch"
                  % (t, data_dir))


if __name__ == "__main__":
    main()
