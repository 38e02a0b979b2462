#!/usr/bin/env bash
# Every symbol an instruction-set kernel object (*.isa.cpp compiled for avx2, avx512) defines for
# the linker must be its own, in namespace caldera::isa_<level> (or an instantiation over one of its
# types). A shared inline function (Eigen, std, Caldera's headers) defined there as well would be a
# weak copy compiled for that level, and the linker may keep it for every caller: the default path
# would then run AVX2 or AVX-512 code on a CPU without it. usage: isa_symbols.sh LEVEL OBJECT...
set -euo pipefail
level=$1; shift
bad=$(nm -C --defined-only "$@" | awk '$2 ~ /^[A-Zuvw]$/' | grep -v "isa_$level" | grep -v " DW\.ref\." || true)
count=$(nm -C --defined-only "$@" | awk '$2 ~ /^[A-Zuvw]$/' | grep -c "isa_$level" || true)
if [ -n "$bad" ]; then
  echo "symbols of the $level kernels that other code could link to:"
  echo "$bad"
  exit 1
fi
[ "$count" -gt 0 ] || { echo "no caldera::isa_$level symbols in $*"; exit 1; }
echo "$count symbols, all in caldera::isa_$level"
