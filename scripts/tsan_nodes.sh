#!/usr/bin/env bash
# The ROS nodes under ThreadSanitizer (part of `make test-tsan`): the driver, the GPS
# bridge and the ground station built from the workspace with -fsanitize=thread (a
# catkin build of just those packages and their messages; roscpp itself is not
# instrumented, test/sanitize/tsan_ros.supp says what that hides), then the rostest
# test/sanitize/tsan_nodes.test on them: commands while the board's and the GPS's
# cables are pulled and put back. Every node writes its reports to RESULTS/tsan_nodes_reports;
# any report fails the run (the test checks, and they are appended to the log).
#
#   scripts/tsan_nodes.sh [WS_DIR] [RESULTS_DIR]   (default build/tsan/nodes, WS_DIR/results)
#
# Writes RESULTS/tsan_nodes.log, .rc and .xml (the test's cases), as scripts/test_sanitize.sh
# counts them; no .rc when the nodes did not build.
set -uo pipefail
export PATH=/usr/bin:/bin:$PATH
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
ws=${1:-$repo/build/tsan/nodes}
mkdir -p "$ws" && ws=$(cd "$ws" && pwd)
results=${2:-$ws/results}
mkdir -p "$results" && results=$(cd "$results" && pwd)
jobs=${JOBS:-2}
cxx=${CXX:-$(command -v clang++ || command -v g++)}
case "$(basename "$cxx")" in
  clang++*) cc=${cxx/clang++/clang} ;;
  *) cc=${cxx/g++/gcc} ;;
esac
log=$results/tsan_nodes.log
rm -f "$results"/tsan_nodes.{log,rc,xml}
start=$(date +%s)

launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
flags="-O1 -g1 -fsanitize=thread -fno-omit-frame-pointer"
mkdir -p "$repo/build" && touch "$repo/build/CATKIN_IGNORE"
mkdir -p "$ws/devel/lib/python3/dist-packages"  # in catkin's environment snapshot (DEVELOPERS.md)
if ! cmake -S "$repo" -B "$ws" -DPYTHON_EXECUTABLE=/usr/bin/python3 \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" "${launcher[@]}" \
    -DCATKIN_WHITELIST_PACKAGES="imu_stack_msgs;imu_board_driver;gps_nmea_bridge;ground_station" \
    -DCATKIN_ENABLE_TESTING=OFF -DCMAKE_BUILD_TYPE=Tsan \
    -DCMAKE_CXX_FLAGS_TSAN="$flags" -DCMAKE_C_FLAGS_TSAN="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread -DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread \
    > "$ws/configure.log" 2>&1; then
  { tail -n 40 "$ws/configure.log"; echo "tsan_nodes: configure failed (log: $ws/configure.log)"; } | tee "$log"
  exit 1
fi
if ! make -C "$ws" -j"$jobs" board_driver_node gps_nmea_bridge_node ground_station_node \
    imu_stack_msgs_generate_messages_py > "$ws/build.log" 2>&1; then
  { grep -E 'error:|Error [0-9]' "$ws/build.log" | head -n 20
    echo "tsan_nodes: the nodes did not build (log: $ws/build.log)"; } | tee "$log"
  exit 1
fi
echo "tsan_nodes: nodes built in $(( $(date +%s) - start )) s"

set +u  # ROS's setup files read unset variables
# shellcheck disable=SC1091
source "$ws/devel/setup.bash"
set -u
export ROS_HOME=$ws/ros_home
reports=$results/tsan_nodes_reports
rm -rf "$reports" "$results/tsan_nodes_rostest" && mkdir -p "$reports"
export IMU_TSAN_LOG_DIR=$reports
# Reports go to files (one per process) whatever roslaunch does with the nodes' output;
# the nodes go on after a report, so that one run shows them all.
export TSAN_OPTIONS="log_path=$reports/report suppressions=$repo/test/sanitize/tsan_ros.supp second_deadlock_stack=1 halt_on_error=0"
# Device paths and a port of this run's own, so that two trees can run it at once.
gs_port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
t0=$(date +%s)
timeout "${TSAN_NODES_TIMEOUT_S:-600}" rostest --results-base-dir="$results/tsan_nodes_rostest" \
  "$repo/test/sanitize/tsan_nodes.test" board_port:="$ws/board_pty" gps_port:="$ws/gps_pty" \
  ground_station_port:="$gs_port" > "$log" 2>&1
rc=$?
# Reports written while the nodes shut down come after the test's own check. A file
# without "ThreadSanitizer" holds only the runtime's notes (a symbolizer cut off by
# roslaunch's SIGTERM).
found=$(grep -l 'ThreadSanitizer' "$reports"/report* 2> /dev/null)
for f in $found; do
  echo "--- $f"
  cat "$f"
done >> "$log"
[ -n "$found" ] && [ $rc -eq 0 ] && rc=66
echo "$rc" > "$results/tsan_nodes.rc"
xml=$(ls "$results"/tsan_nodes_rostest/imu_stack_tests/rosunit-*.xml 2> /dev/null | head -n 1)
[ -n "$xml" ] && cp "$xml" "$results/tsan_nodes.xml"
[ -n "$xml" ] && grep -E 'calls:|commands:|again' "$xml" | sed 's/^/tsan_nodes: /'
printf 'tsan_nodes: rostest rc %d, %d s, %d ThreadSanitizer report(s)\n' "$rc" "$(( $(date +%s) - t0 ))" \
  "$(cat "$reports"/report* 2> /dev/null | grep -c '^WARNING: ThreadSanitizer')"
exit $(( rc != 0 ))
