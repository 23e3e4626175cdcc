#!/usr/bin/env bash
# Builds and runs every test of the workspace (gtests and rostests), then prints the
# failures, the skipped tests and a closing line "N passed, M failed, K skipped". Exits non-zero on any failure:
# catkin's run_tests target itself exits 0 even when tests fail, so the verdict comes
# from the JUnit results, cross-checked with catkin_test_results.
set -uo pipefail
build_dir=${1:-build/ws}
here=$(cd "$(dirname "$0")" && pwd)
results="$build_dir/test_results"
rm -rf "$results"

if ! make --no-print-directory -C "$build_dir" -j"${JOBS:-2}" tests > "$build_dir/tests_build.log" 2>&1; then
  tail -n 60 "$build_dir/tests_build.log"
  echo "test build failed (full log: $build_dir/tests_build.log)"
  echo "0 passed, 1 failed, 0 skipped"
  exit 1
fi
# catkin runs every test in the environment it snapshotted at configure time
# (catkin_generated/setup_cached.sh), which lists only folders that existed then: a build
# configured before its first message generation would hide the workspace's Python
# messages from the tests. Re-run the configure step (cheap) so the snapshot has them.
if ! grep -q "dist-packages" "$build_dir/catkin_generated/setup_cached.sh" 2>/dev/null; then
  cmake "$build_dir" > "$build_dir/reconfigure.log" 2>&1 || { cat "$build_dir/reconfigure.log"; echo "0 passed, 1 failed, 0 skipped"; exit 1; }
fi
# The tests' own scripts import the workspace's messages and call its tools (frame_dump,
# nmea_dump): give them the devel space's environment, as a user's shell would have.
set +u
source "$build_dir/devel/setup.bash"
set -u
# One test at a time: rostests start their own master and nodes on a 2-core machine.
make --no-print-directory -C "$build_dir" -j1 run_tests 2>&1 | tee "$build_dir/run_tests.log" \
  | grep -E '^\[ *(RUN|FAILED|SKIPPED|  PASSED|==========) |^(SUMMARY|FAILURE|ERROR|\[ROSUNIT\])|Skipping' || true

/usr/bin/python3 "$here/test_summary.py" "$results"
summary_rc=$?
catkin_test_results "$results" > /dev/null 2>&1
catkin_rc=$?
[ $summary_rc -eq 0 ] && [ $catkin_rc -eq 0 ]
