#!/usr/bin/env bash
# One run per output folder: the run holds <folder>/.caldera.lock (its pid and host) while it
# writes. A second run into the folder, of the same scene or another, is exit 2 naming the holder,
# and writes nothing there (the first run's frames stay its own); after the first run is killed
# with SIGKILL (no clean-up), the next run (--overwrite: the killed run left its frames) takes the
# stale lock over with a note and runs; a run
# that ends normally leaves no lock file.
# usage: bash output_lock.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
out=$work/out
sed -e 's|^time:.*|time: {end: 0.8, frames: 200, cfl: 0.5, dt_max: 2.0e-4}|' \
    -e 's|^output:.*|output: {directory: '"$out"'}|' \
    "$src/configs/scenes/sand-pile-2d.yaml" > "$work/long.yaml"
sed -e 's|^time:.*|time: {end: 0.002, frames: 2, cfl: 0.5, dt_max: 2.0e-4}|' "$work/long.yaml" > "$work/short.yaml"

"$mpirun" -n 2 "$caldera" run "$work/long.yaml" > "$work/first.log" 2>&1 &
mpid=$!
while kill -0 $mpid 2>/dev/null && ! grep -qs '^frame 2/' "$work/first.log"; do sleep 0.05; done
[ -s "$out/.caldera.lock" ] || fail "no lock file while the run writes"
echo "lock: $(cat "$out/.caldera.lock")"
ranks=$(pgrep -P $mpid)
for scene in long short; do
  before=$(ls "$out" | wc -l)
  "$mpirun" -n 2 "$caldera" run "$work/$scene.yaml" > "$work/second.log" 2>&1
  rc=$?
  echo "second run ($scene): exit $rc: $(grep -m1 '^caldera: error' "$work/second.log")"
  [ $rc -eq 2 ] || { cat "$work/second.log"; fail "exit $rc, expected 2"; }
  grep -qE "^caldera: error: output directory $out is in use by another run \(pid [0-9]+ on host " "$work/second.log" \
    || fail "the message does not name the holder"
  grep -qF "($(cat "$out/.caldera.lock"); lock file $out/.caldera.lock)" "$work/second.log" \
    || fail "the message does not give the lock file's holder"
  [ "$(ls "$out" | wc -l)" -ge "$before" ] || fail "the second run removed files"
done
kill -KILL $ranks
wait $mpid 2>/dev/null
[ -s "$out/.caldera.lock" ] || fail "expected the killed run's lock file to stay"
"$mpirun" -n 2 "$caldera" run "$work/short.yaml" --overwrite > "$work/third.log" 2>&1
rc=$?
grep '^caldera' "$work/third.log"
[ $rc -eq 0 ] || { cat "$work/third.log"; fail "exit $rc after a stale lock, expected 0"; }
grep -q "taking over the lock of $out left by a run that ended without releasing it (pid " "$work/third.log" \
  || fail "no note about the stale lock"
[ ! -e "$out/.caldera.lock" ] || fail "the lock file stayed after a normal end"
echo PASS
