#!/usr/bin/env bash
# docs/output.md lists every dataset a frame holds. One short step of four scenes that together
# enable every field (2D sand with the volume correction, 2D frozen sand with heat and phase
# change, 2D heat with BDF2 and FLIP, a 3D sand block with heat, phase change and BDF2): every
# dataset of their frames is in the table with the unit (2D or 3D column), dtype and shape the
# frame has, and every row of the table is held by one of the frames (no stale rows).
# usage: bash output_datasets.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
short() {  # $1 = scene, $2 = case name: one frame of one short step, into $work/$2
  sed -e 's|^time:.*|time: {end: 1.0e-5, frames: 1, cfl: 0.5, dt_max: 1.0e-5}|' \
      -e 's|^output:.*|output: {directory: '"$work/$2"'}|' "$1" > "$work/$2.yaml"
}
short "$src/configs/scenes/sand-column-2d.yaml" sand2d
short "$src/configs/scenes/frozen-sand-slump-2d.yaml" frozen2d
sed -e 's|^heat:.*|heat: {integrator: bdf2, transfer: flip}|' "$src/configs/scenes/confined-heated-block-2d.yaml" > "$work/bdf2.in"
grep -q '^heat: {integrator: bdf2' "$work/bdf2.in" || echo 'heat: {integrator: bdf2, transfer: flip}' >> "$work/bdf2.in"
short "$work/bdf2.in" heat2d
cat > "$work/sand3d.in" <<'SCENE'
dimension: 3
domain: {lower: [0, 0, 0], upper: [0.2, 0.2, 0.2], dx: 0.02}
kernel: quadratic
time: {end: 1.0}
effects: [mechanics, gravity, plasticity, heat, phase_change]
materials:
  - {name: ice_sand, model: unilateral_quartic, density: 1600, youngs_modulus: 1.0e6, poisson_ratio: 0.3,
     friction_angle_deg: 30, volume_correction: true, specific_heat: 800, conductivity: 2.0,
     melting_temperature: 273, latent_heat: 2.0e4}
bodies:
  - {shape: box, lower: [0.06, 0.06, 0.06], upper: [0.14, 0.14, 0.14], material: ice_sand, temperature: 280}
heat: {integrator: bdf2}
output: {directory: out}
SCENE
short "$work/sand3d.in" sand3d

for c in sand2d frozen2d heat2d sand3d; do
  "$caldera" run "$work/$c.yaml" > "$work/$c.log" 2>&1 || { cat "$work/$c.log"; fail "$c: exit $?"; }
done
/usr/bin/python3 - "$src/docs/output.md" "$work" <<'PY' || fail "docs/output.md does not match the frames"
import re, sys
import h5py
doc, work = sys.argv[1], sys.argv[2]
rows = {}
for line in open(doc):
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if len(cells) == 7 and re.fullmatch(r"`[a-z_A-Z0-9]+`", cells[0]):
        rows[cells[0].strip("`")] = {"shape": cells[2], "dtype": cells[3],
                                     2: cells[4].strip("`"), 3: cells[5].strip("`")}
assert len(rows) >= 6, f"the dataset table has {len(rows)} rows: is it still there?"
bad, seen = [], set()
for case in ("sand2d", "frozen2d", "heat2d", "sand3d"):
    with h5py.File(f"{work}/{case}/frame_00001.h5", "r") as f:
        D, N, g = int(f.attrs["dimension"]), int(f.attrs["particles"]), f["particles"]
        names = g.attrs["field_names"]
        names = (names.decode() if isinstance(names, bytes) else names).split(",")
        assert sorted(names) == sorted(g.keys()), (case, names, list(g.keys()))
        for name in names:
            d = g[name]
            unit = d.attrs["unit"]
            unit = unit.decode() if isinstance(unit, bytes) else str(unit)
            seen.add(name)
            row = rows.get(name)
            if row is None:
                bad.append(f"{case}: dataset {name} (unit {unit}) is not in docs/output.md")
                continue
            if row[D] != unit:
                bad.append(f"{case}: {name} has unit {unit}, docs/output.md says {row[D]} in {D}D")
            if row["dtype"] != str(d.dtype):
                bad.append(f"{case}: {name} is {d.dtype}, docs/output.md says {row['dtype']}")
            shape = {"N": (N,), "N×D": (N, D), "N×D×D": (N, D, D)}.get(row["shape"])
            if shape != d.shape:
                bad.append(f"{case}: {name} has shape {d.shape}, docs/output.md says {row['shape']}")
        print(f"{case}: {D}D, {N} particles, {len(names)} datasets: {' '.join(names)}")
for name in sorted(set(rows) - seen):
    bad.append(f"docs/output.md lists {name}, which no frame of these scenes holds")
print("\n".join(bad) if bad else f"ok: the {len(rows)} documented datasets are what the frames hold")
sys.exit(1 if bad else 0)
PY
echo PASS
