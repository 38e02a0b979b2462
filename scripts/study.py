#!/usr/bin/python3
"""Accuracy-versus-cost studies for Caldera.

A study (scripts/studies/<name>.yaml) is a base scene plus sweeps of settings. Every case is one
`caldera run` of a generated scene in its own folder; its error is computed here from the last
output frame, its cost is the wall time of the process. Results go to CSV, PNG plots and a
markdown report with the Pareto front (for a target error, the cheapest settings).

  scripts/study.py run scripts/studies/heat.yaml [--ranks N] [--out DIR] [--caldera PATH]
  scripts/study.py report DIR [DIR ...] [--doc FILE] [--figures DIR] [--update]
                                      # writes DIR/report.md and DIR/figures (the first DIR) unless
                                      # --doc names the document (figures: beside it, in figures/);
                                      # --update: replace these studies in the doc, keep the others
  scripts/study.py report-all [--ranks N] [--caldera PATH]   # run every default study, write docs/accuracy.md
  scripts/study.py list scripts/studies/heat.yaml           # the cases, without running them
  scripts/study.py scene scripts/studies/heat.yaml 3 DIR    # case 3's scene (and particle file) in DIR

Resumable: a case whose folder holds a result.json for the same settings and base scene is not
rerun; delete the folder (or pass --force) to rerun it; --reanalyse recomputes its measurements from
the kept frames.
The default study folder is output/studies/<name>.

Study file keys:
  name, kind (heat_mode | heat_mode_rotated | sand_collapse), description
  base:      the scene (a YAML mapping, as in docs/scene.md); output is set by the runner
  analysis:  parameters of the kind (see HeatMode / SandCollapse below)
  defaults:  settings applied to every case (same keys as sweeps)
  sweeps:    list of {name, product: {key: [values]}, cases: [{key: value}], set: {key: value}}
             `product` is the cartesian product; `cases` are listed cases; `set` applies to both.
Setting keys: a dotted path into the scene (`domain.dx`, `kernel`, `heat.integrator`,
`time.cfl`, `materials.0.model`; the value null removes the key), or one of the runner's own keys:
  ppc        particles per cell per axis (n: n^dimension per cell)
  steps      heat: number of time steps to the end time (heat.dt = end / steps)
  cells      heat_mode_rotated: cells across the body (dx = length / cells)
  petsc      PETSc options passed on the command line, e.g. "-heat_ksp_rtol 1e-6 -heat_pc_type gamg"
"""
import argparse
import copy
import csv
import hashlib
import json
import math
import os
import queue
import re
import shutil
import subprocess
import sys
import threading
import time

import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_STUDIES = ["scripts/studies/heat.yaml", "scripts/studies/heat-rotated.yaml", "scripts/studies/sand.yaml",
                   "scripts/studies/sand-aspect.yaml", "scripts/studies/sand-aspect-3d.yaml",
                   "scripts/studies/sand-stiffness.yaml", "scripts/studies/sand-setup.yaml",
                   "scripts/studies/sand-dt.yaml"]
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMP_NUM_THREADS": "1"}
RUNNER_KEYS = ("ppc", "steps", "petsc", "H0", "cells")  # read by the runner, not scene keys


# ----------------------------------------------------------------------------------------------
# Study definition and cases

def load_study(path):
    with open(path) as f:
        study = yaml.safe_load(f)
    for key in ("name", "kind", "base", "sweeps"):
        if key not in study:
            sys.exit(f"{path}: missing key '{key}'")
    if study["kind"] not in KINDS:
        sys.exit(f"{path}: kind must be one of {sorted(KINDS)}, got {study['kind']}")
    study["path"] = path
    return study


def expand_cases(study):
    """Every case: {'settings': {...}, 'sweep': name}; identical settings are one case."""
    defaults = study.get("defaults", {}) or {}
    out, seen = [], {}
    for sweep in study["sweeps"]:
        fixed = dict(defaults)
        fixed.update(sweep.get("set", {}) or {})
        combos = []
        product = sweep.get("product", {}) or {}
        if product:
            keys = list(product)
            grids = [[]]
            for k in keys:
                grids = [g + [(k, v)] for g in grids for v in product[k]]
            combos += [dict(g) for g in grids]
        combos += [dict(c) for c in (sweep.get("cases", []) or [])]
        if not combos:
            combos = [{}]
        for c in combos:
            settings = dict(fixed)
            settings.update(c)
            key = case_id(settings)
            if key in seen:
                seen[key]["sweeps"].append(sweep["name"])
                continue
            case = {"id": key, "settings": settings, "sweeps": [sweep["name"]]}
            seen[key] = case
            out.append(case)
    return out


def fmt_value(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def case_id(settings):
    """A readable, stable folder name: short key=value pairs plus a hash of all settings."""
    text = json.dumps(settings, sort_keys=True, default=str)
    digest = hashlib.sha1(text.encode()).hexdigest()[:8]
    parts = []
    for k in sorted(settings):
        short = k.split(".")[-1]
        v = re.sub(r"[^A-Za-z0-9.+-]+", "", fmt_value(settings[k]).replace(" ", ""))[:18]
        parts.append(f"{short}{v}")
    name = "_".join(parts)[:80]
    return f"{name}_{digest}" if name else digest


def set_path(scene, dotted, value):
    keys = dotted.split(".")
    node = scene
    for k in keys[:-1]:
        if isinstance(node, list):
            node = node[int(k)]
        else:
            node = node.setdefault(k, {})
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    elif value is None:  # null removes the key (e.g. friction_angle_deg when alpha replaces it)
        node.pop(last, None)
    else:
        node[last] = value


def label(settings, varying, defaults=None):
    """The settings that vary in the study; with defaults, only those that differ from them."""
    keys = [k for k in varying if k in settings and (defaults is None or k not in defaults
                                                         or fmt_value(defaults[k]) != fmt_value(settings[k]))]
    return ", ".join(f"{k.split('.')[-1]}={fmt_value(settings[k])}" for k in keys) or "defaults"


# ----------------------------------------------------------------------------------------------
# Kinds: scene generation and error analysis

def read_last_frame(folder):
    import h5py
    frames = sorted(f for f in os.listdir(folder) if re.fullmatch(r"frame_\d+\.h5", f))
    if not frames:
        raise RuntimeError(f"no frame in {folder}")
    first, last = frames[0], frames[-1]
    out = {}
    for tag, name in (("first", first), ("last", last)):
        with h5py.File(os.path.join(folder, name), "r") as h:
            g = h["particles"]
            out[tag] = {k: g[k][...] for k in g.keys()}
            out[tag]["time"] = float(h.attrs["time"])
    return out


class HeatMode:
    """A decaying cosine mode in an insulated body [0, L]^D: theta = T0 + A prod cos(pi x_a / L)
    exp(-D pi^2 kappa t / (rho c L^2)). Heat only; particles are written to a CSV (a lattice of
    ppc^D per cell with the mode's temperature). Error: relative L2 over particles of theta - T0
    against the analytic mode at the last frame's time.
    analysis: {T0, amplitude, decay} (decay: the fraction D pi^2 kappa t / (rho c L^2) at the end)."""

    @staticmethod
    def scene(study, settings, folder):
        scene = copy.deepcopy(study["base"])
        for k, v in settings.items():
            if k not in RUNNER_KEYS:
                set_path(scene, k, v)
        a = study.get("analysis", {})
        D = scene["dimension"]
        dx = float(scene["domain"]["dx"])
        mat = scene["materials"][0]
        rho, c, kappa = float(mat["density"]), float(mat["specific_heat"]), float(mat["conductivity"])
        L = float(a.get("length", 1.0))
        t_end = float(a.get("decay", 0.5)) * rho * c * L * L / (D * math.pi ** 2 * kappa)
        steps = int(settings.get("steps", 32))
        scene["time"] = dict(scene.get("time", {}), end=t_end, frames=1, dt_max=t_end / steps,
                             dt_min=min(1e-12, t_end / steps))
        scene.setdefault("heat", {})["dt"] = t_end / steps
        n = int(settings.get("ppc", 2))
        cells = int(round(L / dx))
        s = dx / n
        axis = (np.arange(cells * n) + 0.5) * s
        grids = np.meshgrid(*([axis] * D), indexing="ij")
        x = np.stack([g.ravel() for g in grids], axis=1)
        T0, A = float(a.get("T0", 300.0)), float(a.get("amplitude", 100.0))
        theta = T0 + A * np.prod(np.cos(math.pi * x / L), axis=1)
        volume = s ** D
        cols = ["x", "y", "z"][:D] + ["temperature", "mass", "volume"]
        data = np.column_stack([x, theta, np.full(len(x), rho * volume), np.full(len(x), volume)])
        np.savetxt(os.path.join(folder, "particles.csv"), data, delimiter=",", header=",".join(cols),
                   comments="", fmt="%.17g")
        scene["bodies"] = [{"shape": "file", "path": "particles.csv", "material": mat["name"]}]  # temperature: the file column
        return scene, {"t_end": t_end, "particles": len(x)}

    @staticmethod
    def analyse(study, settings, folder, scene):
        a = study.get("analysis", {})
        D = scene["dimension"]
        mat = scene["materials"][0]
        rho, c, kappa = float(mat["density"]), float(mat["specific_heat"]), float(mat["conductivity"])
        L = float(a.get("length", 1.0))
        T0, A = float(a.get("T0", 300.0)), float(a.get("amplitude", 100.0))
        f = read_last_frame(folder)["last"]
        x, theta, t = f["position"], f["temperature"], f["time"]
        exact = A * np.prod(np.cos(math.pi * x / L), axis=1) * math.exp(-D * math.pi ** 2 * kappa * t / (rho * c * L * L))
        err = float(np.sqrt(np.sum((theta - T0 - exact) ** 2) / np.sum(exact ** 2)))
        return {"error": err, "time": t, "energy_drift": float(abs(np.sum(theta - T0)) / (A * len(theta)))}


class SandCollapse:
    """A granular column collapses against the back wall(s) onto the floor. analysis.geometry:
    `plane` (2D: a column L0 x H0 against the x_lower wall) or `axisymmetric` (3D: a quarter of a
    cylinder of radius R0 = L0 and height H0 (along y, against gravity) in the corner of the slip
    walls x_lower and z_lower, which are its symmetry planes; the particles are written to
    particles.csv). The body starts
    on the wall planes (wall_offset). a = H0/L0.
    Measured at the last frame (r: distance from the back wall, or from the axis):
      front  the 99.5th percentile of r plus half a particle spacing (single splashed grains do not count);
      front_film  the outer edge of the furthest bin (width dx; the innermost quarter disk in 3D has
             radius 2 dx) whose deposit height, the binned
             current volume sum V0 det F over the bin's area, is at least one cell: a film thinner
             than a cell does not count. This is what the laws compare to (Lube et al. measured the
             deposit's visible edge, not scattered grains), within dx;
      top    the 99.5th percentile of the height plus half a particle spacing, which lies below the
             peak of a peaked deposit (0.5 % of a wedge's particles are above 0.93 of its height,
             of a cone's above 0.83); top_surface the highest surface of a bin at least a cell
             thick (its highest particle plus half a spacing), which the laws compare to (Lube et
             al.'s H_inf is the deposit's height at the wall or the axis). Not the binned volume:
             particles can bunch while det F stays 1, and then the volume over-reads the height
             (packing: the particles' volume over the area or volume under the bins' surfaces, 1
             when they are spread as their volumes say; 1.29 at a = 8 in 2D).
      front_thick  as front_film, at a thickness of L0/20 instead of a cell: the same threshold at
             every resolution (front_film's is a cell, so it reads thinner films on finer grids).
    run-out (L_inf - L0)/L0 and height H_inf/L0 from each; against Lube et al. 2005 (plane) or 2004
    (axisymmetric), see lube_laws. Also det F of the deposit (volume-weighted mean and minimum),
    the speed at the end and the stop time: when the front first came within 1 % of its final
    value (from every written frame), in units of sqrt(H0/g); height_at_stop, the surface top over L0
    at that frame, and settling, what the surface top lost after it (over L0). Where the mass stops, from each
    particle's way from the first frame to the last: static_mass, the mass fraction that moved less
    than half a cell; base_slip, the mean outward move over L0 of the mass that started in the
    lowest L0/10 above the floor plane (a layer of the same thickness at every resolution).
    The error used for the Pareto front is the relative deviation of the (99.5th percentile)
    run-out from the study's reference case (the finest settings).
    analysis: {L0, H0, geometry (default plane), reference: {settings}, validation (true: the
    report is a table against the laws per sweep, see validation_section, not a Pareto front)}."""

    @staticmethod
    def scene(study, settings, folder):
        scene = copy.deepcopy(study["base"])
        for k, v in settings.items():
            if k not in RUNNER_KEYS:
                set_path(scene, k, v)
        a = study["analysis"]
        D = scene["dimension"]
        dx = float(scene["domain"]["dx"])
        off = wall_offset(scene)
        L0, H0 = float(a["L0"]), float(settings.get("H0", a["H0"]))
        n = int(settings.get("ppc", 2))
        body = dict(scene["bodies"][0])
        extra = {"offset": off, "L0": L0}
        if a.get("geometry", "plane") == "axisymmetric":
            if D != 3:
                sys.exit(f"{study['path']}: analysis.geometry axisymmetric needs dimension 3")
            s = dx / n
            r_axis = (np.arange(int(math.ceil(L0 / s))) + 0.5) * s
            z_axis = (np.arange(int(round(H0 / s))) + 0.5) * s
            X, Y, Z = np.meshgrid(r_axis, z_axis, r_axis, indexing="ij")  # y is up (gravity)
            inside = np.hypot(X, Z) < L0
            x = np.column_stack([X[inside], Y[inside], Z[inside]]) + off
            np.savetxt(os.path.join(folder, "particles.csv"), x, delimiter=",", header="x,y,z",
                       comments="", fmt="%.10g")  # lattice points: exact to 1e-10 m
            for k in ("shape", "lower", "upper", "center", "radius"):
                body.pop(k, None)
            body.update({"shape": "file", "path": "particles.csv", "particles_per_cell": n ** 3})
            extra["particles_written"] = int(len(x))
        else:
            if D != 2:
                sys.exit(f"{study['path']}: analysis.geometry plane needs dimension 2")
            body.update({"shape": "box", "lower": [off, off], "upper": [off + L0, off + H0],
                         "particles_per_cell": n ** 2})
        scene["bodies"] = [body]
        return scene, extra

    @staticmethod
    def analyse(study, settings, folder, scene):
        a = study["analysis"]
        dx = float(scene["domain"]["dx"])
        off = wall_offset(scene)
        L0, H0 = float(a["L0"]), float(settings.get("H0", a["H0"]))
        n = int(settings.get("ppc", 2))
        axisymmetric = a.get("geometry", "plane") == "axisymmetric"
        frames = read_last_frame(folder)
        last = frames["last"]
        d = deposit(last["position"], last["volume0"] * np.linalg.det(last["F"]), off, dx, dx / n, axisymmetric,
                    thickness=0.05 * L0)
        ratio = H0 / L0
        law = lube_laws(ratio, axisymmetric)
        m0, m1 = float(np.sum(frames["first"]["mass"])), float(np.sum(frames["last"]["mass"]))
        J = np.linalg.det(last["F"])
        out = {"L0": L0, "runout": (d["front"] - L0) / L0, "runout_film": (d["front_film"] - L0) / L0,
               "runout_thick": (d["front_thick"] - L0) / L0,
               "height": d["top"] / L0, "height_surface": d["top_surface"] / L0, "packing": d["packing"],
               "lube_runout": law["runout"], "lube_height": law["height"],
               "lube_source": law["source"], "lube_regime": law["regime"],
               "mass_balance": (m1 - m0) / m0,
               "det_F_mean": float(np.sum(last["volume0"] * J) / np.sum(last["volume0"])),
               "det_F_min": float(np.min(J)),
               "max_speed_end": float(np.max(np.linalg.norm(last["velocity"], axis=1))), "time": last["time"]}
        out["lube_deviation"] = (out["runout"] - law["runout"]) / law["runout"]
        for k in ("runout", "runout_film"):
            out[k + "_ratio"] = out[k] / law["runout"]
        for k in ("height", "height_surface"):
            out[k + "_ratio"] = out[k] / law["height"]
        out.update(where_mass_stops(frames["first"], last, off, dx, L0, axisymmetric))
        stop = stopping(folder, off, dx, n, axisymmetric)
        if stop is not None:  # None once the run's middle frames are deleted (a reanalysis)
            out["stop_time"] = stop[0] / math.sqrt(H0 / 9.81)
            out["height_at_stop"] = stop[1] / L0
            out["settling"] = (stop[1] - d["top_surface"]) / L0
        return out


def wall_offset(scene):
    """The wall planes' distance from the domain faces (docs/scene.md, boundaries): cells - 1 cells,
    at least one, with the layer `boundaries.cells` or the kernel's support."""
    support = {"linear": 2, "quadratic": 3, "cubic": 4}[scene.get("kernel", "quadratic")]
    cells = int((scene.get("boundaries", {}) or {}).get("cells", support))
    return max(cells - 1, 1) * float(scene["domain"]["dx"])


def radius_height(x, off, axisymmetric):
    """Distance from the back wall (2D) or the axis (3D: the line where the x_lower and z_lower wall
    planes meet), and height above the floor plane; y is up, as gravity."""
    r = np.hypot(x[:, 0] - off, x[:, 2] - off) if axisymmetric else x[:, 0] - off
    return r, x[:, 1] - off


def deposit(x, volume, off, dx, spacing, axisymmetric, thickness=None):
    """Fronts and tops of a deposit (see SandCollapse): x the particle positions, volume their
    current volumes, off the wall planes' distance from the faces, spacing the particle spacing;
    front_thick, with a thickness given, the film-free front at that thickness instead of a cell's."""
    r, z = radius_height(x, off, axisymmetric)
    edges = np.arange(int(math.ceil(max(float(np.max(r)), 0.0) / dx)) + 2) * dx
    if axisymmetric:  # the innermost quarter disk of radius dx holds only ~3 particle columns at 2x2x2
        edges = np.delete(edges, 1)
    v, _ = np.histogram(r, bins=edges, weights=volume)
    area = 0.25 * math.pi * (edges[1:] ** 2 - edges[:-1] ** 2) if axisymmetric else dx
    h = v / area
    thick = np.nonzero(h >= dx)[0]
    which = np.clip(np.searchsorted(edges, r, side="right") - 1, 0, len(edges) - 2)
    surface = np.zeros(len(edges) - 1)
    np.maximum.at(surface, which, z + 0.5 * spacing)
    extra = {}
    if thickness is not None:
        thick_enough = np.nonzero(h >= thickness)[0]
        extra["front_thick"] = float(edges[thick_enough[-1] + 1]) if len(thick_enough) else 0.0
    return extra | {"front": float(np.percentile(r, 99.5)) + 0.5 * spacing,
            "front_film": float(edges[thick[-1] + 1]) if len(thick) else 0.0,
            "top": float(np.percentile(z, 99.5)) + 0.5 * spacing,
            "top_surface": float(np.max(surface[thick])) if len(thick) else float(np.max(surface)),
            "packing": float(np.sum(volume) / np.sum(surface * area))}


def lube_laws(a, axisymmetric):
    """Run-out and final height of the scaling laws at aspect ratio a.
    Plane (quasi-2D, Lube et al. 2005, Phys. Rev. E 72, 041301): (L_inf - L0)/L0 = 1.2 a for
    a < 1.8, 1.9 a^(2/3) beyond; H_inf/L0 = a for a < 1.15, a^(2/5) beyond.
    Axisymmetric (Lube et al. 2004, J. Fluid Mech. 508, 175): (R_inf - R0)/R0 = 1.24 a for a < 1.7,
    1.6 a^(1/2) beyond; H_inf/R0 = a for a < 0.74, 0.88 a^(1/6) beyond (its large-a law; the
    paper fits it for a > 1.7, so between 0.74 and 1.7 it is an extrapolation)."""
    if axisymmetric:
        runout, regime = (1.24 * a, "a < 1.7") if a < 1.7 else (1.6 * math.sqrt(a), "a > 1.7")
        height = a if a < 0.74 else 0.88 * a ** (1.0 / 6.0)
        return {"runout": runout, "height": height, "regime": regime, "source": "Lube et al. 2004"}
    runout, regime = (1.2 * a, "a < 1.8") if a < 1.8 else (1.9 * a ** (2.0 / 3.0), "a > 1.8")
    height = a if a < 1.15 else a ** 0.4
    return {"runout": runout, "height": height, "regime": regime, "source": "Lube et al. 2005"}


def where_mass_stops(first, last, off, dx, L0, axisymmetric):
    """static_mass and base_slip of SandCollapse, of the particles in both frames (by id)."""
    _, a, b = np.intersect1d(first["id"], last["id"], assume_unique=True, return_indices=True)
    x0, x1, m = first["position"][a], last["position"][b], first["mass"][a]
    r0, z0 = radius_height(x0, off, axisymmetric)
    r1, _ = radius_height(x1, off, axisymmetric)
    moved = np.linalg.norm(x1 - x0, axis=1)
    base = z0 < 0.1 * L0
    return {"static_mass": float(np.sum(m[moved < 0.5 * dx]) / np.sum(m)),
            "base_slip": float(np.average(r1[base] - r0[base], weights=m[base]) / L0)}


def stopping(folder, off, dx, n, axisymmetric):
    """When the front stopped and what the deposit's height did after: the first frame time at which
    the 99.5th-percentile front is within 1 % of its final value, and the surface top (deposit's
    top_surface) at that frame, from every written frame (None with fewer than three frames)."""
    import h5py
    names = sorted(f for f in os.listdir(folder) if re.fullmatch(r"frame_\d+\.h5", f))
    if len(names) < 3:
        return None
    series = []
    for name in names:
        with h5py.File(os.path.join(folder, name), "r") as h:
            g = h["particles"]
            x = g["position"][...]
            r, _ = radius_height(x, off, axisymmetric)
            top = deposit(x, g["volume0"][...] * np.linalg.det(g["F"][...]), off, dx, dx / n, axisymmetric)["top_surface"]
            series.append((float(h.attrs["time"]), float(np.percentile(r, 99.5)), top))
    final = series[-1][1]
    return next((t, top) for t, f, top in series if abs(f - final) <= 0.01 * final)


class HeatModeRotated:
    """An insulated cube of side L, rotated so that no face is a grid face, holding its slowest
    cosine mode theta = T0 + A prod cos(pi xi_a / L) (xi: body coordinates) that decays at
    lambda = D pi^2 kappa / (rho c L^2). Setting `cells` (cells across the body) sets dx = L / cells;
    `ppc` particles per cell per axis on a lattice of the body. Written: 4 frames. Measured: the
    mode amplitude a(t) = sum m phi theta' / sum m phi^2 at frames 1 and 4, the decay rate between
    them (frame 1, a quarter of the run, so a transfer's one-time projection at the first step is
    not counted as decay) and its relative error against lambda (negative: too slow); the relative
    L2 error at the end; lumped_fe: the rate error of lumped linear FE on a grid-aligned cube with
    the same cells (its eigenvalue 2 (1 - cos(pi/cells)) / dx^2 per axis), for comparison.
    analysis: {T0, amplitude, decay, length, angles_deg: [about z, about y, about x]}."""

    @staticmethod
    def frame_of(folder, which):
        import h5py
        frames = sorted(f for f in os.listdir(folder) if re.fullmatch(r"frame_\d+\.h5", f))
        with h5py.File(os.path.join(folder, frames[which]), "r") as h:
            g = h["particles"]
            return {k: g[k][...] for k in g.keys()}, float(h.attrs["time"])

    @staticmethod
    def rotation(a):
        z, y, x = (math.radians(v) for v in a.get("angles_deg", [30.0, 20.0, 10.0]))
        Rz = np.array([[math.cos(z), -math.sin(z), 0], [math.sin(z), math.cos(z), 0], [0, 0, 1]])
        Ry = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
        Rx = np.array([[1, 0, 0], [0, math.cos(x), -math.sin(x)], [0, math.sin(x), math.cos(x)]])
        return Rz @ Ry @ Rx

    @staticmethod
    def scene(study, settings, folder):
        scene = copy.deepcopy(study["base"])
        for k, v in settings.items():
            if k not in RUNNER_KEYS:
                set_path(scene, k, v)
        a = study.get("analysis", {})
        D = 3
        L = float(a.get("length", 1.0))
        cells = int(settings.get("cells", 8))
        dx = L / cells
        mat = scene["materials"][0]
        rho, c, kappa = float(mat["density"]), float(mat["specific_heat"]), float(mat["conductivity"])
        rate = D * math.pi ** 2 * kappa / (rho * c * L * L)
        t_end = float(a.get("decay", 0.5)) / rate
        steps = int(settings.get("steps", 32))
        scene["dimension"] = D
        half = dx * math.ceil(0.5 * math.sqrt(3) * L / dx + 4)  # circumradius plus a margin, whole cells
        scene["domain"] = {"lower": [-half] * 3, "upper": [half] * 3, "dx": dx}
        scene["time"] = dict(scene.get("time", {}), end=t_end, frames=4, dt_max=t_end / steps,
                             dt_min=min(1e-12, t_end / steps))
        scene.setdefault("heat", {})["dt"] = t_end / steps
        n = int(settings.get("ppc", 2))
        s = dx / n
        axis = (np.arange(cells * n) + 0.5) * s
        xi = np.stack([g.ravel() for g in np.meshgrid(axis, axis, axis, indexing="ij")], axis=1)
        x = (xi - 0.5 * L) @ HeatModeRotated.rotation(a).T
        T0, A = float(a.get("T0", 300.0)), float(a.get("amplitude", 100.0))
        theta = T0 + A * np.prod(np.cos(math.pi * xi / L), axis=1)
        volume = s ** D
        data = np.column_stack([x, theta, np.full(len(x), rho * volume), np.full(len(x), volume)])
        np.savetxt(os.path.join(folder, "particles.csv"), data, delimiter=",",
                   header="x,y,z,temperature,mass,volume", comments="", fmt="%.17g")
        scene["bodies"] = [{"shape": "file", "path": "particles.csv", "material": mat["name"]}]  # temperature: the file column
        return scene, {"t_end": t_end, "particles": len(x)}

    @staticmethod
    def analyse(study, settings, folder, scene):
        a = study.get("analysis", {})
        L = float(a.get("length", 1.0))
        cells = int(settings.get("cells", 8))
        mat = scene["materials"][0]
        rho, c, kappa = float(mat["density"]), float(mat["specific_heat"]), float(mat["conductivity"])
        rate = 3 * math.pi ** 2 * kappa / (rho * c * L * L)
        T0, A = float(a.get("T0", 300.0)), float(a.get("amplitude", 100.0))
        R = HeatModeRotated.rotation(a)
        amp = []
        for which in (1, -1):
            f, t = HeatModeRotated.frame_of(folder, which)
            xi = f["position"] @ R + 0.5 * L
            phi = np.prod(np.cos(math.pi * xi / L), axis=1)
            m = f["mass"]
            amp.append((t, float(np.sum(m * phi * (f["temperature"] - T0)) / np.sum(m * phi * phi)), f, phi))
        (t1, a1, _, _), (t2, a2, f, phi) = amp
        measured = math.log(a1 / a2) / (t2 - t1)
        exact = A * phi * math.exp(-rate * t2)
        err = float(np.sqrt(np.sum((f["temperature"] - T0 - exact) ** 2) / np.sum(exact ** 2)))
        fe = 2 * cells ** 2 * (1 - math.cos(math.pi / cells)) / math.pi ** 2
        return {"error": abs(measured / rate - 1), "rate_error": measured / rate - 1, "l2_error": err,
                "lumped_fe_rate_error": fe - 1, "time": t2,
                "min": float(np.min(f["temperature"])), "max": float(np.max(f["temperature"]))}


KINDS = {"heat_mode": HeatMode, "heat_mode_rotated": HeatModeRotated, "sand_collapse": SandCollapse}


# ----------------------------------------------------------------------------------------------
# Running

SUMMARY = re.compile(r"steps (\d+), particle-steps (\d+), particle-steps/s ([0-9.eE+-]+) \((\d+) rank")
NEWTON = re.compile(r"^implicit: \d+ solves .*?Newton (\d+) .*?Krylov (\d+) .*?(\d+) retries", re.M)


def caldera_path(arg):
    candidates = [arg] if arg else []
    candidates += [os.environ.get("CALDERA", ""), os.path.join(ROOT, "build/apps/caldera")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    sys.exit("caldera not found: build it (scripts/build.sh) or pass --caldera PATH / set CALDERA")


def progress(done, total, text, case=""):
    """One status line on stderr: the study's cases done, the running case's own progress."""
    width = 30
    filled = int(width * done / max(total, 1))
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total}  {case:<36} {text[:48]:<48}")
    sys.stderr.flush()
    if done == total:
        sys.stderr.write("\n")


FRAME_LINE, FRAME_WALL = re.compile(r"^frame (\d+)/(\d+)\b"), re.compile(r"\bwall ([0-9.eE+-]+) s\b")


def case_eta(line, elapsed):
    """The running case's time left from its own frame lines only (the study's other cases differ
    too much in cost to say anything about this one): after frame k of N at caldera's wall time W
    (since its set-up ended; the case's elapsed time if the line has none), W / k * (N - k).
    Returns (k, N, seconds left) for a frame line, None for any other line."""
    m = FRAME_LINE.match(line)
    if not m:
        return None
    k, n = int(m.group(1)), int(m.group(2))
    w = FRAME_WALL.search(line)
    wall = float(w.group(1)) if w else elapsed
    return k, n, wall / max(k, 1) * (n - k)


def run_caldera(cmd, env, err, show=None):
    """Runs one case's caldera, stderr to the file `err`; returns (exit code, stdout). While it
    runs, show(status) gets the case's progress every second: its last frame and its own eta,
    counted down between frames."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err, text=True, env=env, cwd=ROOT, bufsize=1)
    lines, lines_in = [], queue.Queue()
    threading.Thread(target=lambda: [lines_in.put(l) for l in proc.stdout] + [lines_in.put(None)], daemon=True).start()
    t0, last = time.perf_counter(), None  # last: (k, N, eta, when)
    while True:
        try:
            line = lines_in.get(timeout=1.0)
        except queue.Empty:  # nothing new: refresh the clock
            line = ""
        if line is None:
            break
        now = time.perf_counter()
        if line:
            lines.append(line)
            eta = case_eta(line, now - t0)
            if eta:
                last = eta + (now,)
        if show:
            show(f"case {now - t0:.0f} s, no frame yet" if last is None else
                 f"case frame {last[0]}/{last[1]}, eta {max(0.0, last[2] - (now - last[3])):.0f} s")
    return proc.wait(), "".join(lines)


def run_case(study, case, out, caldera, ranks, force, reanalyse=False, progress_of=None):
    kind = KINDS[study["kind"]]
    folder = os.path.join(out, "cases", case["id"])
    result_path = os.path.join(folder, "result.json")
    if os.path.exists(result_path) and not force:
        with open(result_path) as f:
            old = json.load(f)
        same = json.loads(json.dumps({"settings": case["settings"], "base": study["base"]}, default=str))
        if (old.get("settings"), old.get("base")) == (same["settings"], same["base"]) and old.get("ranks") == ranks:
            old["sweeps"] = case["sweeps"]
            if "particles" not in old and os.path.exists(os.path.join(folder, "log.txt")):
                with open(os.path.join(folder, "log.txt")) as f:
                    m = re.search(r"caldera: \dD, (\d+) particles", f.read())
                if m:
                    old["particles"] = int(m.group(1))
            if reanalyse and old.get("exit_code") == 0:  # the analysis again, from the kept frames
                with open(os.path.join(folder, "scene.yaml")) as f:
                    old.update(kind.analyse(study, case["settings"], folder, yaml.safe_load(f)))
                with open(result_path, "w") as f:
                    json.dump(old, f, indent=1, default=str)
            return old, True
    if os.path.isdir(folder):
        shutil.rmtree(folder)
    os.makedirs(folder)
    scene, extra = kind.scene(study, case["settings"], folder)
    scene["output"] = {"directory": folder, "write": True}
    scene_path = os.path.join(folder, "scene.yaml")
    with open(scene_path, "w") as f:
        f.write(f"# generated by scripts/study.py for study '{study['name']}', case {case['id']}\n")
        yaml.safe_dump(scene, f, sort_keys=False, default_flow_style=None)
    cmd = [] if ranks == 1 else ["mpiexec", "-n", str(ranks)]
    cmd += [caldera, "run", scene_path] + str(case["settings"].get("petsc", "")).split()
    env = dict(os.environ, **MPI_ENV)
    t0 = time.perf_counter()
    with open(os.path.join(folder, "stderr.txt"), "w+") as err:  # a file: a full pipe would block caldera
        returncode, stdout = run_caldera(cmd, env, err, progress_of)
        err.seek(0)
        stderr = err.read()
    os.remove(os.path.join(folder, "stderr.txt"))
    wall = time.perf_counter() - t0
    with open(os.path.join(folder, "log.txt"), "w") as f:
        f.write(" ".join(cmd) + "\n" + stdout + stderr)
    result = {"id": case["id"], "settings": case["settings"], "base": study["base"], "sweeps": case["sweeps"], "ranks": ranks,
              "wall_seconds": wall, "exit_code": returncode, "command": " ".join(cmd)}
    result.update(extra)
    m = re.search(r"caldera: \dD, (\d+) particles", stdout)
    if m:
        result["particles"] = int(m.group(1))
    m = SUMMARY.search(stdout)
    if m:
        result.update(steps=int(m.group(1)), particle_steps=int(m.group(2)), particle_steps_per_s=float(m.group(3)))
    m = NEWTON.search(stdout)
    if m:  # the implicit integrator's solves
        result.update(newton=int(m.group(1)), krylov=int(m.group(2)), retries=int(m.group(3)))
    if returncode == 0:
        try:
            result.update(kind.analyse(study, case["settings"], folder, scene))
        except Exception as e:  # a broken frame is a failed case, not a crashed study
            result.update(exit_code=-1, failure=f"analysis: {e}")
    else:
        result["failure"] = (stderr.strip().splitlines() or ["?"])[-1]
    for frame in os.listdir(folder):  # keep the last frame only (the study folder stays small)
        if re.fullmatch(r"frame_\d+\.h5", frame) and frame != max(
                f for f in os.listdir(folder) if re.fullmatch(r"frame_\d+\.h5", f)) and frame != "frame_00000.h5":
            os.remove(os.path.join(folder, frame))
    with open(result_path, "w") as f:
        json.dump(result, f, indent=1, default=str)
    return result, False


def run_study(path, out, caldera, ranks, force, reanalyse=False):
    study = load_study(path)
    out = out or os.path.join(ROOT, "output", "studies", study["name"])
    os.makedirs(out, exist_ok=True)
    shutil.copy(path, os.path.join(out, "study.yaml"))
    cases = expand_cases(study)
    results = []
    print(f"study {study['name']}: {len(cases)} cases, {ranks} rank(s), folder {out}")
    for i, case in enumerate(cases):
        progress(i, len(cases), case["id"])
        r, reused = run_case(study, case, out, caldera, ranks, force, reanalyse,
                             lambda status: progress(i, len(cases), case["id"], status))
        results.append(r)
        if r.get("exit_code") != 0:
            sys.stderr.write(f"\ncase {case['id']} failed: {r.get('failure')}\n")
    progress(len(cases), len(cases), "done")
    write_results(study, results, out)
    return out


# ----------------------------------------------------------------------------------------------
# Results, plots, report

def write_results(study, results, out):
    keys = sorted({k for r in results for k in r["settings"]})
    metrics = ["error", "wall_seconds", "particles", "steps", "particle_steps_per_s"]
    extra = sorted({k for r in results for k in r if k not in metrics + ["settings", "sweeps", "id", "command"]})
    with open(os.path.join(out, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "sweeps"] + keys + metrics + extra)
        for r in results:
            w.writerow([r["id"], "+".join(r["sweeps"])] + [r["settings"].get(k, "") for k in keys] +
                       [r.get(k, "") for k in metrics + extra])
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(results, f, indent=1, default=str)


def load_results(out):
    with open(os.path.join(out, "results.json")) as f:
        results = json.load(f)
    study = load_study(os.path.join(out, "study.yaml"))
    if study["kind"] == "sand_collapse":
        add_reference_error(study, results)
    return study, results


def add_reference_error(study, results):
    ref_settings = study["analysis"].get("reference")
    ref = None
    for r in results:
        if r.get("exit_code") == 0 and ref_settings and all(
                str(r["settings"].get(k)) == str(v) for k, v in ref_settings.items()):
            ref = r
    if ref is None:  # fall back to the most expensive successful case
        ok = [r for r in results if r.get("exit_code") == 0]
        ref = max(ok, key=lambda r: r["wall_seconds"]) if ok else None
    for r in results:
        r["is_reference"] = r is ref
        if ref is not None and r.get("exit_code") == 0 and r is not ref:
            r["error"] = abs(r["runout"] - ref["runout"]) / abs(ref["runout"])
    return ref


def step_seconds(r):
    """Seconds spent stepping (caldera's stage timers without output), from its summary line."""
    if r.get("particle_steps") and r.get("particle_steps_per_s"):
        return r["particle_steps"] / r["particle_steps_per_s"]
    return float("nan")


COST = {"wall": lambda r: r["wall_seconds"], "step": lambda r: step_seconds(r)}
COST_NAME = {"wall": "process wall time", "step": "stepping time (caldera's stage timers, no start-up or output)"}


def cost_of(study):
    return COST[study.get("cost", "wall")]


def pareto(results, cost=COST["wall"]):
    ok = sorted([r for r in results if r.get("exit_code") == 0 and r.get("error") is not None
                 and math.isfinite(r["error"]) and math.isfinite(cost(r))], key=lambda r: (cost(r), r["error"]))
    front, best = [], math.inf
    for r in ok:
        if r["error"] < best:
            front.append(r)
            best = r["error"]
    return front


def excluded(study, r):
    """The reason a case is kept out of the Pareto front and guidance (study key guidance_exclude:
    [{match: {key: value}, reason: text}]), or None."""
    for e in study.get("guidance_exclude", []) or []:
        if all(fmt_value(r["settings"].get(k)) == fmt_value(v) for k, v in e["match"].items()):
            return e.get("reason", "excluded")
    return None


def trusted(study, results):
    return [r for r in results if not excluded(study, r)]


def varying_keys(results):
    keys = sorted({k for r in results for k in r["settings"]})
    return [k for k in keys if len({fmt_value(r["settings"].get(k)) for r in results}) > 1]


def plot_study(study, results, figures, out=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(figures, exist_ok=True)
    ok = [r for r in results if r.get("exit_code") == 0 and r.get("error") not in (None, 0)]
    sweeps = []
    for r in ok:
        for s in r["sweeps"]:
            if s not in sweeps:
                sweeps.append(s)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    markers = "osD^v<>ph*"
    front = [r for r in pareto(trusted(study, results), cost_of(study)) if r.get("error")]
    for ax, xkey, xlabel in ((axes[0], lambda r: r["wall_seconds"], "process wall time per case, s"),
                             (axes[1], step_seconds, "stepping time per case, s (caldera stage timers)")):
        for i, s in enumerate(sweeps):
            rs = [r for r in ok if r["sweeps"][0] == s]
            if rs:
                ax.loglog([xkey(r) for r in rs], [r["error"] for r in rs], markers[i % len(markers)], label=s, alpha=0.8)
        if front and ((ax is axes[0]) == (study.get("cost", "wall") == "wall")):
            ax.loglog([xkey(r) for r in front], [r["error"] for r in front], "k-", lw=1, label="Pareto front")
        ax.set_xlabel(xlabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel({"heat_mode": "relative L2 error vs analytic",
                        "heat_mode_rotated": "|decay-rate error|"}.get(study["kind"], "run-out deviation from the reference case"))
    (axes[0] if study.get("cost", "wall") == "wall" else axes[1]).legend(fontsize=8)
    fig.suptitle(f"{study['name']}: error against cost (loaded 2-core machine)")
    fig.tight_layout()
    paths = [os.path.join(figures, f"{study['name']}-error-vs-time.png")]
    fig.savefig(paths[0], dpi=110)
    plt.close(fig)
    if study["kind"] == "sand_collapse":
        fig, ax = plt.subplots(figsize=(7, 5))
        okr = [r for r in results if r.get("exit_code") == 0]
        for i, s in enumerate(sweeps):
            rs = [r for r in okr if r["sweeps"][0] == s]
            ax.semilogx([r["wall_seconds"] for r in rs], [r["runout"] for r in rs], markers[i % len(markers)], label=s)
        if okr:
            lube = okr[0]["lube_runout"]
            ax.axhspan(0.85 * lube, 1.15 * lube, color="0.85", label="Lube et al. 2005 ±15 %")
            ax.axhline(lube, color="k", lw=1)
        ax.set_xlabel("wall time per case, s")
        ax.set_ylabel("run-out (L∞ − L0)/L0")
        ax.set_title(f"{study['name']}: run-out against wall time")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        paths.append(os.path.join(figures, f"{study['name']}-runout-vs-time.png"))
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
        if out and sweeps:  # final deposits of the first sweep (resolution)
            rs = [r for r in okr if r["sweeps"][0] == sweeps[0]]
            fig, axes = plt.subplots(len(rs), 1, figsize=(7, 1.2 * len(rs) + 0.6), sharex=True, squeeze=False)
            dflt = study.get("defaults", {}) or {}
            for ax, r in zip(axes[:, 0], rs):
                try:
                    f = read_last_frame(os.path.join(out, "cases", r["id"]))
                except Exception:
                    continue
                x0, x1 = f["first"]["position"], f["last"]["position"]
                ax.scatter(x0[:, 0], x0[:, 1], s=0.3, c="0.8", rasterized=True)
                ax.scatter(x1[:, 0], x1[:, 1], s=0.3, c="C1", rasterized=True)
                ax.set_aspect("equal")
                ax.set_ylim(0, 0.25)
                ax.text(0.99, 0.85, label(r["settings"], varying_keys(results), dflt) +
                        f": run-out {r['runout']:.2f}", transform=ax.transAxes, ha="right", fontsize=8)
            axes[-1, 0].set_xlabel("x, m (grey: initial column, orange: final deposit)")
            fig.tight_layout()
            paths.append(os.path.join(figures, f"{study['name']}-deposits.png"))
            fig.savefig(paths[-1], dpi=110)
            plt.close(fig)
    if study["kind"] == "heat_mode_rotated":
        paths.append(plot_rotated(study, results, figures))
    return paths


# heat_mode_rotated: one series per (heat kernel, transfer, flip_blend, steps) over the cells across.
def rotated_series(study, results):
    base = study["base"].get("heat", {}) or {}
    dflt = study.get("defaults", {}) or {}
    series = {}
    for r in results:
        if r.get("exit_code") != 0:
            continue
        st = r["settings"]
        kernel = st.get("heat.kernel", base.get("kernel", "linear"))
        transfer = st.get("heat.transfer", base.get("transfer", "affine"))
        blend = st.get("heat.flip_blend", base.get("flip_blend", 1.0))
        steps = st.get("steps", dflt.get("steps", 32))
        name = f"{kernel}, {transfer}"
        if transfer == "blend" or (transfer == "affine" and float(blend) != 1.0):
            name += f" {fmt_value(float(blend))}" if transfer == "blend" else f" (APIC, flip_blend {fmt_value(float(blend))})"
        if steps != dflt.get("steps", 32):
            name += f", {steps} steps"
        is_default = kernel == "linear" and transfer == "affine" and float(blend) == 1.0 and steps == dflt.get("steps", 32)
        s = series.setdefault(name, {"default": is_default, "cases": {}})
        s["cases"][int(st.get("cells", dflt.get("cells", 8)))] = r
    return series


def plot_rotated(study, results, figures):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    series = rotated_series(study, results)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    fe = {}
    for i, (name, s) in enumerate(sorted(series.items())):
        cells = sorted(s["cases"])
        if len(cells) < 2:
            continue
        rs = [s["cases"][c] for c in cells]
        style = dict(lw=2.5, color="k") if s["default"] else dict(lw=1)
        ls = "-" if "linear" in name else "--"
        axes[0].loglog(cells, [abs(r["rate_error"]) for r in rs], ls, marker="osD^v<>"[i % 7], label=name, **style)
        axes[1].loglog([step_seconds(r) for r in rs], [abs(r["rate_error"]) for r in rs], ls, marker="osD^v<>"[i % 7],
                       label=name, **style)
        for c, r in zip(cells, rs):
            fe[c] = abs(r["lumped_fe_rate_error"])
    cs = sorted(fe)
    axes[0].loglog(cs, [fe[c] for c in cs], "k:", lw=2, label="lumped FE/FD, grid-aligned cube")
    axes[0].set_xlabel("cells across the body")
    axes[1].set_xlabel("stepping time per case, s (caldera stage timers)")
    axes[0].set_ylabel("|decay-rate error| of the slowest mode")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{study['name']}: heat error against cells across and against time (bold: the defaults)")
    fig.tight_layout()
    path = os.path.join(figures, f"{study['name']}-rate-error.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def rotated_tables(study, results):
    """Rate error (and L2) per series and cells across, the lumped FE/FD row, and the cost."""
    series = rotated_series(study, results)
    cells = sorted({c for s in series.values() for c in s["cases"]})
    order = sorted(series, key=lambda n: (not series[n]["default"], "quadratic" in n, n))
    head = ["heat kernel, transfer"] + [f"{c} cells" for c in cells]
    rows, cost = [], []
    for name in order:
        s = series[name]
        cell = []
        for c in cells:
            r = s["cases"].get(c)
            text = "" if r is None else f"{100 * r['rate_error']:+.2f} % (L2 {100 * r['l2_error']:.1f} %)"
            cell.append(f"**{text}**" if s["default"] and text else text)
        rows.append([f"**{name} (defaults)**" if s["default"] else name] + cell)
        cost.append([name] + ["" if s["cases"].get(c) is None else
                              f"{step_seconds(s['cases'][c]):.2f} s ({s['cases'][c].get('particles', '')})" for c in cells])
    fe = {}
    for s in series.values():
        for c, r in s["cases"].items():
            fe[c] = r["lumped_fe_rate_error"]
    rows.append(["lumped FE/FD, grid-aligned cube (2 (1 − cos(π/N)) / dx² per axis)"] +
                [f"{100 * fe[c]:+.2f} %" if c in fe else "" for c in cells])
    lines = ["### Decay-rate error against cells across the body", "",
             "Relative error of the slowest mode's decay rate (negative: too slow) and, in brackets, the "
             "particles' relative L2 error at the end.", "", md_table(rows, head), "",
             "Stepping time (caldera's stage timers) and particles of each case:", "", md_table(cost, head), ""]
    return lines


def failure_text(r):
    """A failed case for a table: its exit code and message, paths relative to the study folder."""
    text = re.sub(r"\S*/cases/[^/\s]+/", "", str(r.get("failure", "")))
    return f"failed (exit {r.get('exit_code')}): {text}"


def md_table(rows, header):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def section_header(study, results):
    """A study section's title, description and definition line."""
    path = os.path.relpath(study['path'], ROOT) if os.path.isabs(study['path']) else study['path']
    return [f"## Study `{study['name']}`", "", study.get("description", "").strip(), "",
            f"Definition: `{path}` (copied into the study folder). {len(results)} cases, "
            f"{sum(r['wall_seconds'] for r in results):.0f} s of wall time in all, "
            f"{results[0]['ranks'] if results else 1} rank(s).", ""]


def study_section(study, results, figures, doc_dir, out=None):
    varying = varying_keys(results)
    dflt = study.get("defaults", {}) or {}

    def lab(st):
        return label(st, varying, dflt)
    lines = section_header(study, results)
    if dflt:
        lines += ["Settings are shown as changes from the defaults: " +
                  ", ".join(f"`{k}` = {fmt_value(v)}" for k, v in dflt.items()) + ".", ""]
    for p in plot_study(study, results, figures, out):
        lines += [f"![{os.path.basename(p)}]({os.path.relpath(p, doc_dir)})", ""]
    failed = [r for r in results if r.get("exit_code") != 0]
    cost = cost_of(study)
    front = pareto(trusted(study, results), cost)
    heat = study["kind"] == "heat_mode"
    if study["kind"] == "heat_mode_rotated":
        lines += rotated_tables(study, results)
    lines += ["### For a target error, the cheapest settings", "",
              f"Cost here is the {COST_NAME[study.get('cost', 'wall')]}; the tables give both.", ""]
    targets = [3e-1, 1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4] if heat else [1e-1, 5e-2, 2e-2, 1e-2]
    rows = []
    for t in targets:
        fit = [r for r in front if r["error"] <= t]
        if fit:
            r = fit[0]
            rows.append([f"≤ {t:g}", lab(r["settings"]), f"{r['error']:.2e}", f"{r['wall_seconds']:.1f} s",
                         f"{step_seconds(r):.2f} s", r.get("particles", "")])
        else:
            rows.append([f"≤ {t:g}", "not reached by any case", "", "", "", ""])
    lines += [md_table(rows, ["error", "cheapest settings", "measured error", "wall time", "step time", "particles"]), ""]
    lines += ["### Pareto front (no case is both cheaper and more accurate)", ""]
    lines += [md_table([[lab(r["settings"]), f"{r['error']:.3e}", f"{r['wall_seconds']:.1f}", f"{step_seconds(r):.2f}",
                         r.get("steps", ""), f"{r.get('particle_steps_per_s', 0):.3g}"] for r in front],
                       ["settings", "error", "wall s", "step s", "steps", "particle-steps/s"]), ""]
    lines += ["### All cases", ""]
    if study["kind"] == "heat_mode_rotated":
        header = ["sweep", "settings", "particles", "rate error", "L2 error", "lumped FE/FD", "θ range, K", "wall s", "step s"]
        rows = [[r["sweeps"][0], lab(r["settings"]), r.get("particles", ""),
                 f"{r['rate_error']:+.4f}" if r.get("exit_code") == 0 else failure_text(r),
                 f"{r['l2_error']:.4f}" if r.get("exit_code") == 0 else "",
                 f"{r['lumped_fe_rate_error']:+.4f}" if r.get("exit_code") == 0 else "",
                 f"{r['min']:.2f} .. {r['max']:.2f}" if r.get("exit_code") == 0 else "",
                 f"{r['wall_seconds']:.1f}", f"{step_seconds(r):.2f}"] for r in results]
    elif heat:
        header = ["sweep", "settings", "particles", "steps", "error", "wall s", "step s", "particle-steps/s"]
        rows = [[r["sweeps"][0], lab(r["settings"]), r.get("particles", ""), r.get("steps", ""),
                 (f"{r['error']:.3e}" + (f" (not used for guidance: {excluded(study, r)})" if excluded(study, r) else ""))
                 if r.get("error") is not None else failure_text(r),
                 f"{r['wall_seconds']:.1f}", f"{step_seconds(r):.2f}", f"{r.get('particle_steps_per_s', 0):.3g}"]
                for r in results]
    else:
        header = ["sweep", "settings", "particles", "steps", "run-out", "Lube", "H∞/L0", "mass balance",
                  "vs reference", "wall s", "step s"]
        rows = []
        for r in results:
            if r.get("exit_code") != 0:
                rows.append([r["sweeps"][0], lab(r["settings"]), "", "", failure_text(r),
                             "", "", "", "", f"{r['wall_seconds']:.1f}", ""])
                continue
            rows.append([r["sweeps"][0], lab(r["settings"]), r.get("particles", ""), r.get("steps", ""),
                         f"{r['runout']:.3f}", f"{r['lube_runout']:.3f} ({100 * r['lube_deviation']:+.0f} %)",
                         f"{r['height']:.3f}", f"{r['mass_balance']:.1e}",
                         "reference" if r.get("is_reference") else f"{r['error']:.3f}", f"{r['wall_seconds']:.1f}",
                         f"{step_seconds(r):.1f}"])
        if any("newton" in r for r in results):  # the implicit integrator's solves, per step
            header += ["Newton / step", "Krylov / step"]
            for row, r in zip(rows, results):
                per = lambda k: f"{r[k] / r['steps']:.2f}" if k in r and r.get("steps") else ""
                row += [per("newton"), per("krylov")]
    lines += [md_table(rows, header), ""]
    if failed:
        lines += [f"Failed cases: {len(failed)} (see their log.txt).", ""]
    return lines, front


def validation_section(study, results, figures, doc_dir, out):
    """A sand_collapse study with analysis.validation: per sweep (a model or set-up) one row per
    aspect ratio with both fronts and tops against the laws, det F, stop time and cost; the
    deposits and the ratios as figures. No Pareto front (the cases differ in a, not in accuracy)."""
    lines = section_header(study, results)
    for p in plot_validation(study, results, figures, out):
        lines += [f"![{os.path.basename(p)}]({os.path.relpath(p, doc_dir)})", ""]
    header = ["a", "particles", "steps", "run-out: film-free front", "99.5 % front", "L0/20 thick", "law", "ratio (film-free)",
              "ratio (99.5 %)", "H∞/L0: surface", "99.5 %", "law", "ratio (surface)", "ratio (99.5 %)",
              "det F", "packing", "static mass", "base slip", "stop, √(H0/g)", "H/L0 at stop", "settling", "wall s", "step s"]
    for sweep in sweeps_of(results):
        rows = []
        for r in sorted((r for r in results if r["sweeps"][0] == sweep), key=aspect):
            if r.get("exit_code") != 0:
                rows.append([f"{aspect(r):g}", "", "", "failed: " + str(r.get("failure"))] + [""] * 18 +
                            [f"{r['wall_seconds']:.0f}"])
                continue
            rows.append([f"{aspect(r):g}", r.get("particles", ""), r.get("steps", ""),
                         f"{r['runout_film']:.2f}", f"{r['runout']:.2f}", f"{r.get('runout_thick', float('nan')):.2f}",
                         f"{r['lube_runout']:.2f}",
                         f"**{r['runout_film_ratio']:.2f}**", f"{r['runout_ratio']:.2f}",
                         f"{r['height_surface']:.2f}", f"{r['height']:.2f}", f"{r['lube_height']:.2f}",
                         f"**{r['height_surface_ratio']:.2f}**", f"{r['height_ratio']:.2f}",
                         f"{r['det_F_mean']:.4f}", f"{r['packing']:.2f}", f"{r.get('static_mass', float('nan')):.2f}",
                         f"{r.get('base_slip', float('nan')):.3f}", f"{r.get('stop_time', float('nan')):.1f}",
                         f"{r.get('height_at_stop', float('nan')):.2f}", f"{r.get('settling', float('nan')):.3f}",
                         f"{r['wall_seconds']:.0f}", f"{step_seconds(r):.0f}"])
        lines += [f"**{sweep}**", "", md_table(rows, header), ""]
    sweeps = sweeps_of(results)
    if len(sweeps) > 1:  # what each set-up costs against the first
        rows = []
        for a in sorted({aspect(r) for r in results}):
            by = {r["sweeps"][0]: r for r in results if aspect(r) == a}
            if sweeps[0] in by:
                rows.append([f"{a:g}"] + [f"{by[s]['wall_seconds'] / by[sweeps[0]]['wall_seconds']:.2f}" if s in by else ""
                                          for s in sweeps[1:]])
        lines += [f"Wall time against {sweeps[0]}:", "", md_table(rows, ["a"] + sweeps[1:]), ""]
    lines += ["Bold: the ratios that compare with the laws (the film-free front is the deposit's edge, "
              "to within a cell; the surface top is the deposit's height at the wall or axis). The "
              "99.5 % front counts a film thinner than a cell; the 99.5 % top lies below the peak of a "
              "peaked deposit.", ""]
    return lines


def sweeps_of(results):
    out = []
    for r in results:
        if r["sweeps"][0] not in out:
            out.append(r["sweeps"][0])
    return out


def aspect(r):
    return float(r["settings"]["H0"]) / float(r["L0"])


def plot_validation(study, results, figures, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(figures, exist_ok=True)
    ok = [r for r in results if r.get("exit_code") == 0]
    axisymmetric = study["analysis"].get("geometry", "plane") == "axisymmetric"
    paths = []
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    grid = np.geomspace(0.3, 12, 200)
    for ax, key, name in ((axes[0], "runout", "run-out"), (axes[1], "height", "H∞/L0")):
        law = [lube_laws(a, axisymmetric)[key] for a in grid]
        ax.fill_between(grid, 0.85 * np.array(law), 1.15 * np.array(law), color="0.85", label="law ±15 %")
        ax.loglog(grid, law, "k-", lw=1, label=lube_laws(1, axisymmetric)["source"])
        field = "runout_film" if key == "runout" else "height_surface"
        for i, s in enumerate(sweeps_of(ok)):
            rs = sorted((r for r in ok if r["sweeps"][0] == s), key=aspect)
            ax.loglog([aspect(r) for r in rs], [r[field] for r in rs], "os^D"[i % 4] + "-", label=s)
        ax.set_xlabel("a = H0/L0" + (" (L0 = R0)" if axisymmetric else ""))
        ax.set_ylabel(name)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{study['name']}: film-free front and surface top against the law")
    fig.tight_layout()
    paths.append(os.path.join(figures, f"{study['name']}-laws.png"))
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    if out:
        rs = sorted(ok, key=lambda r: (sweeps_of(ok).index(r["sweeps"][0]), aspect(r)))
        fig, axes = plt.subplots(len(rs), 1, figsize=(9, 1.3 * len(rs) + 0.8), squeeze=False)
        for ax, r in zip(axes[:, 0], rs):
            try:
                f = read_last_frame(os.path.join(out, "cases", r["id"]))
            except Exception:
                continue
            for tag, colour in (("first", "0.8"), ("last", "C1")):
                x = f[tag]["position"]
                rr, zz = radius_height(x, r.get("offset", 0.0), axisymmetric)
                ax.scatter(rr, zz, s=0.2, c=colour, rasterized=True)
            ax.set_aspect("equal")
            ax.text(0.99, 0.85, f"{r['sweeps'][0]}, a = {aspect(r):g}: run-out {r['runout_film']:.2f} "
                    f"(law {r['lube_runout']:.2f})", transform=ax.transAxes, ha="right", fontsize=7)
        axes[-1, 0].set_xlabel(("r" if axisymmetric else "x") + ", m (grey: initial column, orange: final deposit)")
        fig.tight_layout()
        paths.append(os.path.join(figures, f"{study['name']}-deposits.png"))
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


def guidance(study, results, front):
    """Plain sentences from the measurements."""
    varying = varying_keys(results)
    dflt = study.get("defaults", {}) or {}
    out = []
    if not front:
        return ["No successful case."]
    cheap, best = front[0], front[-1]
    cost = cost_of(study)
    unit = " of stepping" if study.get("cost", "wall") == "step" else ""
    out.append(f"- Cheapest case: {label(cheap['settings'], varying, dflt)}: error {cheap['error']:.2e} in "
               f"{cost(cheap):.2f} s{unit}. Most accurate: {label(best['settings'], varying, dflt)}: error "
               f"{best['error']:.2e} in {cost(best):.2f} s{unit}.")
    for t in ([1e-2, 1e-3] if study["kind"] == "heat_mode" else [5e-2, 2e-2]):
        fit = [r for r in front if r["error"] <= t]
        if fit:
            out.append(f"- For an error of {t:g}: use {label(fit[0]['settings'], varying, dflt)} "
                       f"({cost(fit[0]):.2f} s{unit}, {fit[0]['wall_seconds']:.1f} s process time here).")
    return out


def parse_report(text):
    """A report's studies: the folder each was reported from, its guidance block and its section (dicts
    by study name, in the document's order). Raises ValueError for a document that is not a report."""
    head, found, rest = text.partition("## Guidance\n")
    if not found:
        raise ValueError("not a study report (no '## Guidance' section)")
    guide_text, _, section_text = rest.partition("\n## Study `")
    sections = {}
    for part in re.split(r"\n(?=## Study `)", "## Study `" + section_text if section_text else ""):
        m = re.match(r"## Study `([^`]+)`", part)
        if m:
            sections[m.group(1)] = part.strip("\n").split("\n")
    guides = {}  # a block starts at a line that is only a bold study name
    for block in re.split(r"\n(?=\*\*[A-Za-z0-9_.-]+\*\*\n)", "\n" + guide_text):
        m = re.match(r"\*\*([A-Za-z0-9_.-]+)\*\*\n", block.strip("\n") + "\n")
        if m:
            guides[m.group(1)] = block.strip("\n").split("\n")
    # The reproduce command lists the folders; a study's default folder where it does not (report-all).
    command = re.search(r"```\n(scripts/study.py report .*?)\n```", head, re.S)
    words = [w for w in command.group(1).split()[2:] if w != "\\"] if command else []
    listed = [w for k, w in enumerate(words) if not w.startswith("--") and not (k and words[k - 1] == "--doc")]
    names = list(dict.fromkeys(list(sections) + list(guides)))
    if len(listed) == len(names):  # report_text lists them in this order
        return dict(zip(names, listed)), guides, sections
    by_folder = {os.path.basename(f.rstrip("/")): f for f in listed}
    folders = {n: by_folder.get(n, f"output/studies/{n}") for n in names}
    return folders, guides, sections


def report_paths(outs, doc=None, figures=None):
    """Where `report` writes: --doc, else report.md in the first study folder (never into the
    repository unless asked); --figures, else figures/ beside the document."""
    doc = doc or os.path.join(outs[0], "report.md")
    return doc, figures or os.path.join(os.path.dirname(os.path.abspath(doc)), "figures")


def report(outs, doc, figures, update=False):
    doc, figures = report_paths(outs, doc, figures)
    doc_dir = os.path.dirname(os.path.abspath(doc))
    folders, guides, sections = {}, {}, {}
    for out in outs:
        study, results = load_results(out)
        name = study["name"]
        folders[name] = os.path.relpath(out, ROOT)
        if study["analysis"].get("validation") if study["kind"] == "sand_collapse" else False:
            sections[name] = validation_section(study, results, figures, doc_dir, out)
            guides[name] = [f"**{name}**", ""] + (study.get("guidance", "") or "").strip().splitlines()
        else:
            sec, front = study_section(study, results, figures, doc_dir, out)
            front = pareto(trusted(study, results), cost_of(study))
            sections[name] = sec
            guides[name] = [f"**{name}**", ""] + guidance(study, results, front) + [""] + \
                [line for line in (study.get("guidance", "") or "").strip().splitlines()]
    old = None
    if update and os.path.exists(doc):
        with open(doc) as f:
            old = f.read()
    inside = os.path.abspath(doc).startswith(ROOT + os.sep)
    text = report_text(folders, guides, sections, old, os.path.relpath(doc, ROOT) if inside else os.path.abspath(doc))
    with open(doc, "w") as f:
        f.write(text)
    print(f"wrote {doc} and figures in {figures}")


def report_text(folders, guides, sections, old=None, doc=None):
    """The document of these studies (dicts by study name: report folder, guidance lines, section
    lines). With the text of an old report, its other studies are kept in their order and these
    replace them by name or follow them. doc: the document's path, for the reproduce command."""
    if old is not None:
        old_folders, old_guides, old_sections = parse_report(old)
        folders = {**old_folders, **folders}
        guides = {**old_guides, **guides}
        sections = {**old_sections, **sections}
    names = list(dict.fromkeys(list(sections) + list(guides)))
    command, line = [], "scripts/study.py report"
    for f in [folders[n] for n in names if n in folders] + (["--doc " + doc] if doc else []):
        if len(line) + len(f) > 108:
            command.append(line + " \\")
            line = "   "
        line += " " + f
    command.append(line)
    lines = ["# Accuracy against cost", "",
             "Generated by `scripts/study.py`; do not edit by hand. Reproduce (after `scripts/build.sh`): run "
             "each study (`scripts/study.py run scripts/studies/<name>.yaml` makes `output/studies/<name>`), "
             "then:", "", "```"] + command + ["```", "",
             "Each case is one `caldera run` of a generated scene; wall time is that process's time, "
             "measured on the shared 2-core build machine under load (other engineers compiling), so "
             "times are comparable with each other, not absolute. Particle-steps/s is from caldera's "
             "summary line.", "", "## Guidance", ""]
    block = lambda ls: "\n".join(ls).strip("\n").split("\n") + [""]
    for name in (n for n in names if n in guides):
        lines += block(guides[name])
    for name in (n for n in names if n in sections):
        lines += block(sections[name])
    return "\n".join(lines).rstrip() + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a study (resumable)")
    r.add_argument("study")
    r.add_argument("--ranks", type=int, default=1)
    r.add_argument("--out")
    r.add_argument("--caldera")
    r.add_argument("--force", action="store_true", help="rerun finished cases")
    r.add_argument("--reanalyse", action="store_true",
                   help="analyse finished cases again from their kept (first and last) frames")
    l = sub.add_parser("list", help="list a study's cases")
    l.add_argument("study")
    g = sub.add_parser("scene", help="write one case's scene (and particle file) without running it")
    g.add_argument("study")
    g.add_argument("case", type=int, help="the case's index in `list`, from 0")
    g.add_argument("folder")
    p = sub.add_parser("report", help="CSV, plots and markdown from finished study folders")
    p.add_argument("folders", nargs="+")
    p.add_argument("--doc", help="the document to write (default: report.md in the first folder; "
                   "the repository's is docs/accuracy.md, with --update)")
    p.add_argument("--figures", help="where the plots go (default: figures/ beside the document)")
    p.add_argument("--update", action="store_true",
                   help="replace only these studies in an existing --doc; keep its other studies")
    a = sub.add_parser("report-all", help="run the default studies and write docs/accuracy.md")
    a.add_argument("--ranks", type=int, default=1)
    a.add_argument("--caldera")
    a.add_argument("--force", action="store_true")
    args = ap.parse_args()
    if args.command == "list":
        for c in expand_cases(load_study(args.study)):
            print(c["id"], "+".join(c["sweeps"]), c["settings"])
    elif args.command == "scene":
        study = load_study(args.study)
        case = expand_cases(study)[args.case]
        os.makedirs(args.folder, exist_ok=True)
        scene, _ = KINDS[study["kind"]].scene(study, case["settings"], args.folder)
        with open(os.path.join(args.folder, "scene.yaml"), "w") as f:
            f.write(f"# generated by scripts/study.py scene {args.study} {args.case}\n")
            yaml.safe_dump(scene, f, sort_keys=False, default_flow_style=None)
        print(f"wrote {args.folder}/scene.yaml")
    elif args.command == "run":
        out = run_study(args.study, args.out, caldera_path(args.caldera), args.ranks, args.force, args.reanalyse)
        print(f"results: {out}/results.csv; report: scripts/study.py report {out} (writes {out}/report.md; "
              f"--doc docs/accuracy.md --update puts it into the repository's document)")
    elif args.command == "report":
        report(args.folders, args.doc, args.figures, args.update)
    elif args.command == "report-all":
        caldera = caldera_path(args.caldera)
        outs = [run_study(os.path.join(ROOT, s), None, caldera, args.ranks, args.force) for s in DEFAULT_STUDIES]
        report(outs, os.path.join(ROOT, "docs", "accuracy.md"), os.path.join(ROOT, "docs", "figures"))


if __name__ == "__main__":
    main()
