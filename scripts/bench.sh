#!/bin/bash
# make bench: builds the Google Benchmark binaries in a Release build (-O3, NDEBUG), runs
# each with 3 repetitions into bench_output/<name>.json, prints the headline figures
# (median CPU time) against the goals of issue 11, then the node-level figures
# (scripts/bench_nodes.py; BENCH_NODES=0 skips them).
# usage: scripts/bench.sh [BUILD_DIR]   (default build/bench)
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
BUILD_DIR=${1:-build/bench}
JOBS=${JOBS:-2}
OUT=bench_output
DATA_DIR=${IMU_STACK_DATA_DIR:-$(cd .. && pwd)/shared/data}
mkdir -p build "$OUT" && touch build/CATKIN_IGNORE
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD_DIR" -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
    > "$OUT/configure.log" 2>&1 || { cat "$OUT/configure.log"; exit 1; }
fi
TARGETS="imu_board_codec_benchmark gps_nmea_bench bench_altitude bench_orientation bench_navigation"
make --no-print-directory -C "$BUILD_DIR" $TARGETS -j"$JOBS" > "$OUT/build.log" 2>&1 \
  || { tail -40 "$OUT/build.log"; exit 1; }

# Real input for the orientation filters: one BROAD trial converted once.
BROAD_H5="$DATA_DIR/broad/21_undisturbed_fast_combined.hdf5"
BROAD_FLAT="$BUILD_DIR/bench_broad/21.bin"
if [ -f "$BROAD_H5" ] && [ ! -f "$BROAD_FLAT" ]; then
  mkdir -p "$(dirname "$BROAD_FLAT")"
  /usr/bin/python3 imu_fusion/scripts/broad_to_flat "$BROAD_H5" "$BROAD_FLAT"
fi
[ -f "$BROAD_FLAT" ] && export BENCH_BROAD_FLAT="$BROAD_FLAT" || echo "bench: no BROAD data, synthetic filter input"

LIB="$BUILD_DIR/devel/lib"
run() {  # name binary
  echo "bench: $1"
  "$2" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
       --benchmark_format=json --benchmark_out="$OUT/$1.json" --benchmark_out_format=json > "$OUT/$1.stdout" 2> "$OUT/$1.stderr" \
    || { cat "$OUT/$1.stderr"; exit 1; }
}
run imu_board_codec_benchmark "$LIB/imu_board_driver/imu_board_codec_benchmark"
[ -x "$LIB/imu_board_driver/virtual_board_benchmark" ] && run virtual_board_benchmark "$LIB/imu_board_driver/virtual_board_benchmark"
run gps_nmea_bench "$LIB/gps_nmea_bridge/gps_nmea_bench"
run bench_altitude "$LIB/baro_altitude/bench_altitude"
run bench_orientation "$LIB/imu_fusion/bench_orientation"
run bench_navigation "$LIB/imu_fusion/bench_navigation"

/usr/bin/python3 scripts/bench_summary.py "$OUT"

if [ "${BENCH_NODES:-1}" != 0 ]; then
  /usr/bin/python3 scripts/bench_nodes.py --build-dir "$BUILD_DIR" --out "$OUT/nodes.json"
fi
