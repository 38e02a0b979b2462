#!/usr/bin/env bash
# The frame line shows the frame's typical (median) step and its smallest, not the last step that
# only closes the frame; the summary adds the wall time and the smallest, mean and largest step.
# A frame of 0.01 s at dt_max 3e-4 s is 33 steps of 3e-4 and one closing step of 1e-4: the line
# says dt 0.0003 (min 0.0003) (it said 0.0001 before), the summary 34 steps, min 0.0003, mean
# 0.01 / 34 = 0.0002941, max 0.0003. With --progress, a progress line inside the frame; the energy
# line of the summary.
# usage: bash console_lines.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
sed -e 's|^time:.*|time: {end: 0.01, frames: 1, cfl: 0.5, dt_max: 3.0e-4}|' \
    -e 's|^output:.*|output: {directory: '"$work/out"'}|' "$src/configs/scenes/sand-pile-2d.yaml" > "$work/scene.yaml"
"$mpirun" -n 2 "$caldera" run "$work/scene.yaml" --progress 1e-6 > "$work/log" 2>&1 || { cat "$work/log"; fail "run: exit $?"; }
grep -E '^frame|^wall time|^energy' "$work/log"
# --progress 1e-6: a progress line after every step but the frame's last (rank 0's alone).
[ "$(grep -cE '^  \.\.\. t [0-9.e-]+ \(frame 1/1, [0-9.]+%\)  dt 0\.0003  steps [0-9]+  wall [0-9.e-]+ s  eta [0-9.e-]+ s$' "$work/log")" -eq 33 ] ||
  { grep -F '  ...' "$work/log" | head -3; fail "not one progress line per step inside the frame"; }
# The energy line: sand on a sticky floor dissipates, it never gains energy (kinetic + elastic +
# potential at the end <= at the start), and it starts at rest, unstrained.
awk '/^energy \(J\/m\): / {
       gsub(/[,;]/, " ");
       n = 0; for (i = 1; i <= NF; ++i) if ($i == "kinetic" || $i == "elastic" || $i == "potential") e[n++] = $(i + 1);
       start = e[0] + e[1] + e[2]; end = e[3] + e[4] + e[5];
       ok = n == 6 && e[0] == 0 && e[1] == 0 && e[2] > 0 && end <= start && e[3] > 0 }
     END { exit !ok }' "$work/log" || fail "the energy line is missing or shows energy gained"
grep -qE '^frame 1/1  t 0\.01  dt 0\.0003 \(min 0\.0003\)  steps 34 ' "$work/log" || fail "the frame line does not show the typical and smallest step"
grep -qE '^wall time [0-9.e+-]+ s \(this run, after set-up\); 34 steps over 0\.01 s: dt min 0\.0003, mean 0\.0002941, max 0\.0003 s' \
  "$work/log" || fail "the summary lacks the wall time and step sizes"
echo PASS
