#!/usr/bin/env bash
# Builds the Cortex-M4F image of mcu/ (the portable cores + start-up code of its own),
# runs it under QEMU (netduinoplus2, STM32F405) and compares its result frames, decoded
# by frame_dump, with the host build of the same sources in float.
# Prints text/data/bss, the worst stack depth, the FPU evidence, the run time and the
# instruction counts; fails on heap/exception/RTTI/iostream in the image, a missing
# hard-float ABI, or a difference above 0.01 deg (quaternion) / 1 cm (altitude).
# usage: scripts/mcu.sh [OUT_DIR]   (default build/mcu)
#   FRAME_DUMP=path   use this frame_dump (else: on PATH, else built into OUT_DIR/ws)
# Exit 0 with "mcu: SKIPPED: ..." when the tools or the BROAD data are missing.
set -euo pipefail
export PATH=/usr/bin:/bin:$PATH
cd "$(dirname "$0")/.."
ROOT=$(pwd)
OUT=$(realpath -m "${1:-build/mcu}")
IMG=$OUT/image
DATA_DIR=${IMU_STACK_DATA_DIR:-$ROOT/../shared/data}
TRIAL=$DATA_DIR/broad/21_undisturbed_fast_combined.hdf5

for tool in arm-none-eabi-g++ arm-none-eabi-size arm-none-eabi-nm arm-none-eabi-objdump \
            arm-none-eabi-readelf qemu-system-arm; do
  command -v "$tool" >/dev/null || { echo "mcu: SKIPPED: $tool not installed (scripts/setup.sh installs it)"; exit 0; }
done
if [ ! -f "$TRIAL" ]; then
  echo "mcu: SKIPPED: no BROAD trial at $TRIAL (set IMU_STACK_DATA_DIR); the image's input comes from it"
  exit 0
fi

echo "mcu: building $IMG/image.elf and the host reference from $(basename "$TRIAL")"
make --no-print-directory -s -C mcu OUT="$IMG" TRIAL="$TRIAL" > "$OUT.build.log" 2>&1 \
  || { cat "$OUT.build.log"; echo "mcu: FAILED: build"; exit 1; }
grep '^make_input' "$OUT.build.log" || true
ELF=$IMG/image.elf
fail=0

echo "mcu: sizes (arm-none-eabi-size; .text holds the embedded input, $(stat -c %s "$IMG/arm/input.o" >/dev/null && arm-none-eabi-size -A "$IMG/arm/input.o" | awk '$1 ~ /rodata/ {s += $2} END {print s}') bytes of it)"
arm-none-eabi-size "$ELF"

# Heap, exceptions, RTTI or iostream linked into the image: any symbol of the final ELF.
FORBIDDEN='^(malloc|_malloc_r|free|_free_r|calloc|realloc|_sbrk|_Znw.*|_Zna.*|_Zdl.*|_Zda.*|__cxa_.*|_Unwind_.*|__gxx_personality.*|_ZTI.*|_ZTS.*|_ZTV.*type_info.*|_ZSt4cout|_ZSt4cerr|_ZNSt8ios_base.*|_ZNSo.*|_ZNSi.*|__aeabi_unwind.*)$'
bad=$(arm-none-eabi-nm "$ELF" | awk '{print $NF}' | grep -E "$FORBIDDEN" | sort -u | tr '\n' ' ' || true)
if [ -n "$bad" ]; then
  echo "mcu: FAILED: the image links heap/exception/RTTI/iostream support: $bad"
  fail=1
else
  echo "mcu: no malloc, operator new/delete, exception, RTTI or iostream symbol in the image (arm-none-eabi-nm)"
fi

# The FPU is really used: the hard-float ABI and single-precision VFP instructions.
vfp_args=$(arm-none-eabi-readelf -A "$ELF" | grep -E 'Tag_ABI_VFP_args' || true)
fpu_arch=$(arm-none-eabi-readelf -A "$ELF" | grep -E 'Tag_FP_arch' || true)
echo "mcu: ELF attributes: ${vfp_args//  / } ; ${fpu_arch//  / }"
[[ "$vfp_args" == *"VFP registers"* ]] || { echo "mcu: FAILED: not the hard-float ABI"; fail=1; }
arm-none-eabi-objdump -d "$ELF" > "$IMG/image.dis"
count() { grep -cE "\s$1(\s|$)" "$IMG/image.dis" || true; }
n_vmul=$(count 'vmul\.f32'); n_vfma=$(count 'vfm[as]\.f32'); n_vsqrt=$(count 'vsqrt\.f32'); n_vdiv=$(count 'vdiv\.f32')
echo "mcu: hard-float instructions: vmul.f32 $n_vmul, vfma/vfms.f32 $n_vfma, vdiv.f32 $n_vdiv, vsqrt.f32 $n_vsqrt"
if [ "$n_vmul" -lt 50 ] || [ "$n_vfma" -lt 10 ]; then echo "mcu: FAILED: too few FPU instructions"; fail=1; fi
n_soft=$(grep -cE 'bl\s.*<__aeabi_f(mul|add|sub|div)>' "$IMG/image.dis" || true)
echo "mcu: calls to soft single-precision helpers (__aeabi_fmul/fadd/fsub/fdiv): $n_soft"
[ "$n_soft" -eq 0 ] || { echo "mcu: FAILED: soft-float single precision in use"; fail=1; }

/usr/bin/python3 mcu/stack_depth.py "$IMG/arm" resetAfterFpu SysTick_Handler || fail=1
echo "mcu: (libm/libgcc frames are not in the count; .su figures alone are per function, the chain above sums them)"

# Run: semihosting output into a file through a chardev, -icount shift=0 so the virtual
# clock advances one nanosecond per instruction (the instruction counts below).
rm -f "$IMG/image_frames.txt"
start=$(date +%s.%N)
set +e
timeout 300 qemu-system-arm -M netduinoplus2 -nographic -monitor none -serial null \
  -chardev file,id=semi,path="$IMG/image_frames.txt" \
  -semihosting-config enable=on,target=native,chardev=semi -icount shift=0 \
  -kernel "$ELF" > "$IMG/qemu.log" 2>&1
rc=$?
set -e
end=$(date +%s.%N)
printf 'mcu: QEMU run: exit %d, %.2f s wall clock, %d bytes of frames\n' "$rc" "$(awk -v a="$start" -v b="$end" 'BEGIN {print b - a}')" \
  "$(stat -c %s "$IMG/image_frames.txt" 2>/dev/null || echo 0)"
[ "$rc" -eq 0 ] || { cat "$IMG/qemu.log"; echo "mcu: FAILED: the image did not exit cleanly"; fail=1; }

"$IMG/host_reference" > "$IMG/host_frames.txt" || { echo "mcu: FAILED: host reference"; fail=1; }

FD=${FRAME_DUMP:-$(command -v frame_dump || true)}
if [ -z "$FD" ]; then
  FD=$OUT/ws/devel/bin/frame_dump
  if [ ! -x "$FD" ]; then
    echo "mcu: building frame_dump into $OUT/ws"
    mkdir -p "$ROOT/build" && touch "$ROOT/build/CATKIN_IGNORE"
    { [ -f "$OUT/ws/Makefile" ] || cmake -S "$ROOT" -B "$OUT/ws" -DPYTHON_EXECUTABLE=/usr/bin/python3 \
        -DCMAKE_BUILD_TYPE=RelWithDebInfo; } > "$OUT/ws_configure.log" 2>&1 \
      || { tail -30 "$OUT/ws_configure.log"; echo "mcu: FAILED: configure"; exit 1; }
    make --no-print-directory -C "$OUT/ws" frame_dump -j"${JOBS:-2}" > "$OUT/ws_build.log" 2>&1 \
      || { tail -30 "$OUT/ws_build.log"; echo "mcu: FAILED: frame_dump build"; exit 1; }
  fi
fi
/usr/bin/python3 mcu/compare.py "$FD" "$IMG/image_frames.txt" "$IMG/host_frames.txt" || fail=1

if [ "$fail" -ne 0 ]; then echo "mcu: FAILED"; exit 1; fi
echo "mcu: OK"
