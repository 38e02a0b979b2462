#!/usr/bin/env bash
# The portable binary's kernels at two vector widths (core/isa.hpp): the same scenes run with
# CALDERA_ISA=default (SSE2, 2 doubles) and avx2 (4 doubles, FMA) must give the same last frame to
# round-off: every field to 1e-6 of its largest value. Not bitwise: the AVX2 kernels fuse
# multiply-adds (FMA), the SSE2 ones cannot. Most fields agree to ~1e-12; F and the plastic strain
# of the few particles that reach the yield surface within round-off differ by up to ~1e-7 (one
# level projects them, the other not yet). The
# scenes: the shipped 2D sand slide with plastic heating (P2G, G2P, the return mapping, heat's
# transfers and assembly) and a 3D sand column (the 3D SVD batch). Skipped (77) where this CPU has
# no AVX2 or the build is native. Also: an unknown or unavailable CALDERA_ISA is an input error.
# usage: bash isa_agreement.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"

CALDERA_ISA=sse9 "$caldera" check "$src/configs/scenes/sand-column-2d.yaml" > "$work/bad.log" 2>&1
rc=$?
[ $rc -eq 2 ] && grep -q "CALDERA_ISA=sse9: allowed are" "$work/bad.log" || fail "CALDERA_ISA=sse9: exit $rc, $(cat "$work/bad.log")"

slide() {  # $1 = output directory: the sand slide, 0.05 s in 2 frames
  sed -e 's|^time:.*|time: {end: 0.05, frames: 2, cfl: 0.5, dt_max: 2.0e-4}|' \
      -e 's|^output:.*|output: {directory: '"$1"'}|' "$src/configs/scenes/sand-slide-heating-2d.yaml"
}
column3d() {  # $1 = output directory: a small 3D sand column on the floor collapsing, 40 steps of 1 ms
  cat <<YAML
dimension: 3
domain: {lower: [0, 0, 0], upper: [0.4, 0.4, 0.4], dx: 0.02}
time: {end: 0.04, frames: 2, cfl: 0.5, dt_max: 1.0e-3}
effects: [mechanics, gravity, plasticity]
materials:
  - {name: sand, model: unilateral_quartic, density: 2200, youngs_modulus: 3.537e5, poisson_ratio: 0.3, friction_angle_deg: 30}
bodies:
  - {shape: box, lower: [0.12, 0.04, 0.12], upper: [0.28, 0.3, 0.28], material: sand, particles_per_cell: 8}
boundaries:
  default: {type: separating, friction: 0.5}
output: {directory: $1}
YAML
}

for scene in slide column3d; do
  for isa in default avx2; do
    mkdir -p "$work/$scene-$isa"
    $scene "$work/$scene-$isa/out" > "$work/$scene-$isa/scene.yaml"
    CALDERA_ISA=$isa "$caldera" run "$work/$scene-$isa/scene.yaml" > "$work/$scene-$isa/log" 2>&1
    rc=$?
    if [ $rc -ne 0 ] && grep -q "runs at most" "$work/$scene-$isa/log"; then
      echo "skipped: $(grep -o 'CALDERA_ISA=.*' "$work/$scene-$isa/log")"
      exit 77
    fi
    [ $rc -eq 0 ] || fail "$scene with CALDERA_ISA=$isa: exit $rc: $(tail -5 "$work/$scene-$isa/log")"
    grep -q "rank(s), $isa kernels)" "$work/$scene-$isa/log" || fail "$scene: the summary does not name the $isa kernels"
  done
  # The largest difference of each field relative to the field's largest value; the tolerance is
  # stated in docs/performance.md ("One binary for every node").
  /usr/bin/python3 - "$work/$scene-default/out" "$work/$scene-avx2/out" <<'PY' || fail "$scene: the frames differ beyond round-off"
import glob, os, sys
import h5py, numpy as np
a_dir, b_dir = sys.argv[1:]
last = sorted(f for f in glob.glob(a_dir + "/frame_*.h5"))[-1]
tol, worst, checked = 1e-6, 0.0, 0
with h5py.File(last) as a, h5py.File(os.path.join(b_dir, os.path.basename(last))) as b:
    def visit(name, obj):
        global worst, checked
        if not isinstance(obj, h5py.Dataset) or obj.dtype.kind != "f":
            return
        x, y = obj[()], b[name][()]
        assert x.shape == y.shape, name
        scale = np.max(np.abs(x)) if x.size else 0
        d = np.max(np.abs(x - y)) / scale if scale > 0 else float(np.max(np.abs(y), initial=0))
        worst = max(worst, d); checked += 1
        if d > tol:
            print(f"{os.path.basename(last)} {name}: relative difference {d:.3e} > {tol:.0e}")
            sys.exit(1)
    a.visititems(visit)
assert checked > 0
print(f"{os.path.basename(last)}: {checked} fields, largest relative difference {worst:.2e} (tolerance {tol:.0e})")
PY
done
