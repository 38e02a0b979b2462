#!/usr/bin/env bash
# PETSc options on a heat scene (the confined heated block, 5 short frames), on 1 and 2 ranks:
#  - valid options (GAMG with its level options, solve-time reports, -log_view) run to exit 0;
#  - an option under Caldera's prefixes that nothing reads (-heat_ksp_tpye, a bare -ksp_type, a
#    misspelt report option) is exit 2 naming it;
#  - a bad type or value, a missing -options_file: exit 2 with one line, no PETSc traceback, no
#    MPI_ABORT; nothing written (no output folder);
#  - a tolerance out of its range (rtol not in (0, 1), atol < 0, max_it <= 0, divtol < 1): exit 2
#    naming the option, nothing written;
#  - a misspelt option that only a solve would read (-heat_ksp_vieww): exit 2 before frame 0 is
#    written (a scratch solve at set-up tells which report options a solve reads);
#  - a solver that cannot work (preonly with Jacobi): exit 3; only frame 0 (the last good frame)
#    is written and no .tmp is left.
# usage: bash petsc_options.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
sed -e 's|^time:.*|time: {end: 0.02, frames: 2, cfl: 0.4, dt_max: 1.0e-3}|' \
    -e 's|^output:.*|output: {directory: '"$work/out"'}|' \
    "$src/configs/scenes/confined-heated-block-2d.yaml" > "$work/scene.yaml"

case_n=0
run() {  # $1 = ranks, $2 = expected exit code, $3 = text stderr must contain, rest = options
  local n=$1 want=$2 text=$3
  shift 3
  case_n=$((case_n + 1))
  rm -rf "$work/out"
  "$mpirun" -n $n "$caldera" run "$work/scene.yaml" "$@" > "$work/log" 2> "$work/err"
  local rc=$?
  echo "[$case_n] np $n $*: exit $rc: $(head -c 300 "$work/err")"
  [ $rc -eq $want ] || { cat "$work/err"; tail "$work/log"; fail "exit $rc, expected $want"; }
  [ -z "$text" ] || grep -qF -- "$text" "$work/err" || fail "stderr does not say '$text'"
  ! grep -qE 'PETSC ERROR|MPI_ABORT|Traceback' "$work/err" "$work/log" || fail "a PETSc traceback or MPI_ABORT was printed"
  if [ $want -eq 2 ]; then
    [ "$(grep -c '^caldera' "$work/err")" -eq 1 ] || fail "expected one line from caldera on stderr"
    [ ! -e "$work/out" ] || fail "a refused run wrote $(ls "$work/out")"
  fi
}

run 1 0 "" -heat_pc_type gamg -heat_mg_levels_ksp_type richardson -heat_ksp_converged_reason -heat_ksp_view_final_residual -log_view
grep -q 'Linear heat_ solve converged' "$work/log" || fail "-heat_ksp_converged_reason printed nothing"
# One report per real solve: the set-up's scratch solve prints nothing.
solves=$(sed -n 's/^heat: \([0-9]*\) solves.*/\1/p' "$work/log")
[ "$(grep -c 'Linear heat_ solve converged' "$work/log")" = "$solves" ] || fail "expected $solves solve reports"
grep -q 'PETSc Performance Summary' "$work/log" || fail "-log_view printed nothing"
run 1 2 "-heat_ksp_tpye" -heat_ksp_tpye gmres
run 1 2 "-ksp_type" -ksp_type gmres
run 1 2 "banana" -heat_ksp_rtol banana
# On 2 ranks (one message, no MPI_ABORT): a bad type, a missing options file, a misspelt option.
for n in 1 2; do
  run $n 2 "Unable to find requested KSP type notakrylov" -heat_ksp_type notakrylov
  run $n 2 "-options_file $work/missing.opts: cannot open it" -options_file "$work/missing.opts"
done
run 2 2 "-heat_pc_tpye" -heat_pc_tpye gamg
# Report options PETSc reads inside the solve, misspelt: refused at set-up, nothing written.
run 1 2 "-heat_ksp_converged_reasn" -heat_ksp_converged_reasn
run 2 2 "-heat_ksp_vieww" -heat_ksp_vieww
# A valid report option (read only inside a solve) beside a misspelt one: the scratch solve that
# recognises it does not open the report's file.
run 2 2 "-heat_ksp_view_solutio (" -heat_ksp_converged_reason ascii:"$work/reason.txt" -heat_ksp_view_solutio
[ ! -e "$work/reason.txt" ] || fail "the set-up's scratch solve wrote the report's file"
# Tolerances out of range: exit 2 naming the option and the range.
for bad in -1 nan 2 1e300 0; do run 1 2 "-heat_ksp_rtol" -heat_ksp_rtol $bad; done
grep -qF "must be in (0, 1)" "$work/err" || fail "no range for -heat_ksp_rtol"
run 2 2 "-heat_ksp_atol -1: must be >= 0" -heat_ksp_atol -1
run 1 2 "-heat_ksp_max_it -5: must be > 0" -heat_ksp_max_it -5
run 1 2 "-heat_ksp_max_it 0: must be > 0" -heat_ksp_max_it 0
run 1 2 "-heat_ksp_divtol" -heat_ksp_divtol 0.5
run 1 0 "" -heat_ksp_rtol 1e-8 -heat_ksp_atol 0 -heat_ksp_max_it 500
for n in 1 2; do
  run $n 3 "preonly" -heat_ksp_type preonly -heat_pc_type jacobi
  [ "$(cd "$work/out" && ls)" = "$(printf 'frame_00000.h5\nparticles.xdmf')" ] || fail "expected only frame 0 written, got: $(ls "$work/out")"
done
echo PASS
