#!/usr/bin/env bash
# Installs, builds and runs the whole test suite: the Release build (all labels, on 1 and 2
# ranks), then the unit tests again in a Debug build with AddressSanitizer and UBSan, and the mpi
# tests labelled `leak` there with LeakSanitizer.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
source "$root/scripts/env.sh"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" release
(cd "$root/build" && ctest --output-on-failure -j 2 --timeout 900)
# Debian's PETSc is an optimised build; our own code is checked with the sanitizers.
# The unit tests, LeakSanitizer off...
export ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1
CALDERA_TARGETS="$(cd "$root/tests/unit" && ls *.cpp | sed 's/^/unit_/; s/\.cpp$//' | tr '\n' ' ')" \
  "$root/scripts/build.sh" debug-sanitize
(cd "$root/build-asan" && ctest --output-on-failure -j 2 -L unit)
# ...then the leak stage: the mpi tests labelled `leak` (tests/CMakeLists.txt) with LeakSanitizer on.
# What Open MPI, PMIx, hwloc and libevent keep until exit is suppressed by library (tests/lsan.supp);
# a leak of Caldera's, or of a PETSc object it made, fails the test. Full stacks (the libraries have
# no frame pointers, and Open MPI 4.1 unloads its components before the report, so a one-frame
# stack names no library): the frames below reach libmpi, libopen-rte or libevent.
leak_targets=$(cd "$root/build-asan" && ctest -N -L leak |
  sed -nE 's|^ *Test +#[0-9]+: ([a-z]+)/([a-z_0-9]+)/np[0-9]+$|\1_\2|p' | sort -u | tr '\n' ' ')
[ -n "$leak_targets" ] || { echo "scripts/test.sh: no test labelled leak" >&2; exit 1; }  # else ninja builds all
CALDERA_TARGETS="$leak_targets" "$root/scripts/build.sh" debug-sanitize
export ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0 LSAN_OPTIONS=suppressions=$root/tests/lsan.supp
(cd "$root/build-asan" && ctest --output-on-failure -j 2 -L leak)
