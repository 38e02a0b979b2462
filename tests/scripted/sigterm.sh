#!/usr/bin/env bash
# SIGTERM during a 2-rank run gives a checkpoint and the message "stopped by a signal ...
# checkpoint written to ..."; `caldera restart` from the checkpoint finishes the scene. Two deliveries:
#  1. SIGTERM to mpirun. Open MPI 4.1's mpirun does not forward SIGTERM as such (it refuses it in
#     ess_base_forward_signals): it terminates the job, sending SIGTERM to the ranks and SIGKILL
#     odls_base_sigkill_timeout seconds later (default 1 s; a larger value delays the SIGTERM by as
#     much, measured), and mpirun itself then exits 1 whatever the ranks returned. With the default
#     a loaded machine could not always write the stop checkpoint in time; the test sets the
#     timeout to $sigkill_after s, so the ranks have that long. Checked: the message, a complete
#     checkpoint, the restart; mpirun's exit code is printed, not checked.
#  2. SIGTERM to the rank processes (what a batch system does at the time limit): the same, and
#     mpirun's exit code, which is then caldera's, must be 4 (stopped, checkpoint written).
#  2b. SIGTERM twice to the ranks, the second while the stop checkpoint is written or the ranks
#     finalise: still exit 4 and a complete checkpoint (a second signal is only a second request).
#  3. SIGINT to a 1-rank run without mpirun: exit 4 as well.
# usage: bash sigterm.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
frames=200
sigkill_after=5  # s from mpirun's SIGTERM to the ranks to its SIGKILL (case 1)

scene() {  # $1 = case directory
  sed -e 's|^time:.*|time: {end: 0.8, frames: '$frames', cfl: 0.5, dt_max: 2.0e-4}|' \
      -e 's|^output:.*|output: {directory: '"$1/out"', write: false, checkpoint_every_frames: 0}|' \
      "$src/configs/scenes/sand-pile-2d.yaml" > "$1/scene.yaml"
  mkdir -p "$1/out"
}

check_stopped() {  # $1 = case directory
  grep -q 'stopped by a signal at t = .*checkpoint written to '"$1/out/checkpoint.h5" "$1/log" \
    || fail "no 'stopped by a signal ... checkpoint written' message"
  [ -s "$1/out/checkpoint.h5" ] && [ ! -e "$1/out/checkpoint.h5.tmp" ] || fail "no complete checkpoint"
  ! grep -q "frame $frames/$frames" "$1/log" || fail "the run finished before the signal"
  "$mpirun" -n 2 "$caldera" restart "$1/scene.yaml" > "$1/restart.log" 2>&1
  local rc=$?
  echo "restart: exit $rc"
  grep -E 'restarted at|frame '$frames'/|particle-steps' "$1/restart.log"
  [ $rc -eq 0 ] && grep -q 'restarted at' "$1/restart.log" && grep -q "frame $frames/$frames" "$1/restart.log" \
    || { cat "$1/restart.log"; fail "restart did not finish the scene"; }
}

wait_for_frame() {  # $1 = case directory, $2 = pid to watch
  while kill -0 $2 2>/dev/null && ! grep -qs '^frame 2/' "$1/log"; do sleep 0.02; done
}

echo "=== 1. SIGTERM to mpirun"
c=$work/to-mpirun; mkdir -p "$c"; scene "$c"
"$mpirun" --mca odls_base_sigkill_timeout $sigkill_after -n 2 "$caldera" run "$c/scene.yaml" > "$c/log" 2>&1 &
mpid=$!
wait_for_frame "$c" $mpid
kill -TERM $mpid
wait $mpid
mrc=$?
cat "$c/log"
echo "mpirun exit $mrc (not checked: Open MPI 4.1's mpirun returns 1 after a SIGTERM of its own)"
check_stopped "$c"

echo "=== 2. SIGTERM to the ranks"
c=$work/to-ranks; mkdir -p "$c"; scene "$c"
"$mpirun" -n 2 "$caldera" run "$c/scene.yaml" > "$c/log" 2>&1 &
mpid=$!
wait_for_frame "$c" $mpid
ranks=$(pgrep -P $mpid)
echo "ranks: $ranks"
kill -TERM $ranks
wait $mpid
mrc=$?
cat "$c/log"
echo "mpirun exit $mrc"
[ $mrc -eq 4 ] || fail "exit code $mrc, expected 4"
check_stopped "$c"

echo "=== 2b. SIGTERM twice to the ranks (the second one during the stop checkpoint)"
for delay in 0.05 0.3; do
  c=$work/twice$delay; mkdir -p "$c"; scene "$c"
  "$mpirun" -n 2 "$caldera" run "$c/scene.yaml" > "$c/log" 2>&1 &
  mpid=$!
  wait_for_frame "$c" $mpid
  ranks=$(pgrep -P $mpid)
  kill -TERM $ranks
  sleep $delay
  kill -TERM $ranks 2>/dev/null
  wait $mpid
  mrc=$?
  echo "second SIGTERM after $delay s: mpirun exit $mrc"
  [ $mrc -eq 4 ] || { cat "$c/log"; fail "exit code $mrc, expected 4"; }
  grep -q 'stopped by a signal at t = .*checkpoint written to '"$c/out/checkpoint.h5" "$c/log" || fail "no stop message"
  [ -s "$c/out/checkpoint.h5" ] && [ ! -e "$c/out/checkpoint.h5.tmp" ] || fail "no complete checkpoint"
done

echo "=== 3. SIGINT to caldera run directly (no mpirun)"
c=$work/direct; mkdir -p "$c"; scene "$c"
"$caldera" run "$c/scene.yaml" > "$c/log" 2>&1 &
pid=$!
wait_for_frame "$c" $pid
kill -INT $pid
wait $pid
rc=$?
cat "$c/log"
echo "caldera exit $rc"
[ $rc -eq 4 ] || fail "exit code $rc, expected 4"
check_stopped "$c"
echo PASS
