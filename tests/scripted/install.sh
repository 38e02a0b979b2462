#!/usr/bin/env bash
# Install and embed: `cmake --install` of the build tree (the one that built <caldera>) into a
# scratch prefix puts the programs, the library, its headers under include/caldera/, the CMake
# package and caldera.pc there; a program configured fresh with find_package(Caldera) against that
# prefix alone builds, checks a material point's stress and the return mapping, and loads and
# budgets a scene as `caldera check` does; a program built with pkg-config alone runs.
# usage: bash install.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
build=$(cd "$(dirname "$caldera")/.." && pwd)
[ -f "$build/CMakeCache.txt" ] || fail "$build is not the build tree of $caldera"
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" > "$work/install.log" 2>&1 || { cat "$work/install.log"; fail "cmake --install failed"; }
for f in bin/caldera bin/caldera-point lib/libcaldera.a include/caldera/core/types.hpp \
         include/caldera/material/return_mapping.hpp include/caldera/sim/simulation.hpp \
         lib/cmake/Caldera/CalderaConfig.cmake lib/cmake/Caldera/CalderaConfigVersion.cmake \
         lib/cmake/Caldera/CalderaTargets.cmake lib/pkgconfig/caldera.pc; do
  [ -f "$prefix/$f" ] || fail "not installed: $f"
done
[ -z "$(find "$prefix/include" -name '*.cpp')" ] || fail "sources installed as headers"
grep -q "^prefix=$prefix\$" "$prefix/lib/pkgconfig/caldera.pc" || fail "caldera.pc does not name the prefix $prefix"
"$prefix/bin/caldera" --version | grep -q '^caldera [0-9]' || fail "the installed caldera has no --version"
echo "installed into $prefix: $("$prefix/bin/caldera" --version)"

scene=$src/configs/scenes/sand-pile-2d.yaml
start=$(date +%s)
cmake -S "$src/tests/install" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "configuring against the package failed"; }
grep -q "Caldera_DIR:PATH=$prefix/lib/cmake/Caldera" "$work/consumer/CMakeCache.txt" || fail "find_package(Caldera) did not find $prefix"
cmake --build "$work/consumer" > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "building against the package failed"; }
"$work/consumer/consumer" "$scene" > "$work/consumer.out" 2>&1
rc=$?
cat "$work/consumer.out"
[ $rc -eq 0 ] || fail "the consumer exits $rc"
want=$("$caldera" check "$scene" | awk '/^particles:/ {print $2}')
got=$(awk '/^particles/ {print $2}' "$work/consumer.out")
[ -n "$want" ] && [ "$got" = "$want" ] || fail "the consumer counts $got particles, caldera check $want"
echo "find_package consumer: configured, built and run in $(( $(date +%s) - start )) s"

export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
flags=$(pkg-config --cflags --libs caldera) || fail "pkg-config cannot resolve caldera.pc"
c++ -O0 "$src/tests/install/pkgconfig.cpp" $flags -o "$work/pc" > "$work/pc.log" 2>&1 || { cat "$work/pc.log"; fail "building with pkg-config failed"; }
"$work/pc" | grep -q unilateral_quartic || fail "the pkg-config program does not run"
echo "pkg-config program: $("$work/pc")"
echo PASS
