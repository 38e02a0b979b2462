#!/usr/bin/env bash
# scripts/study.py end to end on a tiny study (the rotated heat cube at 4 cells, 2 cases of 4
# frames): `run` shows each case's own progress (its frame and an eta from its frame lines) and
# suggests a `report` that, without --doc, writes report.md and figures/ into the study folder and
# nothing into the repository (docs/accuracy.md and the git status unchanged); --doc elsewhere
# writes there. The per-case eta: W / k * (N - k) after frame k of N at caldera's wall time W.
# usage: bash study_run_report.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
py=/usr/bin/python3
repo_state() { (cd "$src" && md5sum docs/accuracy.md && git status --porcelain --ignored docs 2> /dev/null); }
before=$(repo_state)

"$py" - "$src" <<'PY' || fail "case_eta"
import sys
sys.path.insert(0, sys.argv[1] + "/scripts")
import study
got = study.case_eta("frame 2/10  t 0.02  dt 1e-3  steps 20  particles 512  wall 4 s  eta 16 s", 99.0)
assert got == (2, 10, 16.0), got
got = study.case_eta("frame 3/4  t 1", 6.0)  # no wall figure: the case's elapsed time
assert got == (3, 4, 2.0), got
assert study.case_eta("caldera: 3D, 512 particles", 1.0) is None
print("ok: case_eta")
PY

{
  echo "name: tiny-rotated"
  echo "kind: heat_mode_rotated"
  echo "description: two cases of the rotated cube at 4 cells (tests/scripted/study_run_report.sh)"
  echo "cost: step"
  echo "analysis: {T0: 300.0, amplitude: 100.0, decay: 0.5, length: 1.0, angles_deg: [30.0, 20.0, 10.0]}"
  sed -n '/^base:/,/^defaults:/p' "$src/scripts/studies/heat-rotated.yaml" | sed '$d'
  echo "defaults: {cells: 4, ppc: 2, steps: 8, heat.kernel: linear}"
  echo "sweeps:"
  echo "  - name: transfer"
  echo "    product: {heat.transfer: [affine, flip]}"
} > "$work/tiny.yaml"
"$py" "$src/scripts/study.py" run "$work/tiny.yaml" --out "$work/s" --caldera "$caldera" > "$work/run.out" 2> "$work/run.err"
rc=$?
cat "$work/run.out"
[ $rc -eq 0 ] || { cat "$work/run.err"; fail "study.py run: exit $rc"; }
tr '\r' '\n' < "$work/run.err" | grep -E 'case frame [0-9]/4, eta [0-9]+ s' | tail -n 2
tr '\r' '\n' < "$work/run.err" | grep -qE '1/2 .*case frame [1-4]/4, eta [0-9]+ s' || fail "no per-case progress with an eta shown"
grep -qF "scripts/study.py report $work/s (writes $work/s/report.md" "$work/run.out" || fail "run does not say where report writes"

"$py" "$src/scripts/study.py" report "$work/s" > "$work/report.out" 2>&1 || { cat "$work/report.out"; fail "study.py report: exit $?"; }
cat "$work/report.out"
[ -s "$work/s/report.md" ] || fail "report without --doc did not write $work/s/report.md"
grep -q '^## Study `tiny-rotated`' "$work/s/report.md" || fail "report.md lacks the study's section"
ls "$work/s/figures/"*.png > /dev/null 2>&1 || fail "no figures in $work/s/figures"
grep -qF -- "--doc $work/s/report.md" "$work/s/report.md" || fail "the reproduce command does not name the document"
[ "$(repo_state)" = "$before" ] || fail "study.py wrote into the repository: $(repo_state)"

mkdir -p "$work/elsewhere"
"$py" "$src/scripts/study.py" report "$work/s" --doc "$work/elsewhere/r.md" > /dev/null 2>&1 || fail "report --doc: exit $?"
[ -s "$work/elsewhere/r.md" ] && ls "$work/elsewhere/figures/"*.png > /dev/null 2>&1 || fail "report --doc did not write there"
[ "$(repo_state)" = "$before" ] || fail "study.py wrote into the repository"
echo PASS
