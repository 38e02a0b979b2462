#!/usr/bin/env bash
# Configures and builds Caldera. Usage: scripts/build.sh [release|debug-sanitize]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
variant=${1:-release}
case "$variant" in
  release) dir=$root/build; flags=(-DCMAKE_BUILD_TYPE=Release) ;;
  # Debug (asserts on) at -O1: the sanitizers stay exact and the tests run in minutes, not hours.
  debug-sanitize) dir=$root/build-asan; flags=(-DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-g -O1" -DCALDERA_SANITIZE=ON) ;;
  *) echo "scripts/build.sh: unknown variant '$variant' (allowed: release, debug-sanitize)" >&2; exit 2 ;;
esac
cmake -S "$root" -B "$dir" -G Ninja "${flags[@]}" > "$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
ninja -C "$dir" ${CALDERA_TARGETS:-}
