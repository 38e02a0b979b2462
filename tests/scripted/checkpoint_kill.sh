#!/usr/bin/env bash
# A run that checkpoints every frame is killed with SIGKILL (every rank and mpirun) while a
# checkpoint is being written, i.e. while <output>/checkpoint.h5.tmp exists. The previous
# checkpoint.h5 must survive intact: `caldera restart` from it (on 2 ranks, then once more on 1
# rank from a copy) succeeds and finishes the scene. The kill is retried (a fresh run each time) until
# it lands during a write; how each attempt landed is printed.
# usage: bash checkpoint_kill.sh <caldera> <source-dir>
set -u
caldera=$1
src=$2
mpirun=${MPIEXEC:-mpirun}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
frames=40

# The shipped sand pile, shortened: 40 frames of 2 ms, a checkpoint after every frame, no frames written.
make_scene() {  # $1 = output directory
  sed -e 's|^time:.*|time: {end: 0.08, frames: '$frames', cfl: 0.5, dt_max: 2.0e-4}|' \
      -e 's|^output:.*|output: {directory: '"$1"', write: false, checkpoint_every_frames: 1}|' \
      -e 's|^parallel:.*|parallel: {partitioner: metis, rebalance_threshold: 1.1}|' \
      "$src/configs/scenes/sand-pile-2d.yaml"
}

landed=no
for attempt in 1 2 3 4 5 6 7 8; do
  run=$work/attempt$attempt
  mkdir -p "$run/out"
  make_scene "$run/out" > "$run/scene.yaml"
  "$mpirun" -n 2 "$caldera" run "$run/scene.yaml" > "$run/log" 2>&1 &
  mpid=$!
  ckpt=$run/out/checkpoint.h5
  # Arm once a complete checkpoint exists, then kill the moment the next .tmp appears.
  while kill -0 $mpid 2>/dev/null && [ ! -e "$ckpt" ]; do sleep 0.01; done
  while kill -0 $mpid 2>/dev/null && [ ! -e "$ckpt.tmp" ]; do :; done
  ranks=$(pgrep -P $mpid)
  kill -9 $ranks $mpid 2>/dev/null
  wait $mpid 2>/dev/null
  for r in $ranks; do while kill -0 $r 2>/dev/null; do sleep 0.01; done; done
  if [ ! -e "$ckpt" ]; then
    echo "attempt $attempt: the run ended before a checkpoint existed"; cat "$run/log"; exit 1
  fi
  if [ -e "$ckpt.tmp" ]; then
    echo "attempt $attempt: SIGKILL landed during a checkpoint write ($(stat -c %s "$ckpt.tmp") bytes of .tmp left, checkpoint.h5 $(stat -c %s "$ckpt") bytes)"
    landed=yes
    break
  fi
  echo "attempt $attempt: SIGKILL landed after the write (the .tmp was already renamed); retrying"
done
if [ $landed != yes ]; then
  echo "FAIL: the kill never landed during a checkpoint write in 8 attempts"; exit 1
fi
echo "--- log of the killed run (tail)"; tail -n 3 "$run/log"

cp "$ckpt" "$run/previous.h5"
cp "$ckpt.tmp" "$run/interrupted.h5.tmp"
"$mpirun" -n 2 "$caldera" restart "$run/scene.yaml" > "$run/restart.log" 2>&1
rc=$?
echo "--- restart on 2 ranks from the previous checkpoint: exit $rc"
grep -E 'restarted at|frame '$frames'/' "$run/restart.log"
if [ $rc -ne 0 ] || ! grep -q 'restarted at' "$run/restart.log" || ! grep -q "frame $frames/$frames" "$run/restart.log"; then
  echo "FAIL: restart did not finish the scene"; cat "$run/restart.log"; exit 1
fi
"$mpirun" -n 1 "$caldera" restart "$run/scene.yaml" -checkpoint "$run/previous.h5" > "$run/restart1.log" 2>&1
rc=$?
echo "--- restart on 1 rank from a copy of the same checkpoint: exit $rc"
grep -E 'restarted at|frame '$frames'/' "$run/restart1.log"
if [ $rc -ne 0 ] || ! grep -q "frame $frames/$frames" "$run/restart1.log"; then
  echo "FAIL: 1-rank restart did not finish the scene"; cat "$run/restart1.log"; exit 1
fi

# How far the interrupted write got (informational): is the .tmp it left a readable checkpoint?
"$mpirun" -n 1 "$caldera" restart "$run/scene.yaml" -checkpoint "$run/interrupted.h5.tmp" > "$run/tmp.log" 2>&1
rc=$?
if [ $rc -eq 0 ]; then
  echo "the interrupted .tmp is complete: the kill landed after the data, before the rename (fsync/close)"
else
  echo "the interrupted .tmp is refused (exit $rc: $(grep -m1 -o 'error: .*' "$run/tmp.log" | cut -c1-160)): the kill cut the write"
fi
echo PASS
