#!/usr/bin/env bash
# Every rank of a run exits with the same code when the failure is one rank's alone (apps/caldera.cpp,
# core/collective.hpp agreeOnExit), and no rank is left waiting. Three real rank-local failures on
# 2 ranks, each rank's own exit code recorded by a wrapper:
#  1. rank 0's standard output is a full device (/dev/full): only rank 0 writes the report of
#     `caldera check`, so only rank 0 fails, after the last collective call; rank 1 would exit 0.
#     Both must exit 1, the message printed once.
#  2. the ranks run in different folders (mpirun -wdir, as on hosts without a shared file system)
#     and rank 1's has no scene.yaml: rank 1 fails where rank 0 goes on into collective calls.
#     Both must exit 2 with rank 1's message, printed once (the scene is read in agreeOnFailure).
#  3. a PETSc option on rank 1's command line alone (MPMD): rank 1's KSPSetFromOptions fails while
#     rank 0 goes on and waits in a collective call rank 1 never makes. No agreement is possible:
#     rank 1 waits its grace (15 s), names itself and calls MPI_Abort with its code, so the job ends
#     with exit 2 instead of hanging.
# Every run has a timeout: a hang fails the test.
# usage: bash exit_agreement.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"

caldera=$(realpath "$caldera")  # the ranks of case 2 run in other folders
mkdir -p "$work/a" "$work/b"
# The elastic drop, no output: `check` reads it, sets it up and measures a few steps (about 3 s).
sed -e 's|^output:.*|output: {write: false}|' "$src/configs/scenes/elastic-drop-2d.yaml" > "$work/a/scene.yaml"
sed -e 's|^output:.*|output: {write: false}|' "$src/configs/scenes/confined-heated-block-2d.yaml" > "$work/a/heat.yaml"

# Each rank runs `bash -c "$rank" <caldera> <args>`: caldera, its exit code written to $work/rc.<rank>.
rank='"$0" "$@"; echo $? > "'"$work"'/rc.$OMPI_COMM_WORLD_RANK"'
full='"$0" "$@" > /dev/full; echo $? > "'"$work"'/rc.$OMPI_COMM_WORLD_RANK"'
codes() { echo "$(cat "$work/rc.0" 2>/dev/null || echo none) $(cat "$work/rc.1" 2>/dev/null || echo none)"; }
# After case N (mpirun's exit code rc): no hang, the ranks' exit codes as expected, the message once.
agreed() {  # <N> <rc> <expected codes> <message pattern>
  echo "mpirun exit $2; the ranks exit $(codes); $(grep -m1 '^caldera' "$work/err$1")"
  [ "$2" -ne 124 ] || fail "the run hung (timeout)"
  [ "$(codes)" = "$3" ] || { cat "$work/err$1"; fail "the ranks exit $(codes), expected $3"; }
  [ "$(grep -c "$4" "$work/err$1")" -eq 1 ] || { cat "$work/err$1"; fail "expected the message once: $4"; }
}

echo "=== 1. rank 0's standard output is /dev/full (caldera check, 2 ranks)"
rm -f "$work"/rc.*
timeout 120 "$mpirun" -n 2 bash -c "$full" "$caldera" check "$work/a/scene.yaml" > "$work/log1" 2> "$work/err1"
agreed 1 $? "1 1" '^caldera: error: cannot write to the standard output'

echo "=== 2. rank 1's folder has no scene.yaml (caldera check, 2 ranks, mpirun -wdir)"
rm -f "$work"/rc.*
timeout 120 "$mpirun" -n 1 -wdir "$work/a" bash -c "$rank" "$caldera" check scene.yaml \
  : -n 1 -wdir "$work/b" bash -c "$rank" "$caldera" check scene.yaml > "$work/log2" 2> "$work/err2"
agreed 2 $? "2 2" '^caldera: error: scene.yaml: cannot read the scene file'
! grep -q '^particles:' "$work/log2" || fail "rank 0 went on with the scene"

echo "=== 3. -heat_ksp_type notakrylov on rank 1's command line alone (caldera check, 2 ranks)"
rm -f "$work"/rc.*
start=$(date +%s)
timeout 180 "$mpirun" -n 1 bash -c "$rank" "$caldera" check "$work/a/heat.yaml" \
  : -n 1 bash -c "$rank" "$caldera" check "$work/a/heat.yaml" -heat_ksp_type notakrylov > "$work/log3" 2> "$work/err3"
rc=$?
elapsed=$(( $(date +%s) - start ))
echo "mpirun exit $rc after $elapsed s; $(grep -m1 '^caldera' "$work/err3")"
[ $rc -ne 124 ] || fail "the run hung (timeout)"
[ $rc -eq 2 ] || { cat "$work/err3"; fail "mpirun exit $rc, expected 2 (rank 1's MPI_Abort with its code)"; }
grep -q '^caldera: \[rank 1\] error: KSPSetFromOptions.*notakrylov' "$work/err3" ||
  { cat "$work/err3"; fail "rank 1 does not name itself and its error"; }
# Open MPI announces the abort in a help text that its daemon sometimes fails to unpack under load
# ("ORTE_ERROR_LOG: Data unpack would read past end of buffer in file .../show_help.c"): then rank
# 1's own exit code, recorded by its wrapper, and the grace it waited show the abort instead.
grep -q 'MPI_ABORT was invoked on rank 1' "$work/err3" ||
  { grep -q 'show_help.c' "$work/err3" && [ "$(cat "$work/rc.1" 2>/dev/null)" = 2 ] && [ "$elapsed" -ge 15 ]; } ||
  { cat "$work/err3"; fail "no MPI_Abort from rank 1 (the ranks exit $(codes))"; }
echo PASS
