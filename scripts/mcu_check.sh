#!/usr/bin/env bash
# Builds the portable core (orientation filters of imu_fusion, and, when present, the
# altitude blend of baro_altitude and the frame encoder of imu_board_driver) for the
# board's Cortex-M4F into a static library, prints its code/data size and fails when
# anything in it needs the heap, exceptions, RTTI or iostream.
# usage: scripts/mcu_check.sh [OUT_DIR]   (default build/mcu_check)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-build/mcu_check}
mkdir -p "$OUT"
CXX=arm-none-eabi-g++
command -v "$CXX" >/dev/null || { echo "mcu-check: $CXX not found (install gcc-arm-none-eabi)"; exit 1; }
FLAGS=(-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -fno-exceptions -fno-rtti -Os
       -std=c++17 -Wall -Wextra -ffunction-sections -fdata-sections
       -fno-threadsafe-statics -fno-use-cxa-atexit)

# source file | include dir | extra flags
SOURCES=(
  "imu_fusion/src/orientation_core.cpp|imu_fusion/include|-DIMU_FUSION_FLOAT_ONLY"
  "baro_altitude/src/altitude_core.cpp|baro_altitude/include|"
  "imu_board_driver/src/frame_encoder.cpp|imu_board_driver/include|"
)
objs=()
for entry in "${SOURCES[@]}"; do
  IFS='|' read -r src inc extra <<<"$entry"
  if [ ! -f "$src" ]; then
    echo "mcu-check: $src not present, skipped"
    continue
  fi
  obj="$OUT/$(basename "${src%.cpp}").o"
  flags=("${FLAGS[@]}")
  # The orientation core must be float-clean (no silent promotion to soft double).
  [[ "$src" == imu_fusion/* ]] && flags+=(-Werror=double-promotion)
  # shellcheck disable=SC2086
  "$CXX" "${flags[@]}" -I"$inc" $extra -c "$src" -o "$obj"
  objs+=("$obj")
done
[ ${#objs[@]} -gt 0 ] || { echo "mcu-check: nothing to build"; exit 1; }
LIB="$OUT/libportable_core.a"
rm -f "$LIB"
arm-none-eabi-ar rcs "$LIB" "${objs[@]}"
echo "mcu-check: $LIB (Cortex-M4F, -Os, hard float)"
arm-none-eabi-size -t "$LIB"

# Undefined symbols that betray heap, exceptions, RTTI or iostream.
FORBIDDEN='^(malloc|free|calloc|realloc|_Znw.*|_Zna.*|_Zdl.*|_Zda.*|__cxa_.*|_Unwind_.*|__gxx_personality.*|_ZTI.*|_ZTS.*|_ZSt4cout|_ZSt4cerr|_ZNSt8ios_base.*|_ZNSo.*|__aeabi_unwind.*)$'
bad=$(arm-none-eabi-nm -u "$LIB" | awk '{print $NF}' | grep -E "$FORBIDDEN" | sort -u || true)
echo "mcu-check: undefined symbols: $(arm-none-eabi-nm -u "$LIB" | awk 'NF{print $NF}' | grep -v ':$' | sort -u | tr '\n' ' ')"
if [ -n "$bad" ]; then
  echo "mcu-check: FAILED, the portable core references: $bad"
  exit 1
fi
echo "mcu-check: OK (no heap, exception, RTTI or iostream references)"
