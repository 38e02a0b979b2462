#!/usr/bin/env bash
# Output folders never mix two runs. A 5-frame run into a folder that holds a 20-frame run (and its
# checkpoint) is exit 2 naming output.directory and --overwrite, and changes nothing there; `check`
# says the same, and with --overwrite says what the run would remove, removing nothing. With
# --overwrite (before or after the scene file; PETSc never sees it), on 2 ranks, the old run's
# frames, index and checkpoint are removed first: the folder holds frames 0-5 alone, the index
# lists those 6, and a file of the user's own is kept. `restart --overwrite` is exit 2.
# usage: bash output_folder.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
out=$work/out
scene() {  # $1 = frames, each 1 ms
  sed -e "s|^time:.*|time: {end: $(awk "BEGIN {print $1 / 1000}"), frames: $1, cfl: 0.4, dt_max: 1.0e-3}|" \
      -e 's|^output:.*|output: {directory: '"$out"', checkpoint_every_frames: 10}|' \
      "$src/configs/scenes/elastic-drop-2d.yaml"
}
frames() { (cd "$out" && ls frame_*.h5 | tr '\n' ' '); }
expected() { for k in $(seq 0 $1); do printf 'frame_%05d.h5 ' $k; done; }
state() { (cd "$out" && md5sum * | md5sum); }

scene 20 > "$work/long.yaml"
scene 5 > "$work/short.yaml"
"$caldera" run "$work/long.yaml" > "$work/long.log" 2>&1 || { cat "$work/long.log"; fail "the 20-frame run failed"; }
echo "my notes" > "$out/notes.txt"
[ "$(frames)" = "$(expected 20)" ] && [ -e "$out/checkpoint.h5" ] || fail "the 20-frame run wrote $(ls "$out")"
before=$(state)

for command in run check; do
  "$caldera" $command "$work/short.yaml" > "$work/$command.log" 2>&1
  rc=$?
  echo "$command into the 20-frame folder: exit $rc: $(grep -m1 error "$work/$command.log")"
  [ $rc -eq 2 ] || fail "$command: exit $rc, expected 2"
  grep -q "short.yaml: output.directory $out holds 21 frame(s) of an earlier run (frame_00000.h5 ... frame_00020.h5)" \
    "$work/$command.log" || fail "$command: the message does not name the folder and its frames"
  grep -q -- "--overwrite" "$work/$command.log" || fail "$command: the message does not name --overwrite"
  [ "$(state)" = "$before" ] || fail "a refused $command changed $out"
done
"$caldera" check "$work/short.yaml" --overwrite > "$work/check-overwrite.log" 2>&1 || fail "check --overwrite: exit $?"
grep -q "run --overwrite will first remove 23 file(s) of an earlier run in $out" "$work/check-overwrite.log" \
  || fail "check --overwrite does not say what the run would remove: $(tail -2 "$work/check-overwrite.log")"
[ "$(state)" = "$before" ] || fail "check --overwrite changed $out"

"$mpirun" -n 2 "$caldera" run --overwrite "$work/short.yaml" > "$work/short.log" 2>&1 || { cat "$work/short.log"; fail "run --overwrite failed"; }
echo "run --overwrite on 2 ranks: $(frames)"
[ "$(frames)" = "$(expected 5)" ] || fail "after run --overwrite the folder holds $(frames)"
[ ! -e "$out/checkpoint.h5" ] || fail "the old run's checkpoint is left"
[ -e "$out/notes.txt" ] || fail "--overwrite removed a file that is not Caldera's"
/usr/bin/python3 - "$out" <<'PY' || fail "the index does not hold the new run alone"
import re, sys
text = open(sys.argv[1] + "/particles.xdmf").read()
times = [float(t) for t in re.findall(r'<Time Value="([^"]+)"', text)]
files = sorted(set(re.findall(r"(frame_\d+\.h5):", text)))
print("index:", len(times), "frames, last t =", times[-1])
assert len(times) == 6 and abs(times[-1] - 0.005) < 1e-12 and files == [f"frame_{k:05d}.h5" for k in range(6)]
PY

"$caldera" run "$work/short.yaml" --overwrite > "$work/again.log" 2>&1 || fail "run with --overwrite after the scene: exit $?"
"$caldera" restart "$work/short.yaml" --overwrite > "$work/restart.log" 2>&1
rc=$?
echo "restart --overwrite: exit $rc: $(head -1 "$work/restart.log")"
[ $rc -eq 2 ] || fail "restart --overwrite: exit $rc, expected 2"
echo PASS
