#!/usr/bin/env bash
# The column-collapse measurement of scripts/study.py (SandCollapse) on synthetic deposits whose
# fronts are known: a wedge (2D) and a cone (quarter, axisymmetric) of height H and foot L, with a
# film one particle thick running 0.3 m beyond the foot and two grains splashed far out. The
# 99.5th-percentile front counts the film (it holds more than 0.5 % of the particles), the
# film-free front must sit where the wedge is one cell thick, L (1 - dx/H), to within a bin and
# the lattice's staircase; the
# percentile top must be as far below H as the shape says (it is biased low on a peaked deposit),
# the surface top H; the packing (volume over the area under the surface) 1, and 2 for particles
# bunched to half their height. Also the
# laws at a few aspect ratios, the wall offset per kernel, where a known motion leaves the mass, and
# when a front stops and how high its deposit is then.
# usage: bash study_sand_deposit.sh <caldera> <source-dir>
set -u
src=$2
/usr/bin/python3 - "$src" <<'PY'
import math, sys
import numpy as np
sys.path.insert(0, sys.argv[1] + "/scripts")
import study

def check(name, got, want, tol):
    print(f"{name}: {got:.5f} (expected {want:.5f} +- {tol:.5f})")
    if not abs(got - want) <= tol:
        print(f"FAIL: {name}")
        sys.exit(1)

dx, s, H, L, off = 0.005, 0.0025, 0.1, 0.4, 0.01
for axisymmetric in (False, True):
    tag = "cone" if axisymmetric else "wedge"
    g = (np.arange(int((L + 0.3) / s)) + 0.5) * s
    z = (np.arange(int(H / s)) + 0.5) * s
    if axisymmetric:
        X, Y, Z = np.meshgrid(g, z, g, indexing="ij")  # y is up
        r, zz = np.hypot(X, Z).ravel(), Y.ravel()
        keep = (zz < H * (1 - r / L)) | ((zz < s) & (r < L + 0.3))
        x = np.column_stack([X.ravel()[keep], zz[keep], Z.ravel()[keep]])
        x = np.vstack([x, [[1.0, 0.001, 1.0], [1.2, 0.001, 0.1]]])
        volume = np.full(len(x), s ** 3)
    else:
        X, Z = np.meshgrid(g, z, indexing="ij")
        r, zz = X.ravel(), Z.ravel()
        keep = (zz < H * (1 - r / L)) | ((zz < s) & (r < L + 0.3))
        x = np.column_stack([r[keep], zz[keep]])
        x = np.vstack([x, [[1.5, 0.001], [2.0, 0.001]]])
        volume = np.full(len(x), s ** 2)
    d = study.deposit(x + off, volume, off, dx, s, axisymmetric)
    film_share = np.mean(zz[keep] < s)
    print(f"{tag}: {len(x)} particles, {100 * film_share:.1f} % in the bottom layer")
    if not d["front"] > L + 0.2:
        print(f"FAIL: {tag}: the percentile front {d['front']:.4f} does not count the film")
        sys.exit(1)
    # within a bin, plus the lattice's staircase: its height is known to a spacing s, its foot to s L/H
    check(f"{tag} front_film", d["front_film"], L * (1 - dx / H), dx + s * L / H)
    # at a thickness of 4 cells instead of one: where the wedge or cone is that thick
    check(f"{tag} front_thick", study.deposit(x + off, volume, off, dx, s, axisymmetric, thickness=4 * dx)["front_thick"],
          L * (1 - 4 * dx / H), dx + s * L / H)
    # the percentile top of a peaked deposit lies below its peak: 0.5 % of the particles are above
    # H (1 - q^(1/2)) in a wedge, H (1 - q^(1/3)) in a cone, q = 0.005 N / N_inside_the_foot
    q = 0.005 * len(x) / np.count_nonzero(r[keep] < L)
    check(f"{tag} top", d["top"], H * (1 - q ** (1 / (3 if axisymmetric else 2))) + s / 2, 2 * s)
    # the surface top: the highest particle of the thick bins plus half a spacing, the peak to a spacing
    check(f"{tag} top_surface", d["top_surface"], H, s)
    # particles spread as their volumes say: packing 1 to the staircase of the lattice's surface
    check(f"{tag} packing", d["packing"], 1.0, 0.1)
    # the same particles bunched twice as close in height (their volumes unchanged) read packing
    # near 2 (less: the half spacing added to each surface, and the film, do not shrink)
    bunched = x.copy()
    bunched[:, 1] *= 0.5
    check(f"{tag} packing bunched", study.deposit(bunched + off, volume, off, dx, s, axisymmetric)["packing"], 1.85, 0.15)

check("plane law a=0.5", study.lube_laws(0.5, False)["runout"], 0.6, 1e-12)
check("plane law a=4", study.lube_laws(4, False)["runout"], 1.9 * 4 ** (2 / 3), 1e-12)
check("plane height a=4", study.lube_laws(4, False)["height"], 4 ** 0.4, 1e-12)
check("plane height a=1", study.lube_laws(1, False)["height"], 1.0, 1e-12)
check("axisymmetric law a=1", study.lube_laws(1, True)["runout"], 1.24, 1e-12)
check("axisymmetric law a=3", study.lube_laws(3, True)["runout"], 1.6 * math.sqrt(3), 1e-12)
check("axisymmetric height a=3", study.lube_laws(3, True)["height"], 0.88 * 3 ** (1 / 6), 1e-12)
for kernel, cells in (("linear", 1), ("quadratic", 2), ("cubic", 3)):
    check(f"wall offset {kernel}", study.wall_offset({"kernel": kernel, "domain": {"dx": 0.01}}), cells * 0.01, 1e-15)
# Where the mass stops: a quarter column of particles (ids shuffled between the frames) whose lowest
# tenth of R0 slides out by 0.3 R0 along the radius, the rest of it still; a quarter of the still
# mass creeps by 0.4 dx (less than half a cell: static), the rest by 0.6 dx (moved).
rng = np.random.default_rng(7)
R0, dxm, n = 0.1, 0.01, 4000
r, phi, y = R0 * np.sqrt(rng.random(n)), 0.5 * math.pi * rng.random(n), 0.1 * rng.random(n)
x0 = np.column_stack([r * np.cos(phi), y, r * np.sin(phi)]) + off
m = rng.uniform(1, 2, n)
base = y < 0.1 * R0
x1 = x0.copy()
x1[base] += 0.3 * R0 * np.column_stack([np.cos(phi), 0 * phi, np.sin(phi)])[base]
creep = np.where(np.arange(n) % 4 == 0, 0.4, 0.6) * dxm
x1[~base, 1] -= creep[~base]
order = rng.permutation(n)
first = {"id": np.arange(n), "position": x0, "mass": m}
last = {"id": np.arange(n)[order], "position": x1[order], "mass": m[order]}
w = study.where_mass_stops(first, last, off, dxm, R0, True)
check("base_slip", w["base_slip"], 0.3, 1e-12)
still = ~base & (np.arange(n) % 4 == 0)
check("static_mass", w["static_mass"], m[still].sum() / m.sum(), 1e-12)
# When the front stops: frames of a block whose front runs out from 0.1 to 0.3 m until t = 0.5 and
# stays, while its height drops from 0.1 to 0.08 m after: the stop is the t = 0.5 frame, the height
# at the stop the block's top then (its highest particle plus half a spacing).
import h5py, os, tempfile
folder, nx, nz = tempfile.mkdtemp(), 80, 20
for k in range(11):
    t = 0.1 * k
    front, height = 0.1 + 0.4 * min(t, 0.5), 0.1 - 0.04 * max(t - 0.5, 0.0)
    X, Z = np.meshgrid((np.arange(nx) + 0.5) / nx * front, (np.arange(nz) + 0.5) / nz * height, indexing="ij")
    with h5py.File(os.path.join(folder, f"frame_{k:05d}.h5"), "w") as h:
        h.attrs["time"] = t
        g = h.create_group("particles")
        g["position"] = np.column_stack([X.ravel(), Z.ravel()]) + off
        g["volume0"] = np.full(nx * nz, s * s)
        g["F"] = np.tile(np.eye(2), (nx * nz, 1, 1))
t_stop, top_stop = study.stopping(folder, off, dx, 2, False)
import shutil; shutil.rmtree(folder)
check("stop time", t_stop, 0.5, 1e-12)
check("height at stop", top_stop, (nz - 0.5) / nz * 0.1 + 0.5 * dx / 2, 1e-12)
check("wall offset cells 1", study.wall_offset({"domain": {"dx": 0.01}, "boundaries": {"cells": 1}}), 0.01, 1e-15)
print("ok")
PY
