#!/bin/bash
# Instructions per update (callgrind, load-independent) of the orientation filters,
# 6D/9D x double/float, over the BROAD slice bench_orientation uses (or its synthetic
# input when no flat file is given). Each count includes one quaternion() per update,
# as bench_orientation does.
# usage: imu_fusion/scripts/count_orientation.sh BUILD_DIR [FLAT_FILE] [FILTER...]
#   (default filters: mahony decoupled; N = 16000 updates, two passes over the slice)
set -euo pipefail
BUILD_DIR=$1; shift
FLAT=${1:-}; [ $# -gt 0 ] && shift
FILTERS=${*:-mahony decoupled}
BIN=$BUILD_DIR/devel/lib/imu_fusion/count_orientation
N=${N:-16000}
command -v valgrind >/dev/null || { echo "count_orientation: valgrind not installed"; exit 1; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for f in $FILTERS; do
  for mode in 6D 9D; do
    for type in double float; do
      valgrind --tool=callgrind --toggle-collect='*countLoop*' --callgrind-out-file="$tmp/out" \
        "$BIN" "$f" "$mode" "$type" "$FLAT" "$N" > /dev/null 2> "$tmp/log"
      ir=$(awk '/^summary:/ {print $2}' "$tmp/out")
      awk -v f="$f" -v m="$mode" -v t="$type" -v ir="$ir" -v n="$N" 'BEGIN {printf "%-14s %s %-6s %8.0f instructions/update\n", f, m, t, ir / n}'
    done
  done
done
