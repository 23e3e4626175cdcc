#!/usr/bin/env bash
# make demo: the whole stack on the virtual board for a simulated flight, recorded to
# demo_output/demo.bag, scored against the virtual board's truth into
# demo_output/summary.json, and turned into a report when the report tool is there.
# The board keeps its secrets (hidden:=true, unit DEMO_UNIT, seed DEMO_SEED, default 1):
# it is calibrated first by the project's tools from its calibration session
# (imu_fusion/scripts/calibrate_session), then flown with the shipped configuration,
# that calibration and the field's charted declination; the truth serves the scoring only.
set -euo pipefail
build_dir=${1:-build/ws}
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
out="$top/demo_output"
duration_s=${DEMO_DURATION_S:-130}
mkdir -p "$out"
rm -f "$out/demo.bag" "$out/summary.json"
unit=${DEMO_UNIT:-1}
seed=${DEMO_SEED:-1}

set +u
source "$build_dir/devel/setup.bash"
set -u
# A master of our own on a port of our own: the demo never disturbs a running ROS.
export ROS_MASTER_URI=http://localhost:${DEMO_MASTER_PORT:-11321}
export ROS_HOME=${ROS_HOME:-$top/build/ros_home}

echo "demo: calibrating unit $unit from its calibration session (imu_fusion/scripts/calibrate_session)"
if ! /usr/bin/python3 "$top/imu_fusion/scripts/calibrate_session" --unit "$unit" --seed $((1000 + unit)) \
     --out "$out/calibration.yaml" --work "$out/session" --build-dir "$build_dir" \
     > "$out/calibration_tools.jsonl" 2> "$out/calibrate_session.log"; then
  echo "demo: calibration failed:"; tail -n 20 "$out/calibrate_session.log"; exit 1
fi
rm -rf "$out/session"
# The field as its user knows it (the charted declination); the truth, for the scoring only.
"$build_dir/devel/lib/imu_board_driver/virtual_board_capture" --hidden=true --unit="$unit" --seed="$seed" \
  --site_yaml="$out/site.yaml" --print-truth-calibration > "$out/truth.yaml"
geoid_m=$(/usr/bin/python3 -c 'import sys, yaml; print(yaml.safe_load(open(sys.argv[1]))["world"]["site"]["geoid_separation_m"])' "$out/truth.yaml")

echo "demo: ${duration_s} s simulated flight on the virtual board (real time), recording $out/demo.bag"
roslaunch -p "${DEMO_MASTER_PORT:-11321}" "$top/launch/virtual_board.launch" \
  duration_s:="$duration_s" record:=true bag:="$out/demo.bag" truth_csv:="$out/truth.csv" \
  hidden:=true unit:="$unit" seed:="$seed" calibration:="$out/calibration.yaml" site:="$out/site.yaml" \
  port:="/tmp/imu_board_demo_$$" \
  > "$out/roslaunch.log" 2>&1 || true
# rosbag record is stopped by roslaunch with SIGINT; give it a moment to close the bag.
for _ in $(seq 1 20); do [ -f "$out/demo.bag" ] && break; sleep 0.5; done
if [ ! -f "$out/demo.bag" ]; then
  echo "demo: no bag was recorded; the launch log says:"; tail -n 40 "$out/roslaunch.log"; exit 1
fi

/usr/bin/python3 "$top/scripts/demo_summary.py" "$out/demo.bag" --out "$out/summary.json" \
  --geoid-separation-m "$geoid_m" > /dev/null
if [ -x "$top/scripts/report" ]; then
  "$top/scripts/report" "$out/demo.bag" --out "$out/report" --summary "$out/summary.json" \
    --geoid-separation-m "$geoid_m" > "$out/report.log" 2>&1 \
    && echo "demo: report in $out/report/index.html" || echo "demo: report failed (see $out/report.log)"
fi
/usr/bin/python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
def fmt(d):
    return ", ".join("%s %s" % (k, "n/a" if v is None else ("%.3g" % v if isinstance(v, float) else v))
                     for k, v in sorted(d.items())) if isinstance(d, dict) else str(d)
print("demo: frames            ", fmt(s.get("frames", {})))
for key in ("orientation_rmse_deg", "altitude_rmse_m", "position_rmse_m", "velocity_rmse_mps"):
    if key in s:
        print("demo: %-22s %s" % (key, fmt(s[key])))
if "outage_drift_m" in s:
    print("demo: outage_drift_m     %.3g m after a %.0f s GPS outage" % (s["outage_drift_m"] or float("nan"), s.get("outage_s", 0)))
for n in s.get("notes", []):
    print("demo: note:", n)
PY
echo "demo: summary in $out/summary.json, bag in $out/demo.bag"
