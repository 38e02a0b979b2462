#!/usr/bin/env bash
# A restart with a changed scene. The checkpoint keeps the scene it was written for; the restart
# compares key by key.
# 1. A run to t = 0.02 s extended to 0.04 s (time.end, time.frames, a comment, the checkpoint
#    interval): accepted and listed, and its last frame is bit for bit the frame of one run to
#    0.04 s (on 1 rank: on 2 the restored run repartitions, and its halo sums agree to round-off);
#    its summary counts this run's steps, the step it restarted at, and the total, which agree.
# 2. dx and a material's density changed: refused (exit 2) naming both keys and why; the
#    checkpoint is untouched.
# 3. Another frame spacing, and an end before the checkpoint's time: refused, saying what to write.
# usage: bash restart_changes.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
scene() {  # <file> <end> <frames> <directory> [extra line]
  sed -e "s|^time:.*|time: {end: $2, frames: $3, cfl: 0.5, dt_max: 2.0e-4}|" \
      -e "s|^output:.*|output: {directory: $4, checkpoint_every_frames: 1}|" \
      "$src/configs/scenes/sand-pile-2d.yaml" > "$1"
  [ $# -ge 5 ] && echo "$5" >> "$1"
  return 0
}
scene "$work/short.yaml" 0.02 2 "$work/a"
scene "$work/long.yaml" 0.04 4 "$work/ref"
"$caldera" run "$work/short.yaml" > "$work/short.log" 2>&1 || { cat "$work/short.log"; fail "short run: exit $?"; }
"$caldera" run "$work/long.yaml" > "$work/long.log" 2>&1 || { cat "$work/long.log"; fail "reference run: exit $?"; }
sum=$(md5sum < "$work/a/checkpoint.h5")

# 2. Refused, naming each key and why; nothing written.
sed -e 's|dx: 0.005|dx: 0.01|' -e 's|density: 1600|density: 2000|' "$work/short.yaml" > "$work/other.yaml"
"$mpirun" -n 2 "$caldera" restart "$work/other.yaml" -checkpoint "$work/a/checkpoint.h5" > "$work/other.log" 2>&1
code=$?
cat "$work/other.log"
[ $code -eq 2 ] || fail "a restart with another dx and density: exit $code, expected 2"
grep -q 'changed in keys the saved state cannot follow' "$work/other.log" || fail "the refusal does not say why"
grep -q '^  domain.dx: 0.005 -> 0.01: .*grid' "$work/other.log" || fail "the refusal does not name domain.dx"
grep -q '^  materials\[0\].density: 1600 -> 2000: ' "$work/other.log" || fail "the refusal does not name the density"
[ "$(md5sum < "$work/a/checkpoint.h5")" = "$sum" ] || fail "a refused restart changed the checkpoint"

# 3. Another frame spacing (0.05 / 4 = 0.0125 s), and an end before the checkpoint.
refused() {  # <what> <end> <frames> <message>: the restart exits 2 saying <message>
  scene "$work/refused.yaml" "$2" "$3" "$work/a"
  "$caldera" restart "$work/refused.yaml" > "$work/refused.log" 2>&1
  local code=$?
  cat "$work/refused.log"
  [ $code -eq 2 ] && grep -q "$4" "$work/refused.log" || fail "$1: exit $code, or the message does not say what to write"
}
refused "another frame spacing" 0.05 4 'every 0.0125 s; the checkpoint.s run wrote one every 0.01 s.*time.frames 5 with time.end 0.05'
refused "an end before the checkpoint" 0.01 1 'time.end 0.01 s is not after the checkpoint.s time 0.02 s'

# 1. Extended: accepted, listed, and the same frames as one run.
scene "$work/short.yaml" 0.04 4 "$work/a" "# extended to 0.04 s"
sed -i 's|checkpoint_every_frames: 1|checkpoint_every_frames: 2|' "$work/short.yaml"
"$caldera" restart "$work/short.yaml" > "$work/restart.log" 2>&1 || { cat "$work/restart.log"; fail "extended restart: exit $?"; }
grep '^restart:' "$work/restart.log"
grep -q '^restart: the scene changed since the checkpoint: time.end 0.02 -> 0.04; time.frames 2 -> 4; output.checkpoint_every_frames 1 -> 2 (accepted)' \
  "$work/restart.log" || { cat "$work/restart.log"; fail "the accepted changes are not listed"; }
grep -q '^frame 4/4 ' "$work/restart.log" || fail "the restart did not run to frame 4"
# Counts that agree: this run's steps + the step it restarted at = all steps = the one run's steps.
read -r ran at all < <(sed -n 's/^steps \([0-9]*\), particle-steps .*; this run, restarted at step \([0-9]*\) (\([0-9]*\) since t = 0)$/\1 \2 \3/p' "$work/restart.log")
one=$(sed -n 's/^steps \([0-9]*\), particle-steps.*/\1/p' "$work/long.log")
echo "restart: $ran steps from step $at, $all in all; one run: $one"
[ -n "${all:-}" ] && [ $((ran + at)) -eq "$all" ] && [ "$all" -eq "$one" ] || fail "the restart's step counts do not agree"
h5diff -d 0 "$work/a/frame_00004.h5" "$work/ref/frame_00004.h5" /particles /particles > "$work/diff" 2>&1 ||
  { head "$work/diff"; fail "the extended run's frame 4 differs from one run's"; }
for f in 0 1 2 3 4; do grep -q "frame_0000$f.h5" "$work/a/particles.xdmf" || fail "particles.xdmf lacks frame $f"; done
echo PASS
