#!/usr/bin/env bash
# Configures and builds Caldera. Usage: [CALDERA_NATIVE=ON] scripts/build.sh [release|debug-sanitize]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
variant=${1:-release}
case "$variant" in
  # Portable unless CALDERA_NATIVE=ON is in the environment (passed every time, so that a build
  # folder configured native before the portable default does not stay native).
  release) dir=$root/build; flags=(-DCMAKE_BUILD_TYPE=Release "-DCALDERA_NATIVE=${CALDERA_NATIVE:-OFF}") ;;
  # Debug (asserts on) at -O1: the sanitizers stay exact and the tests run in minutes, not hours.
  # One kernel level (CALDERA_NATIVE=ON, which adds no -march in Debug): the levels share their
  # source, which is what the sanitizers check; unflattened there (core/isa_flatten.hpp).
  debug-sanitize) dir=$root/build-asan; flags=(-DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-g -O1" -DCALDERA_SANITIZE=ON -DCALDERA_NATIVE=ON) ;;
  *) echo "scripts/build.sh: unknown variant '$variant' (allowed: release, debug-sanitize)" >&2; exit 2 ;;
esac
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root}  # worktrees of one repository share cache hits
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S "$root" -B "$dir" -G Ninja "${flags[@]}" "${launcher[@]}" > "$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
ninja -C "$dir" ${CALDERA_TARGETS:-}
