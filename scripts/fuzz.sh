#!/usr/bin/env bash
# `make fuzz`: builds the libFuzzer targets of test/fuzz with clang (ASan + UBSan +
# libFuzzer's leak check), seeds them from the real captures in IMU_STACK_DATA_DIR (the
# NMEA logs), the virtual board's frames and the repository's YAML files, replays the
# saved regression inputs, then runs each target for FUZZ_SECONDS (default 60).
# Fails on any crash, leak, timeout, out-of-memory or sanitizer report; a crashing
# input is copied into test/fuzz/regressions/<target>/ so that it stays a regression
# test (replayed by every `make fuzz` and by `make test-sanitize`) once the bug is fixed.
#
#   scripts/fuzz.sh [BUILD_DIR]          (default build/fuzz)
#   FUZZ_SECONDS=600 FUZZ_TARGETS="fuzz_nmea_parser" scripts/fuzz.sh
set -uo pipefail
export PATH=/usr/bin:/bin:$PATH
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
build=${1:-$repo/build/fuzz}
mkdir -p "$build" && build=$(cd "$build" && pwd)  # absolute: tests run from inside it
mkdir -p "$repo/build" && touch "$repo/build/CATKIN_IGNORE"
seconds=${FUZZ_SECONDS:-60}
targets=${FUZZ_TARGETS:-fuzz_frame_decoder fuzz_nmea_parser fuzz_calibration_loader fuzz_stamp_mapper
  fuzz_ground_station_request fuzz_json_writer fuzz_ulog_reader fuzz_csv_table}
data=${IMU_STACK_DATA_DIR:-$repo/../shared/data}
jobs=${JOBS:-2}

declare -A max_len=([fuzz_frame_decoder]=4096 [fuzz_nmea_parser]=4096
                    [fuzz_calibration_loader]=16384 [fuzz_stamp_mapper]=4096
                    [fuzz_ground_station_request]=4096 [fuzz_json_writer]=4096
                    [fuzz_ulog_reader]=65536 [fuzz_csv_table]=4096)

mkdir -p "$build"
if ! { cmake -S "$repo/test/fuzz" -B "$build" -DCMAKE_CXX_COMPILER=clang++ &&
       make -C "$build" -j"$jobs" $targets; } > "$build/build.log" 2>&1; then
  tail -n 40 "$build/build.log"
  echo "fuzz: build failed (log: $build/build.log)"
  exit 1
fi

# Frames as the board sends them: the catkin build's virtual_board_capture, else a
# plain copy built here. Several flights: default, no checksum/CR LF, faults.
capture_bin=""
for c in "${IMU_BOARD_CAPTURE:-}" "$repo/build/ws/devel/lib/imu_board_driver/virtual_board_capture"; do
  if [ -n "$c" ] && [ -x "$c" ]; then capture_bin=$c; break; fi
done
if [ -z "$capture_bin" ] && make -C "$build" -j"$jobs" seed_board_capture >> "$build/build.log" 2>&1; then
  capture_bin=$build/seed_board_capture
fi
captures=()
if [ -n "$capture_bin" ]; then
  mkdir -p "$build/captures"
  i=0
  for opts in "--seed=1" "--seed=2 --frame_checksum=false" "--seed=3 --crlf=false" \
      "--seed=4 --faults=garbage@1:300,truncate@2:20,drop@3:10,wrongbaud@4:0.3" \
      "--seed=5 --ts_start_us=4294960000 --n_start=65530"; do
    out="$build/captures/board_$i.txt"
    # shellcheck disable=SC2086
    "$capture_bin" --out="$out" --max_run_s=4 $opts > /dev/null 2>&1 && captures+=("$out")
    i=$((i + 1))
  done
  "$capture_bin" --out=/dev/null --max_run_s=1 --print_truth_calibration=true 2>/dev/null \
    | grep -av '^\$' > "$build/captures/truth_calibration.yaml" && captures+=("$build/captures/truth_calibration.yaml")
else
  echo "fuzz: no virtual_board_capture; frame seeds from the NMEA logs and commands only"
fi
/usr/bin/python3 "$repo/test/fuzz/make_seeds.py" "$build/seeds" "$data" "$repo" "${captures[@]}" || exit 1

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

failed=0
summary=()
for t in $targets; do
  bin=$build/$t
  regress=$repo/test/fuzz/regressions/$t
  corpus=$build/corpus/$t
  artifacts=$build/artifacts/$t
  log=$build/$t.log
  mkdir -p "$corpus" "$artifacts" "$regress"
  rm -f "$artifacts"/*
  # The saved crashes first: a regression fails the run without any fuzzing.
  mapfile -t saved < <(find "$regress" -maxdepth 1 -type f ! -name 'README*' | sort)
  if [ ${#saved[@]} -gt 0 ]; then
    if ! "$bin" -rss_limit_mb=2048 -timeout=10 "${saved[@]}" > "$build/$t.regressions.log" 2>&1; then
      tail -n 30 "$build/$t.regressions.log"
      echo "fuzz: $t: a saved regression input fails again (log: $build/$t.regressions.log)"
      failed=1
      summary+=("$(printf '%-24s REGRESSION FAILED' "$t")")
      continue
    fi
  fi
  echo "fuzz: $t for ${seconds}s (${#saved[@]} regression inputs passed)"
  "$bin" "$corpus" "$build/seeds/$t" \
    -max_total_time="$seconds" -rss_limit_mb=2048 -max_len="${max_len[$t]}" -timeout=10 \
    -dict="$repo/test/fuzz/dicts/$t.dict" -artifact_prefix="$artifacts/" \
    -print_final_stats=1 -close_fd_mask=1 > "$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
  cov=$(grep -aoE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)
  corpus_n=$(find "$corpus" -type f | wc -l)
  problem=""
  if [ $rc -ne 0 ] || grep -aqE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|SUMMARY: (Address|Undefined|Leak)' "$log"; then
    problem="FAILED (exit $rc)"
    failed=1
    for a in "$artifacts"/*; do
      [ -f "$a" ] || continue
      cp "$a" "$regress/"
      echo "fuzz: $t: $(basename "$a") saved as test/fuzz/regressions/$t/$(basename "$a")"
    done
    grep -aE -A12 'ERROR: |runtime error:|==[0-9]+==' "$log" | head -n 40
    echo "fuzz: $t failed (log: $log)"
  fi
  summary+=("$(printf '%-24s %12s execs %8s exec/s  %-20s corpus %5s files  rss %4s MB  %s' \
    "$t" "${execs:-?}" "${rate:-?}" "${cov:-cov: ?}" "$corpus_n" "${rss:-?}" "${problem:-ok}")")
done

echo "fuzz summary (${seconds}s per target):"
printf '  %s\n' "${summary[@]}"
exit $failed
