#!/usr/bin/env bash
# The command line: `caldera --help` is exit 0 with the usage on stdout; an unknown command is
# exit 2 and named; `restart` without a checkpoint is exit 2 naming the checkpoint and creates no
# output folder; an option that nothing uses (-checkpoint given to `run`) is exit 2 naming it.
# `caldera --version` prints the project version and the commit the source tree is at (the build's
# `git describe`), and cmake/version.cmake falls back to "unknown" outside a git checkout.
# usage: bash command_line.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"

"$caldera" --help > "$work/help" 2> "$work/help.err"
rc=$?
echo "--help: exit $rc"
[ $rc -eq 0 ] || fail "--help exit $rc, expected 0"
grep -q '^usage: caldera run' "$work/help" || fail "--help did not print the usage on stdout"
grep -q '4 stopped' "$work/help" || fail "--help does not list exit code 4"

version=$("$caldera" --version)
rc=$?
echo "--version: exit $rc: $version"
[ $rc -eq 0 ] || fail "--version exit $rc, expected 0"
project=$(sed -n 's/^project(Caldera VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
[[ $version == "caldera $project (git "* ]] || fail "--version does not print the version $project"
if head=$(git -C "$src" rev-parse --short=12 HEAD 2> /dev/null); then
  [[ $version == *"$head"* ]] || fail "--version does not name the commit $head (rebuild after a commit)"
fi
mkdir "$work/not-git"
cmake -DSOURCE_DIR="$work/not-git" -DOUTPUT="$work/v.cpp" -DVERSION=9.9 -P "$src/cmake/version.cmake"
grep -q '"caldera 9.9 (git unknown (not a git checkout))"' "$work/v.cpp" || fail "no fallback outside a git checkout: $(cat "$work/v.cpp")"
cmake -DSOURCE_DIR="$work/not-git" -DOUTPUT="$work/v.cpp" -DVERSION=9.9 -DCALDERA_GIT_COMMIT=abc123 -P "$src/cmake/version.cmake"
grep -q '"caldera 9.9 (git abc123)"' "$work/v.cpp" || fail "CALDERA_GIT_COMMIT is not used"

"$caldera" frobnicate scene.yaml > /dev/null 2> "$work/unknown.err"
rc=$?
echo "unknown command: exit $rc: $(head -n1 "$work/unknown.err")"
[ $rc -eq 2 ] || fail "unknown command exit $rc, expected 2"
grep -q "unknown command 'frobnicate'" "$work/unknown.err" || fail "the unknown command is not named"

sed -e 's|^output:.*|output: {directory: '"$work/out"'}|' "$src/configs/scenes/sand-pile-2d.yaml" > "$work/scene.yaml"
"$caldera" restart "$work/scene.yaml" > "$work/restart.log" 2>&1
rc=$?
echo "restart without a checkpoint: exit $rc: $(grep -m1 error "$work/restart.log")"
[ $rc -eq 2 ] || fail "restart without a checkpoint: exit $rc, expected 2"
grep -q "checkpoint $work/out/checkpoint.h5: file does not exist" "$work/restart.log" || fail "the missing checkpoint is not named"
[ ! -e "$work/out" ] || fail "restart without a checkpoint created $work/out"

"$caldera" run "$work/scene.yaml" -checkpoint "$work/elsewhere.h5" > "$work/run.log" 2>&1
rc=$?
echo "run -checkpoint: exit $rc: $(grep -m1 error "$work/run.log")"
[ $rc -eq 2 ] || fail "run with -checkpoint: exit $rc, expected 2"
grep -q -- "-checkpoint" "$work/run.log" || fail "the unused option is not named"
[ ! -e "$work/out" ] || fail "a refused run created $work/out"
echo PASS
