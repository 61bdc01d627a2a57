#!/usr/bin/env bash
# fixel's share of an ELF's .text, two ways:
#   by name:    the bytes of the functions whose demangled names contain `fixel::`
#               (not fixel_scenes, not the firmware's own);
#   with inlined: those plus the instructions of other functions whose line
#               information points into fixel's src/ (fixel code inlined into
#               the caller).
# Usage: bash fixel-size.sh ELF   -> prints "by_name=N inlined=M"
set -euo pipefail
elf="$1"
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/../.." && pwd)/src/"
bin="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"
"$bin/llvm-objdump" -d -l -C --no-print-imm-hex "$elf" | awk -v src="$src" '
  /^[0-9a-f]+ <.*>:$/ {
    name = substr($0, index($0, "<") + 1); sub(/>:$/, "", name)
    fx = (name ~ /(^|[ <(&*])fixel::/) && (name !~ /fixel_scenes|fixel_firmware|^minimal::/)
    infile = 0; next }
  /^; / { f = $2; sub(/:[0-9]+$/, "", f); infile = (index(f, src) == 1); next }
  /^ *[0-9a-f]+: / {
    split($0, parts, "\t"); sub(/^ *[0-9a-f]+: /, "", parts[1]); n = split(parts[1], h, " "); b = 0
    for (i = 1; i <= n; i++) if (h[i] ~ /^[0-9a-f]+$/) b += length(h[i]) / 2
    if (fx) byname += b; else if (infile) inl += b
  }
  END { printf "by_name=%d inlined=%d\n", byname, byname + inl }'
