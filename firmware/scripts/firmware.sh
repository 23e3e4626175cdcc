#!/usr/bin/env bash
# make firmware: builds the firmware images (board.elf, emulated.elf) with Debian's
# gcc-arm-none-eabi, prints text/data/bss, checks that no heap, exception, RTTI or
# iostream support is linked, prints the worst stack depth from the call graph and the
# high-water mark of the painted stack, and the loop's cost: the emulated image under
# QEMU -icount shift=0 (one instruction per virtual ns) with sensor_server, its cost
# report (L frames) converted from SysTick cycles into instructions per loop.
# usage: firmware/scripts/firmware.sh [OUT_DIR] [SENSOR_SERVER]   (default build/firmware)
# Exit 0 with "firmware: SKIPPED: ..." when the tools are missing.
set -euo pipefail
export PATH=/usr/bin:/bin:$PATH
cd "$(dirname "$0")/../.."
ROOT=$(pwd)
OUT=$(realpath -m "${1:-build/firmware}")
SERVER=${2:-}
for tool in arm-none-eabi-g++ arm-none-eabi-size arm-none-eabi-nm qemu-system-arm; do
  command -v "$tool" >/dev/null || { echo "firmware: SKIPPED: $tool not installed (scripts/setup.sh installs it)"; exit 0; }
done
echo "firmware: building $OUT/board.elf and $OUT/emulated.elf"
make --no-print-directory -s -C firmware OUT="$OUT" > "$OUT.build.log" 2>&1 || { cat "$OUT.build.log"; echo "firmware: FAILED: build"; exit 1; }
arm-none-eabi-size "$OUT/board.elf" "$OUT/emulated.elf"
fail=0
FORBIDDEN='^(malloc|_malloc_r|free|_free_r|calloc|realloc|_sbrk|_Znw.*|_Zna.*|_Zdl.*|_Zda.*|__cxa_.*|_Unwind_.*|__gxx_personality.*|_ZTI.*|_ZTS.*|_ZTV.*type_info.*|_ZSt4cout|_ZSt4cerr|_ZNSt8ios_base.*|_ZNSo.*|_ZNSi.*|__aeabi_unwind.*)$'
for elf in board emulated; do
  bad=$(arm-none-eabi-nm "$OUT/$elf.elf" | awk '{print $NF}' | grep -E "$FORBIDDEN" | sort -u | tr '\n' ' ' || true)
  if [ -n "$bad" ]; then echo "firmware: FAILED: $elf.elf links heap/exception/RTTI/iostream support: $bad"; fail=1; fi
done
[ "$fail" -eq 0 ] && echo "firmware: no malloc, operator new/delete, exception, RTTI or iostream symbol in either image"
for elf in board emulated; do
  echo "firmware: $elf.elf worst stack depth (call graph of the .su/.ci files, main + the deepest interrupt):"
  /usr/bin/python3 mcu/stack_depth.py "$OUT/$elf" resetAfterFpu USART1_IRQHandler | sed 's/^/  /' || fail=1
done

# The loop's cost: the emulated image with the sensor server, QEMU counting instructions.
if [ -z "$SERVER" ]; then
  for c in "$ROOT/build/ws/devel/lib/imu_board_firmware/sensor_server" $(command -v sensor_server || true); do
    [ -x "$c" ] && SERVER=$c && break
  done
fi
if [ -z "$SERVER" ]; then
  echo "firmware: cost not measured: no sensor_server (make build first)"
else
  tmp=$(mktemp -d)
  "$SERVER" --socket "$tmp/usart2.sock" 2> "$tmp/server.log" &
  spid=$!
  /usr/bin/python3 firmware/scripts/emulated_board.py --image "$OUT/emulated.elf" --link "$tmp/pty" \
    --sensor-socket "$tmp/usart2.sock" --icount --no-respawn --seconds "${FIRMWARE_COST_SECONDS:-25}" \
    --capture "$OUT/emulated_icount_frames.txt" 2> "$tmp/board.log" || true
  kill "$spid" 2>/dev/null || true
  wait "$spid" 2>/dev/null || true
  /usr/bin/python3 - "$OUT/emulated_icount_frames.txt" <<'PY' || fail=1
import re, sys
text = open(sys.argv[1], 'rb').read().decode('ascii', 'replace')
reports = [dict(kv.split(':') for kv in m.group(1).strip(',').split(','))
           for m in re.finditer(r'\$PCL(steps:[^*]*)\*', text)]
if not reports:
    print('firmware: FAILED: no cost report from the emulated image'); sys.exit(1)
r = reports[-1]
spin = int(r['spin_cyc'])
instr = lambda c: int(c) * 2000000.0 / spin
mean, worst = instr(r['cyc_mean']), instr(r['cyc_max'])
budget = 168e6 / 400
print('firmware: loop cost under QEMU -icount (%d loops of the last report; instructions stand in for cycles):' % int(r['steps']))
print('  %.0f instructions per loop on average, %.0f at most (sensors + filters + frames, the emulated link excluded)' % (mean, worst))
print('  at 400 Hz: %.2f %% (mean) / %.2f %% (worst) of a 168 MHz Cortex-M4F (goal <= 25 %%)' % (100 * mean / budget, 100 * worst / budget))
bus = int(r['i2c_us_mean'])
print('  I2C bus time of the same transfers at 400 kHz: %d us per loop (%.1f %% of the 2.5 ms period if polled)' % (bus, 100 * bus / 2500.0))
print('  stack high-water mark: %s of %s bytes' % (r['stack_used'], r['stack_size']))
if 100 * mean / budget > 25: print('firmware: FAILED: loop over 25 %'); sys.exit(1)
PY
  rm -rf "$tmp"
fi
if [ "$fail" -ne 0 ]; then echo "firmware: FAILED"; exit 1; fi
echo "firmware: OK"
