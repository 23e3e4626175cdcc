#!/usr/bin/python3
"""Headline figures of bench_output/*.json (Google Benchmark), median of the repetitions,
CPU time, against the goals of issue 11. usage: bench_summary.py BENCH_OUTPUT_DIR"""
import json
import os
import sys


def load(out_dir):
    rows = {}
    for f in sorted(os.listdir(out_dir)):
        if not f.endswith(".json") or f == "nodes.json":
            continue
        with open(os.path.join(out_dir, f)) as fh:
            doc = json.load(fh)
        if "benchmarks" not in doc:  # not Google Benchmark output (e.g. node figures)
            continue
        if True:
            for b in doc["benchmarks"]:
                if b.get("aggregate_name", "median") == "median":
                    rows[b.get("run_name", b["name"])] = b
    return rows


def ns(b):
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
    return b["cpu_time"] * scale


def main():
    rows = load(sys.argv[1] if len(sys.argv) > 1 else "bench_output")
    # (label, benchmark, value function, unit, goal text, pass function)
    table = [
        ("Mahony 9D update, double", "9D/Mahony/double", ns, "ns", "<= 40", lambda v: v <= 40),
        ("default (decoupled) 9D update, double", "9D/Decoupled/double", ns, "ns", "<= 100", lambda v: v <= 100),
        ("Mahony 9D update, float", "9D/Mahony/float", ns, "ns", "", None),
        ("default (decoupled) 9D, float", "9D/Decoupled/float", ns, "ns", "", None),
        ("Madgwick 9D update, double", "9D/Madgwick/double", ns, "ns", "", None),
        ("complementary 9D update, double", "9D/Complementary/double", ns, "ns", "", None),
        ("Kalman angle 9D update, double", "9D/KalmanAngle/double", ns, "ns", "", None),
        ("frame decoding", "BM_Decode", lambda b: b["items_per_second"] / 1e6, "M frames/s", ">= 2", lambda v: v >= 2),
        ("frame decoding", "BM_Decode", lambda b: b["bytes_per_second"] / 1e6, "MB/s", "", None),
        ("decode + parse", "BM_DecodeAndParse", lambda b: b["items_per_second"] / 1e6, "M frames/s", "", None),
        ("NMEA parsing", "BM_ParseSentences", lambda b: b["items_per_second"] / 1e6, "M sentences/s", ">= 1", lambda v: v >= 1),
        ("NMEA parse + assemble", "BM_ParseAndAssemble", lambda b: b["items_per_second"] / 1e6, "M sentences/s", "", None),
        ("altitude blend baro update, double", "BM_BaroUpdate<double>/kalman:0", ns, "ns", "", None),
        ("altitude blend IMU predict, double", "BM_ImuPredict<double>", ns, "ns", "", None),
        ("navigation predict (19 states)", "BM_Predict", ns, "ns", "", None),
        ("navigation GPS position update", "BM_UpdateGpsPosition", ns, "ns", "", None),
        ("navigation baro update", "BM_UpdateBaro", ns, "ns", "", None),
        ("navigation mag yaw update", "BM_UpdateMagYaw", ns, "ns", "", None),
        ("Navigator, simulated flight", "BM_NavigatorFlight", lambda b: b["items_per_second"] / 400.0, "x real time", ">= 1000", lambda v: v >= 1000),
    ]
    print("%-40s %12s %-14s %-8s %s" % ("figure (median of 3, CPU time)", "value", "unit", "goal", ""))
    for label, name, fn, unit, goal, ok in table:
        b = rows.get(name)
        if b is None:
            print("%-40s %12s" % (label, "missing"))
            continue
        v = fn(b)
        verdict = "" if ok is None else ("met" if ok(v) else "MISSED")
        print("%-40s %12.3f %-14s %-8s %s" % (label, v, unit, goal, verdict))
    print("(machine shared by several engineers while measured: figures are pessimistic)")


if __name__ == "__main__":
    main()
