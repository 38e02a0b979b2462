#!/usr/bin/env bash
# Warnings about the initial state (not errors: exit 0), printed once (rank 0) to stderr by both
# `check` and `run`: a body at 900 K with reference_temperature 300 K and expansion_coefficient
# 1e-3 (a 60 % thermal strain), and a wall at a fixed temperature whose layer holds particles (a
# box from the x_lower face: 80 of its 400 particles lie within the 2 cells of the 3-row layer).
# The same scenes at 310 K (1 %) and with the box from the wall plane print no warning.
# usage: bash start_warnings.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
strain_scene() {  # $1 = body temperature
  cat <<EOF
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.02}
time: {end: 1.0e-5, frames: 1, dt_max: 1.0e-5}
effects: [mechanics, heat, thermal_expansion]
materials:
  - {name: steel, model: neo_hookean, density: 8000, youngs_modulus: 1.0e8, poisson_ratio: 0.3,
     specific_heat: 500, conductivity: 40, expansion_coefficient: 1.0e-3, reference_temperature: 300}
bodies:
  - {shape: box, lower: [0.4, 0.4], upper: [0.6, 0.6], material: steel, temperature: $1}
output: {directory: $work/out-strain-$1}
EOF
}
wall_scene() {  # $1 = the box's lower x
  cat <<EOF
dimension: 2
domain: {lower: [0, 0], upper: [1, 1], dx: 0.02}
time: {end: 1.0e-3, frames: 1, dt_max: 1.0e-3}
effects: [heat]
materials:
  - {name: rock, model: neo_hookean, density: 2000, youngs_modulus: 1.0e7, poisson_ratio: 0.3,
     specific_heat: 800, conductivity: 2}
bodies:
  - {shape: box, lower: [$1, 0.2], upper: [$(awk "BEGIN {print $1 + 0.2}"), 0.4], material: rock, temperature: 300}
boundaries: {x_lower: {temperature: 400}}
output: {directory: $work/out-wall-$1}
EOF
}
expect() {  # $1 = scene file, $2 = the warning's text ("" for none)
  for command in check run; do
    local n=1
    [ $command = run ] && n=2
    "$mpirun" -n $n "$caldera" $command "$1" > "$work/log" 2> "$work/err"
    local rc=$?
    [ $rc -eq 0 ] || { cat "$work/err"; fail "$command $(basename "$1") on $n rank(s): exit $rc"; }
    local count
    count=$(grep -c '^caldera: warning: ' "$work/err")
    if [ -z "$2" ]; then
      [ "$count" -eq 0 ] || fail "$command $(basename "$1"): unexpected warning: $(cat "$work/err")"
      echo "$command $(basename "$1"): no warning"
    else
      [ "$count" -eq 1 ] || fail "$command $(basename "$1") on $n rank(s): $count warnings, expected 1: $(cat "$work/err")"
      grep -qF -- "$2" "$work/err" || fail "$command $(basename "$1"): the warning does not say '$2': $(cat "$work/err")"
      ! grep -q 'warning' "$work/log" || fail "the warning went to stdout"
      echo "$command $(basename "$1") ($n rank(s)): $(cut -c1-200 "$work/err")"
    fi
  done
}
strain_scene 900 > "$work/hot.yaml"
strain_scene 310 > "$work/warm.yaml"
wall_scene 0 > "$work/wall.yaml"
wall_scene 0.04 > "$work/clear.yaml"
expect "$work/hot.yaml" "bodies[0]: starts at 900 K, 600 K from material 'steel''s reference_temperature 300 K: with expansion_coefficient 0.001 /K that is a thermal strain of 60 %"
expect "$work/warm.yaml" ""
expect "$work/wall.yaml" "boundaries.x_lower: its temperature 400 K holds the layer of boundaries.cells = 3 node rows, x < 0.04 m, and 80 of 400 particles start inside it"
expect "$work/clear.yaml" ""
echo PASS
