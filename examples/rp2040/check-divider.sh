#!/usr/bin/env bash
# Checks that an RP2040 image divides in hardware: rp2040-hal (default
# features, no `disable-intrinsics`) defines the ARM EABI's 32-bit division
# helpers (`__aeabi_uidiv(mod)`, `__aeabi_idiv(mod)`) as its SIO-divider
# routines, and fixel's 32-bit divisions (the row walk's edge quotients)
# call them. The quotient is the exact one either way, so the bits drawn
# do not change; only the cost does (8 cycles in the SIO instead of about
# 100 instructions of software division).
# Usage: bash check-divider.sh [ELF]   (default: the release build)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
elf="${1:-$here/target/thumbv6m-none-eabi/release/fixel-rp2040}"
bin="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"
# (awk reads all its input: an early exit would stop llvm-nm with SIGPIPE,
# which pipefail turns into a failure.)
addr() { "$bin/llvm-nm" "$elf" | awk -v s="$1" '$3 == s && !found { print $1; found = 1 }'; }
fail=0
for pair in "__aeabi_uidiv _rphal_unsigned_divmod" "__aeabi_uidivmod _rphal_unsigned_divmod" \
  "__aeabi_idiv _rphal_signed_divmod" "__aeabi_idivmod _rphal_signed_divmod"; do
  set -- $pair
  a="$(addr "$1")"; b="$(addr "$2")"
  if [ -n "$a" ] && [ "$a" = "$b" ]; then
    echo "$1 = $2 (SIO divider) at 0x$a"
  else
    echo "$1 is not rp2040-hal's SIO divider (${a:-missing} vs ${b:-missing})"; fail=1
  fi
done
# fixel's functions that call the hardware routines, with the count of call sites.
calls="$("$bin/llvm-objdump" -d -C --no-show-raw-insn "$elf" | awk '
  /^[0-9a-f]+ <.*>:$/ { f = substr($0, index($0, "<") + 1); sub(/(::h[0-9a-f]+)?>:$/, "", f) }
  /\tbl\t/ && /<_rphal_(un)?signed_divmod>/ && f ~ /^fixel::/ { n[f]++ }
  END { for (k in n) printf "  %d call(s) from %s\n", n[k], k }' | sort)"
echo "fixel's 32-bit divisions on the SIO divider:"
echo "${calls:-  none}"
case "$calls" in
  *"fixel::span::"*) ;;
  *) echo "the row walk (fixel::span) does not call the SIO divider"; fail=1 ;;
esac
exit "$fail"
