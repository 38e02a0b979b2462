#!/usr/bin/env bash
# `caldera check` refuses what `run` refuses, and its step estimate is what run then takes.
# 1. Every scene in configs/scenes and the complete example of docs/scene.md pass check, and run
#    (cut to about three of its first steps) takes within one step of what check estimated for
#    the cut scene.
# 2. What run refuses before its first step, check refuses with the same message: a body behind a
#    wall plane, a misspelt PETSc option, an option only a solve reads.
# 3. At a constant step the estimate is exact: 0.01 s at dt_max 3e-4 s is 34 steps (33 + 1 closing).
# usage: bash check_is_run.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
py=/usr/bin/python3
mkdir -p "$work/scenes"
cp "$src"/configs/scenes/* "$work/scenes/"
awk '/^```yaml/{inb=1;buf="";next} /^```/{if(inb && buf ~ /dimension:/ && buf ~ /bodies:/) {n++; printf "%s", buf > (dir "/docs-example-" n ".yaml")}; inb=0}
     inb{buf=buf $0 "\n"}' dir="$work/scenes" "$src/docs/scene.md"
ls "$work"/scenes/docs-example-1.yaml > /dev/null || fail "no complete example found in docs/scene.md"

# rewrite <in> <out> <python statements on the YAML tree `s`>
rewrite() { "$py" -c 'import sys, yaml
s = yaml.safe_load(open(sys.argv[1]))
exec(sys.argv[3])
yaml.safe_dump(s, open(sys.argv[2], "w"))' "$@"; }
estimate() { sed -n 's/^run estimate: the first step is \([^ ]*\) s, so about \([0-9]*\) steps.*/\1 \2/p' "$1"; }

for scene in "$work"/scenes/*.yaml; do
  name=$(basename "$scene" .yaml)
  "$caldera" check "$scene" > "$work/$name.check" 2>&1 || { cat "$work/$name.check"; fail "$name: check exit $?"; }
  read -r dt steps < <(estimate "$work/$name.check")
  [ -n "${steps:-}" ] || { cat "$work/$name.check"; fail "$name: check printed no run estimate"; }
  # About three first steps, into the scratch folder.
  rewrite "$scene" "$work/scenes/$name.cut" \
    "s['time'].update(end=3 * $dt, frames=1); s['output'] = dict(s.get('output', {}), directory='$work/out-cut-$name')"
  mv "$work/scenes/$name.cut" "$work/scenes/$name.cut.yaml"
  "$caldera" check "$work/scenes/$name.cut.yaml" > "$work/$name.cut.check" 2>&1 || { cat "$work/$name.cut.check"; fail "$name (cut): check exit $?"; }
  read -r _ expected < <(estimate "$work/$name.cut.check")
  "$caldera" run "$work/scenes/$name.cut.yaml" > "$work/$name.run" 2>&1 || { cat "$work/$name.run"; fail "$name: run exit $?"; }
  taken=$(sed -n 's/^wall time .* s (this run, after set-up); \([0-9]*\) steps over.*/\1/p' "$work/$name.run")
  echo "$name: first step $dt s, about $steps steps to the end; cut to 3 steps: check $expected, run $taken"
  [ -n "$taken" ] && [ $((taken - expected)) -le 1 ] && [ $((expected - taken)) -le 1 ] ||
    fail "$name: check estimated $expected steps for the cut scene, run took ${taken:-?}"
  rm "$work/scenes/$name.cut.yaml"
done

# 2. Refused alike. The docs example with its sand box on the floor (y = 0, inside the wall layer):
rewrite "$work/scenes/docs-example-1.yaml" "$work/behind.yaml" \
  "s['bodies'][0]['lower'][1] = 0.0; s['output']['directory'] = '$work/out-behind'"
refused_alike() {  # <what> <scene> [options]: check and run both exit 2 with the same error line
  local what=$1 scene=$2
  shift 2
  "$caldera" check "$scene" "$@" > "$work/c.log" 2>&1; local c=$?
  "$caldera" run "$scene" "$@" > "$work/r.log" 2>&1; local r=$?
  local ce re
  ce=$(grep 'error' "$work/c.log")
  re=$(grep 'error' "$work/r.log")
  echo "$what: check exit $c, run exit $r: $ce"
  [ $c -eq 2 ] && [ $r -eq 2 ] && [ -n "$ce" ] && [ "$ce" = "$re" ] ||
    { cat "$work/c.log" "$work/r.log"; fail "$what: check and run do not refuse alike"; }
}
refused_alike "body behind a wall plane" "$work/behind.yaml"
grep -q 'particles start behind a wall plane' "$work/c.log" || fail "the wall-plane message is not the one run gives"
rewrite "$src/configs/scenes/default.yaml" "$work/default.yaml" "s['output']['directory'] = '$work/out-default'"
refused_alike "misspelt option" "$work/default.yaml" -heat_ksp_rtoll 1e-3
grep -q -- '-heat_ksp_rtoll' "$work/c.log" || fail "check does not name the misspelt option"
refused_alike "bad option value" "$work/default.yaml" -heat_ksp_rtol -1
[ ! -e "$work/out-default" ] && [ ! -e "$work/out-behind" ] || fail "a refused check or run left an output folder"

# 3. Exact at a constant step.
rewrite "$src/configs/scenes/sand-pile-2d.yaml" "$work/pile.yaml" \
  "s['time'] = dict(end=0.01, frames=1, cfl=0.5, dt_max=3.0e-4); s['output']['directory'] = '$work/out-pile'"
"$caldera" check "$work/pile.yaml" > "$work/pile.check" 2>&1 || { cat "$work/pile.check"; fail "pile: check exit $?"; }
grep -q '^run estimate: the first step is 0.0003 s, so about 34 steps to t = 0.01 s; [0-9]* steps measured' "$work/pile.check" ||
  { cat "$work/pile.check"; fail "check does not estimate 34 steps of 3e-4 s for 0.01 s"; }
echo PASS
