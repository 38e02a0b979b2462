#!/usr/bin/env bash
# Installs, builds and runs the whole test suite: the Release build (all labels, on 1 and 2
# ranks), then the unit tests again in a Debug build with AddressSanitizer and UBSan.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
source "$root/scripts/env.sh"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" release
(cd "$root/build" && ctest --output-on-failure -j 2 --timeout 900)
# Debian's PETSc is an optimised build; our own code is checked with the sanitizers.
# LeakSanitizer is off: Open MPI's and PETSc's one-time allocations are reported as leaks.
export ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1
CALDERA_TARGETS="$(cd "$root/tests/unit" && ls *.cpp | sed 's/^/unit_/; s/\.cpp$//' | tr '\n' ' ')" \
  "$root/scripts/build.sh" debug-sanitize
(cd "$root/build-asan" && ctest --output-on-failure -j 2 -L unit)
