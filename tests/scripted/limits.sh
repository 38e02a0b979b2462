#!/usr/bin/env bash
# Scenes at the limits, through the command line (nothing large is allocated):
#  - memory: a scene of 4e8 particles (particles_per_cell 1e6) is exit 2 at `check` with
#    --max-memory 1G, naming the estimate; scenes of 1.2e11 particles or a 1e5^3 grid are exit 2 at
#    once (well within the timeout) against the machine's memory, at `check` and `run`, with
#    nothing written; a bad --max-memory is exit 2; a small scene passes with --max-memory 1G;
#  - write: false with checkpoints into a folder that does not exist: the run creates it (exit 0,
#    a checkpoint, no frames);
#  - caldera-point path: --max-strain 1e308 and a --table whose first row is 1.5abc or 1..0 are
#    exit 2; --output past `ulimit -f` is exit 1 with a message, no .tmp left and the earlier
#    output unchanged.
# usage: bash limits.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"

scene() {  # $1 = file, $2 = body, $3 = output map; $dim and $domain override
  cat > "$1" <<EOF
dimension: ${dim:-2}
domain: ${domain:-"{lower: [0, 0], upper: [20, 20], dx: 0.01}"}
time: {end: 0.01, frames: 1}
effects: [mechanics, gravity]
materials: [{name: m, model: fixed_corotated, density: 1000, youngs_modulus: 1.0e5, poisson_ratio: 0.3}]
bodies: [$2]
output: ${3:-"{directory: $work/out}"}
EOF
}

expect() {  # $1 = exit code, $2 = text the output must contain, rest = command
  local want=$1 text=$2
  shift 2
  timeout 60 "$@" > "$work/log" 2>&1
  local rc=$?
  echo "$*: exit $rc: $(grep -m1 '^caldera' "$work/log" | cut -c1-300)"
  [ $rc -ne 124 ] || fail "timed out (the check hung)"
  [ $rc -eq $want ] || { cat "$work/log"; fail "exit $rc, expected $want"; }
  [ -z "$text" ] || grep -qF -- "$text" "$work/log" || fail "the output lacks '$text'"
}

echo "=== memory"
scene "$work/ppc.yaml" "{shape: box, lower: [0.2, 0.2], upper: [0.4, 0.4], material: m, particles_per_cell: 1000000}"
expect 2 "more than --max-memory 1 GiB" "$caldera" check "$work/ppc.yaml" --max-memory 1G
grep -qE "needs about [0-9.]+ GiB \(4e\+08 particles" "$work/log" || fail "no estimate of 4e8 particles"
expect 2 "--max-memory" "$caldera" check "$work/ppc.yaml" --max-memory lots
# 1.2e11 particles: 2000^2 cells of 173^2 particles each.
scene "$work/huge.yaml" "{shape: box, lower: [0, 0], upper: [20, 20], material: m, particles_per_cell: 29929}"
for command in check run; do
  expect 2 "times the memory of this machine" "$caldera" $command "$work/huge.yaml"
  [ ! -e "$work/out" ] || fail "$command wrote $work/out"
done
dim=3 domain="{lower: [0, 0, 0], upper: [1000, 1000, 1000], dx: 0.01}" \
  scene "$work/grid.yaml" "{shape: box, lower: [0, 0, 0], upper: [1000, 1000, 1000], material: m, particles_per_cell: 1}"
expect 2 "times the memory of this machine" "$caldera" check "$work/grid.yaml"
domain="{lower: [0, 0], upper: [1, 1], dx: 0.01}" \
  scene "$work/small.yaml" "{shape: box, lower: [0.2, 0.2], upper: [0.4, 0.4], material: m}"
expect 0 "memory (estimate)" "$caldera" check "$work/small.yaml" --max-memory 1G
expect 2 "more than --max-memory 1 KiB" "$mpirun" -n 2 "$caldera" run "$work/small.yaml" --max-memory 1K
[ ! -e "$work/out" ] || fail "a refused run wrote $work/out"

echo "=== checkpoints only, into a folder that does not exist"
domain="{lower: [0, 0], upper: [1, 1], dx: 0.02}" \
  scene "$work/ckpt.yaml" "{shape: box, lower: [0.2, 0.2], upper: [0.4, 0.4], material: m}" \
  "{directory: $work/new/folder, write: false, checkpoint_every_frames: 1}"
expect 0 "" "$mpirun" -n 2 "$caldera" run "$work/ckpt.yaml"
[ "$(ls -A "$work/new/folder")" = "checkpoint.h5" ] || fail "expected only checkpoint.h5, got: $(ls -A "$work/new/folder")"

echo "=== caldera-point path"
point=$(dirname "$caldera")/caldera-point
args=(path --model quartic --dim 2 --mu 1e5 --lambda 1e5 --friction-angle-deg 30)
expect 2 "--max-strain 1e+308 is beyond what the model represents" "$point" "${args[@]}" --path uniaxial --max-strain 1e308
for row in 1.5abc 1..0; do
  printf '%s,0,0,1\n' $row > "$work/table.csv"
  expect 2 "table.csv:1: '$row' is not a number" "$point" "${args[@]}" --path table --table "$work/table.csv"
done
expect 2 "needs a finite decimal number" "$point" "${args[@]}" --path shear --max-strain 0x1p3
echo "earlier output" > "$work/path.csv"
(ulimit -f 1; exec "$point" "${args[@]}" --path shear --steps 2000 --output "$work/path.csv") > "$work/log" 2>&1
rc=$?
echo "--output past ulimit -f: exit $rc: $(head -1 "$work/log")"
[ $rc -eq 1 ] || { cat "$work/log"; fail "exit $rc, expected 1"; }
grep -q "writing '$work/path.csv.tmp' failed" "$work/log" || fail "no message naming the file"
[ ! -e "$work/path.csv.tmp" ] || fail "the .tmp was left"
[ "$(cat "$work/path.csv")" = "earlier output" ] || fail "the earlier output was changed"
"$point" "${args[@]}" --path shear --steps 20 --output "$work/path.csv" || fail "a good --output failed"
[ "$(head -c 15 "$work/path.csv")" = "step,strain,ln_" ] && [ ! -e "$work/path.csv.tmp" ] || fail "bad --output"
echo PASS
