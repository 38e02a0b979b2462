#!/usr/bin/python3
"""Render one Caldera frame (frame_NNNNN.h5) to a PNG.

Colours particles by a field: by default temperature if the frame has it, else the velocity
magnitude. Vector and tensor fields are reduced to their magnitude (Frobenius norm), or to one
component with --component. 2D frames are drawn as a scatter plot, 3D frames as a projection on
a coordinate plane (--view xy|xz|yz, default xy) or an oblique 3D view (--view 3d: y, the
scene's up, vertical, equal scales on the three axes).

Run with /usr/bin/python3 (Debian's h5py and matplotlib):
    /usr/bin/python3 scripts/render_frame.py out/frame_00010.h5 -o frame10.png --field temperature
"""
import argparse
import os
import sys


def fail(message):
    print(f"render_frame.py: error: {message}", file=sys.stderr)
    sys.exit(2)


def plot_particles(fig, x, dim, view, kw):
    """Scatter the particles at x (N x dim) on fig; kw: scatter's keywords with the colours c.
    3D frames: a coordinate-plane projection (view xy, xz, yz), far particles first, or view 3d:
    an oblique view with y, Caldera's up, vertical, and equal scales on all three axes (a box the
    shape of the particles' extent). Returns (axes, scatter, x in drawing order)."""
    import numpy as np
    if dim == 3 and view == "3d":
        ax = fig.add_subplot(projection="3d")
        # matplotlib's vertical axis is its third: draw (x, z, y) so that y is up.
        drawn = x[:, [0, 2, 1]]
        sc = ax.scatter(drawn[:, 0], drawn[:, 1], drawn[:, 2], **kw)
        lo, hi = drawn.min(axis=0), drawn.max(axis=0)
        extent = np.maximum(hi - lo, 1e-3 * max(float((hi - lo).max()), 1e-300))  # a flat body still shows
        centre = 0.5 * (lo + hi)
        ax.set_xlim3d(centre[0] - extent[0] / 2, centre[0] + extent[0] / 2)
        ax.set_ylim3d(centre[1] - extent[1] / 2, centre[1] + extent[1] / 2)
        ax.set_zlim3d(centre[2] - extent[2] / 2, centre[2] + extent[2] / 2)
        ax.set_box_aspect(extent)  # equal scales: the box is the extent's shape
        ax.locator_params(nbins=4)  # a narrow axis keeps legible ticks
        ax.set_xlabel("x [m]"), ax.set_ylabel("z [m]"), ax.set_zlabel("y [m] (up)")
        return ax, sc, x
    axes = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2), "3d": (0, 1)}[view] if dim == 3 else (0, 1)
    ax = fig.add_subplot()
    if dim == 3:  # draw far particles first so the near ones are on top
        depth = 3 - sum(axes)
        order = np.argsort(x[:, depth])
        x = x[order]
        kw = dict(kw, c=np.asarray(kw["c"])[order])
    sc = ax.scatter(x[:, axes[0]], x[:, axes[1]], **kw)
    ax.set_aspect("equal")
    ax.set_xlabel("xyz"[axes[0]] + " [m]"), ax.set_ylabel("xyz"[axes[1]] + " [m]")
    return ax, sc, x


def main():
    parser = argparse.ArgumentParser(
        description="Render one Caldera frame (HDF5) to a PNG, coloured by a particle field.")
    parser.add_argument("frame", help="frame file, e.g. out/frame_00010.h5")
    parser.add_argument("-o", "--output", help="PNG to write (default: the frame name with .png)")
    parser.add_argument("--field", help="field to colour by (default: temperature if present, "
                        "else velocity magnitude)")
    parser.add_argument("--component", type=int, default=None,
                        help="component of a vector/tensor field (flattened row-major index); "
                        "default: magnitude")
    parser.add_argument("--view", default="xy", choices=["xy", "xz", "yz", "3d"],
                        help="projection for 3D frames (default xy)")
    parser.add_argument("--cmap", default="inferno", help="matplotlib colour map (default inferno)")
    parser.add_argument("--size", type=float, default=2.0, help="marker size in points^2")
    parser.add_argument("--dpi", type=int, default=150)
    parser.add_argument("--vmin", type=float, default=None)
    parser.add_argument("--vmax", type=float, default=None)
    args = parser.parse_args()

    try:
        import h5py
        import numpy as np
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        fail(f"{e}; run with /usr/bin/python3 (Debian's python3-h5py, python3-matplotlib)")

    if not os.path.isfile(args.frame):
        fail(f"{args.frame}: no such file")
    try:
        f = h5py.File(args.frame, "r")
    except OSError as e:
        fail(f"{args.frame}: cannot be opened as HDF5 ({e})")
    with f:
        if "particles" not in f or "position" not in f["particles"]:
            fail(f"{args.frame}: not a Caldera frame (no /particles/position)")
        g = f["particles"]
        dim = int(f.attrs.get("dimension", g["position"].shape[1]))
        time = float(f.attrs.get("time", 0.0))
        fields = sorted(g.keys())
        name = args.field
        if name is None:
            name = "temperature" if "temperature" in g else "velocity"
        if name not in g:
            fail(f"{args.frame}: no field '{name}'; fields: {', '.join(fields)}")
        x = g["position"][...]
        raw = g[name][...]
        unit = g[name].attrs.get("unit", "")
        if isinstance(unit, bytes):
            unit = unit.decode()

    values = raw.reshape(raw.shape[0], -1).astype(float)
    if values.shape[1] == 1:
        c, label = values[:, 0], name
    elif args.component is not None:
        if not 0 <= args.component < values.shape[1]:
            fail(f"field '{name}' has {values.shape[1]} components; --component "
                 f"{args.component} is out of range")
        c, label = values[:, args.component], f"{name}[{args.component}]"
    else:
        c, label = np.linalg.norm(values, axis=1), f"|{name}|"
    if unit and unit != "1":
        label += f" [{unit}]"

    fig = plt.figure(figsize=(7, 6))
    kw = dict(c=c, s=args.size, cmap=args.cmap, vmin=args.vmin, vmax=args.vmax, linewidths=0)
    ax, sc, x = plot_particles(fig, x, dim, args.view, kw)
    fig.colorbar(sc, ax=ax, label=label)
    ax.set_title(f"{os.path.basename(args.frame)}  t = {time:.6g} s  ({x.shape[0]} particles)")
    out = args.output or os.path.splitext(args.frame)[0] + ".png"
    try:
        fig.savefig(out, dpi=args.dpi, bbox_inches="tight")
    except OSError as e:
        fail(f"cannot write {out}: {e}")
    print(out)


if __name__ == "__main__":
    main()
