#!/usr/bin/env bash
# `make test-sanitize`: builds the ROS-free cores of the packages and every
# ROS-free gtest (test/sanitize, found from the packages' cmake files) with
# AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer), replays the fuzzers'
# regression inputs, runs everything, and ends with "N passed, M failed, K skipped" (gtest cases;
# a test program that crashes, reports a sanitizer error or does not build counts as a
# failure). Exits non-zero on any failure or sanitizer report.
#
#   scripts/test_sanitize.sh [BUILD_DIR]     (default build/sanitize)
#   CXX=g++ scripts/test_sanitize.sh         (default clang++ when installed)
#   SANITIZE_TIMEOUT_S=600                   per test program (default 600)
#   SANITIZER=thread scripts/test_sanitize.sh build/tsan
#                                            ThreadSanitizer over the threaded gtests
#                                            and the ROS nodes (scripts/tsan_nodes.sh,
#                                            counted as the program tsan_nodes)
#                                            (`make test-tsan`)
set -uo pipefail
export PATH=/usr/bin:/bin:$PATH
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
build=${1:-$repo/build/sanitize}
mkdir -p "$build" && build=$(cd "$build" && pwd)  # absolute: tests run from inside it
jobs=${JOBS:-2}
timeout_s=${SANITIZE_TIMEOUT_S:-600}
cxx=${CXX:-$(command -v clang++ || command -v g++)}
sanitizer=${SANITIZER:-address,undefined}
start=$(date +%s)

mkdir -p "$repo/build" && touch "$repo/build/CATKIN_IGNORE"
mkdir -p "$build"
if ! cmake -S "$repo/test/sanitize" -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DSTACK_SANITIZER="$sanitizer" \
    ${IMU_STACK_DATA_DIR:+-DIMU_STACK_DATA_DIR="$IMU_STACK_DATA_DIR"} > "$build/configure.log" 2>&1; then
  tail -n 40 "$build/configure.log"
  echo "sanitize: configure failed (log: $build/configure.log)"
  echo "0 passed, 1 failed, 0 skipped"
  exit 1
fi
# -k: one test that does not build must not hide the others (it counts as failed).
make -k -C "$build" -j"$jobs" > "$build/build.log" 2>&1
build_rc=$?
[ $build_rc -ne 0 ] && grep -E 'error:|Error [0-9]' "$build/build.log" | head -n 20
echo "sanitize: built in $(( $(date +%s) - start )) s ($(grep -c . "$build/gtests.txt") test programs)"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}
results=$build/results
rm -rf "$results" && mkdir -p "$results"
run_start=$(date +%s)
while read -r t; do
  [ -n "$t" ] || continue
  bin=$build/$t
  log=$results/$t.log
  if [ ! -x "$bin" ]; then
    echo "did not build (see $build/build.log)" > "$log"
    echo "sanitize: $t did not build"
    continue
  fi
  t0=$(date +%s)
  (cd "$build" && timeout "$timeout_s" "$bin" --gtest_output=xml:"$results/$t.xml") > "$log" 2>&1
  rc=$?
  echo "$rc" > "$results/$t.rc"
  printf 'sanitize: %-60s rc %3d  %4d s\n' "$t" "$rc" "$(( $(date +%s) - t0 ))"
done < "$build/gtests.txt"
cp "$build/gtests.txt" "$results/programs.txt"
# ThreadSanitizer: the ROS nodes too, on a scripted board whose cable is pulled.
if [ "$sanitizer" = thread ]; then
  JOBS=$jobs "$here/tsan_nodes.sh" "$build/nodes" "$results"
  echo tsan_nodes >> "$results/programs.txt"
fi
echo "sanitize: tests ran in $(( $(date +%s) - run_start )) s"

echo "sanitize: wall time $(( $(date +%s) - start )) s"
/usr/bin/python3 - "$results/programs.txt" "$results" <<'EOF'
import os, re, sys
import xml.etree.ElementTree as ET
names = [l.strip() for l in open(sys.argv[1]) if l.strip()]
results = sys.argv[2]
passed = failed = skipped = 0
problems = []
report = re.compile(r"ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:|SUMMARY: (Address|Undefined|Leak|Thread)|WARNING: ThreadSanitizer")
for t in names:
    log = open(os.path.join(results, t + ".log"), errors="replace").read()
    rc_path = os.path.join(results, t + ".rc")
    rc = int(open(rc_path).read()) if os.path.exists(rc_path) else None
    xml = os.path.join(results, t + ".xml")
    cases = []
    if os.path.exists(xml):
        try:
            for c in ET.parse(xml).getroot().iter("testcase"):
                name = c.get("classname", "") + "." + c.get("name", "")
                if c.find("failure") is not None:
                    cases.append((name, "failed"))
                elif c.find("skipped") is not None or c.get("result") == "skipped":
                    cases.append((name, "skipped"))
                else:
                    cases.append((name, "passed"))
        except ET.ParseError:
            cases = []
    for name, verdict in cases:
        if verdict == "passed":
            passed += 1
        elif verdict == "skipped":
            skipped += 1
            problems.append("SKIPPED %s: %s" % (t, name))
        else:
            failed += 1
            problems.append("%s: %s failed" % (t, name))
    sanitizer = report.search(log)
    bad_exit = rc is None or rc != 0
    if sanitizer or (bad_exit and not any(v == "failed" for _, v in cases)):
        # Crash, timeout, sanitizer report or no build: one failure for the program.
        failed += 1
        why = ("sanitizer report" if sanitizer else
               "did not build" if rc is None else
               "timed out" if rc == 124 else "exit code %d" % rc)
        problems.append("%s: %s (log: %s)" % (t, why, os.path.join(results, t + ".log")))
        lines = log.splitlines()
        at = next((i for i, l in enumerate(lines) if report.search(l)), max(0, len(lines) - 15))
        for l in lines[at:at + 15]:
            problems.append("    " + l)
for p in problems:
    print(p)
print("%d passed, %d failed, %d skipped" % (passed, failed, skipped))
sys.exit(1 if failed else 0)
EOF
