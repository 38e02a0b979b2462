#!/usr/bin/env bash
# A write that fails on any rank: every rank agrees, the run exits 1 with a message naming the
# file, no .tmp is left, and the frames and the checkpoint written before stay intact. On 1 and 2
# ranks, two ways:
#  1. disk full: the output folder is a small tmpfs (needs root to mount; skipped with a notice
#     otherwise); the elastic drop fills it after a few frames and a checkpoint.
#     Then checkpoints only (no frames) on a tmpfs that holds one checkpoint but not a second
#     beside it: the second write fails and the first checkpoint stays.
#  2. file too large: `ulimit -f` below one frame's size (EFBIG; caldera ignores SIGXFSZ).
# Every run has a timeout: a hang (a rank waiting in a collective) fails the test.
# usage: bash write_failure.sh <caldera> <source-dir>
set -u
caldera=$1
src=$2
mpirun=${MPIEXEC:-mpirun}
work=$(mktemp -d)
mounted=
cleanup() { [ -z "$mounted" ] || umount "$mounted"; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
py=/usr/bin/python3

scene() {  # $1 = output directory; 3600 particles, ~0.6 MB per frame or checkpoint
  sed -e 's|^time:.*|time: {end: 0.08, frames: 16, cfl: 0.4, dt_max: 1.0e-3}|' \
      -e 's|^output:.*|output: {directory: '"$1"', checkpoint_every_frames: 2}|' \
      "$src/configs/scenes/elastic-drop-2d.yaml"
}

expect_write_failure() {  # $1 = ranks, $2 = case directory, $3 = output directory
  local n=$1 c=$2 out=$3
  # ${limit}: a file-size limit (KiB) on the ranks only (mpirun's own files must not hit it).
  timeout 120 "$mpirun" -n $n bash -c 'ulimit -f '"${limit:-unlimited}"'; exec "$0" "$@"' \
    "$caldera" run "$c/scene.yaml" > "$c/log" 2> "$c/err"
  local rc=$?
  echo "np $n: exit $rc: $(grep -m1 '^caldera' "$c/err" | cut -c1-240)"
  [ $rc -ne 124 ] || fail "the run hung (timeout)"
  [ $rc -eq 1 ] || { cat "$c/err"; fail "exit $rc, expected 1"; }
  grep -qE "^caldera: .*$out/(frame_[0-9]+\.h5|checkpoint\.h5)\.tmp" "$c/err" || fail "the message does not name the file"
  ! ls "$out" | grep -q '\.tmp$' || fail ".tmp left behind: $(ls "$out")"
}

check_intact() {  # $1 = output directory: every frame file and the checkpoint open and hold N rows
  "$py" - "$1" <<'PY' || fail "a file written before the failure is damaged"
import glob, sys, h5py
out = sys.argv[1]
files = sorted(glob.glob(out + "/frame_*.h5")) + glob.glob(out + "/checkpoint.h5")
assert files, "no file written before the failure"
for f in files:
    with h5py.File(f, "r") as h:
        n = int(h.attrs["particles"])
        assert n == 3600 and h["particles/position"].shape == (n, 2), f
        assert (h["particles/id"][:] == range(n)).all(), f
print("intact:", " ".join(f.rsplit("/", 1)[1] for f in files))
PY
}

for n in 1 2; do
  echo "=== disk full, $n rank(s)"
  c=$work/full$n; mkdir -p "$c/out"
  if mount -t tmpfs -o size=3m tmpfs "$c/out" 2>/dev/null; then
    mounted=$c/out
    scene "$c/out" > "$c/scene.yaml"
    expect_write_failure $n "$c" "$c/out"
    [ -e "$c/out/checkpoint.h5" ] || fail "no checkpoint was written before the disk filled"
    check_intact "$c/out"
    umount "$c/out"; mounted=

    echo "=== disk full during a checkpoint, $n rank(s)"
    c=$work/ckpt$n; mkdir -p "$c/out"
    mount -t tmpfs -o size=1200k tmpfs "$c/out" && mounted=$c/out
    scene "$c/out" | sed -e 's|checkpoint_every_frames: 2|write: false, checkpoint_every_frames: 2|' > "$c/scene.yaml"
    expect_write_failure $n "$c" "$c/out"
    grep -q "checkpoint.h5.tmp" "$c/err" || fail "expected the checkpoint write to fail"
    [ "$(ls "$c/out")" = "checkpoint.h5" ] || fail "expected only the first checkpoint, got: $(ls "$c/out")"
    check_intact "$c/out"
    umount "$c/out"; mounted=
  else
    echo "SKIPPED: cannot mount a tmpfs (not root); the ulimit case below still runs"
  fi

  echo "=== file size limit, $n rank(s)"
  c=$work/limit$n; mkdir -p "$c/out"
  scene "$c/out" > "$c/scene.yaml"
  # TCP between the ranks: Open MPI's shared-memory transport sizes a file of its own past the limit.
  OMPI_MCA_btl=self,tcp limit=256 expect_write_failure $n "$c" "$c/out"
  [ "$(ls "$c/out")" = "" ] || fail "files left after a failed first frame: $(ls "$c/out")"
  echo "=== file size limit, $n rank(s), Open MPI's default transports"
  # The shared-memory transport sizes its own file in MPI_Init: caldera ignores SIGXFSZ before it,
  # so that no rank is killed by the signal; the frame write then fails as above.
  c=$work/limitshm$n; mkdir -p "$c/out"
  scene "$c/out" > "$c/scene.yaml"
  limit=256 expect_write_failure $n "$c" "$c/out"
  ! grep -q "signal 25\|File size limit" "$c/err" "$c/log" || fail "a rank was killed by SIGXFSZ"
done
echo PASS
