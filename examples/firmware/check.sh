#!/usr/bin/env bash
# Builds the firmware for Cortex-M4F and ARMv6-M, runs both under QEMU,
# and fails unless every scene's CRC and covered count equal the host's
# `fixel-sim crc`. Also links the panic-check images (the link fails if a
# panic path is left in the rendering entry points) and prints sizes.
#
# Usage: bash examples/firmware/check.sh [OUTDIR]   (OUTDIR keeps the outputs)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

(cd "$root" && cargo run --release -q -p fixel-sim -- crc) > "$out/host-crc.txt"

cd "$here"
for t in thumbv7em-none-eabihf thumbv6m-none-eabi; do
  cargo build --release -q --target "$t" --bin fixel-firmware
  cargo build --release -q --target "$t" --features panic-check --bin panic-check
done

run() { # elf machine cpu outfile
  timeout 600 qemu-system-arm -machine "$2" -cpu "$3" -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=7 -kernel "$1" > "$4"
}
run target/thumbv7em-none-eabihf/release/fixel-firmware mps2-an386 cortex-m4 "$out/firmware-m4.txt"
# mps2-an385 is a Cortex-M3 board; it executes the ARMv6-M (Cortex-M0) image.
run target/thumbv6m-none-eabi/release/fixel-firmware mps2-an385 cortex-m3 "$out/firmware-m0.txt"
timeout 600 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -kernel target/thumbv7em-none-eabihf/release/panic-check

status=0
for f in firmware-m4 firmware-m0; do
  grep '^scene=' "$out/$f.txt" | awk '{print $1, $2, $3}' > "$out/$f-crc.txt"
  if diff -u "$out/host-crc.txt" "$out/$f-crc.txt"; then
    echo "$f: $(wc -l < "$out/$f-crc.txt") scenes, CRCs and coverage equal to the host's"
  else
    echo "$f: CRCs differ from the host's" >&2
    status=1
  fi
  # Band mode must reproduce the full frame's CRC.
  awk '/^scene=/{split($2,a,"=");for(i=1;i<=NF;i++)if($i~/^band16_crc32=/){split($i,b,"=");if(a[2]!=b[2]){print "band16 differs: " $1; exit 1}}}' "$out/$f.txt" || status=1
done

echo
echo "instructions per covered pixel (QEMU -icount, whole frame incl. set-up; band16 = 320x16 bands incl. binning):"
for f in firmware-m4 firmware-m0; do
  echo "$f:"
  awk '/^scene=/{for(i=1;i<=NF;i++){split($i,a,"=");v[a[1]]=a[2]}; printf "  %-32s %7.1f  band16 %7.1f\n", v["scene"], v["insns"]/v["covered"], v["band16_insns"]/v["covered"]}' "$out/$f.txt"
done

size_tool="$(find "$(rustc --print sysroot)" -name llvm-size | head -1)"
nm_tool="$(find "$(rustc --print sysroot)" -name llvm-nm | head -1)"
if [ -n "$size_tool" ]; then
  echo
  echo "sizes (bytes):"
  for t in thumbv7em-none-eabihf thumbv6m-none-eabi; do
    elf="target/$t/release/fixel-firmware"
    "$size_tool" -A "$elf" | awk -v t="$t" '$1 ~ /^\.(text|rodata|data|bss)$/ {printf "  %-22s %-8s %8d\n", t, $1, $2}'
    if [ -n "$nm_tool" ]; then
      "$nm_tool" -S -C --size-sort --radix=d "$elf" | awk -v t="$t" '
        { sz = $2 + 0; name = ""; for (i = 4; i <= NF; i++) name = name " " $i }
        name ~ /(^| |<)fixel::/ && name !~ /fixel_scenes|fixel_firmware/ {
          if ($3 ~ /[tT]/) text += sz; else if ($3 ~ /[rR]/) ro += sz; else other += sz }
        END { printf "  %-22s share of fixel: .text %d, .rodata %d, other %d\n", t, text, ro, other }'
    fi
  done
fi

# The minimal image: one scene, one shader, one mode; budgets of fixel .text
# (functions named fixel::, see fixel-size.sh) and of the stack one draw uses.
echo
echo "minimal (sphere_floor, Unfiltered nearest, mode::Span16, mode::DepthTest, draw_cached; FloatVertices on the M4F, IntVertices on ARMv6-M):"
text_budget=16384
stack_budget=2048
for t in thumbv7em-none-eabihf thumbv6m-none-eabi; do
  m=mps2-an386; c=cortex-m4
  [ "$t" = thumbv6m-none-eabi ] && { m=mps2-an385; c=cortex-m3; }
  for prof in minimal release; do
    cargo build --profile "$prof" -q --target "$t" --bin minimal
    elf="target/$t/$prof/minimal"
    line="$(timeout 300 qemu-system-arm -machine "$m" -cpu "$c" -nographic -monitor none -serial none \
      -semihosting-config enable=on,target=native -icount shift=7 -kernel "$elf" | grep '^scene=')"
    sizes="$(bash "$here/fixel-size.sh" "$elf")"
    echo "  $t profile=$prof: $line $sizes"
    # The host's line of the scene the image says it drew (its vertex path's).
    grep "^$(echo "$line" | awk '{print $1}') " "$out/host-crc.txt" | awk '{print $1, $2, $3}' > "$out/minimal-host.txt"
    echo "$line" | awk '{print $1, $2, $3}' | diff -u "$out/minimal-host.txt" - >/dev/null ||
      { echo "minimal ($t, $prof): CRC differs from the host's" >&2; status=1; }
    if [ "$prof" = minimal ]; then
      text="$(echo "$sizes" | sed -n 's/.*by_name=\([0-9]*\).*/\1/p')"
      stack="$(echo "$line" | sed -n 's/.*stack_peak=\([0-9]*\).*/\1/p')"
      if [ -z "$text" ] || [ "$text" -gt "$text_budget" ]; then
        echo "minimal ($t): fixel .text ${text:-?} B over the budget of $text_budget B" >&2; status=1
      fi
      if [ -z "$stack" ] || [ "$stack" -gt "$stack_budget" ]; then
        echo "minimal ($t): stack ${stack:-?} B over the budget of $stack_budget B" >&2; status=1
      fi
    fi
  done
done
echo "  budgets (profile minimal): fixel .text <= $text_budget B by name, stack_peak <= $stack_budget B"

# Size checks on a 32-bit usize, overflow checks on (profile limits).
echo
cargo build --profile limits -q --target thumbv7em-none-eabihf --bin limits
if timeout 120 qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -kernel target/thumbv7em-none-eabihf/limits/limits > "$out/limits.txt"; then
  tail -1 "$out/limits.txt"
else
  cat "$out/limits.txt" >&2
  echo "limits: failed on thumbv7em" >&2
  status=1
fi
exit $status
