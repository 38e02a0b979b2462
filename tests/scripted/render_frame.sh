#!/usr/bin/env bash
# scripts/render_frame.py --view 3d draws y (Caldera's up) vertically and all three axes to one
# scale: on a column 0.1 x 0.5 x 0.2 m (x, y, z) the vertical axis is y over [0, 0.5], and the box
# has the column's proportions. The script renders that frame and a 2D frame to PNGs.
# usage: bash render_frame.sh <caldera> <source-dir>
source "$(dirname "$0")/../support/scripted.bash"
/usr/bin/python3 - "$src" "$work" <<'PY' || fail "render_frame.py"
import subprocess, sys
import h5py, numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
src, work = sys.argv[1], sys.argv[2]
sys.path.insert(0, src + "/scripts")
import render_frame

g = np.stack(np.meshgrid(np.linspace(0, 0.1, 5), np.linspace(0, 0.5, 21), np.linspace(0, 0.2, 9), indexing="ij"), -1)
x = g.reshape(-1, 3)
for dim, pos in ((3, x), (2, x[:, :2])):
    with h5py.File(f"{work}/frame{dim}.h5", "w") as f:
        f.attrs.update(dimension=dim, time=0.5)
        f.create_dataset("particles/position", data=pos)
        f["particles/temperature"] = 300 + pos[:, 1]
    view = ["--view", "3d"] if dim == 3 else []
    out = subprocess.run(["/usr/bin/python3", src + "/scripts/render_frame.py", f"{work}/frame{dim}.h5",
                          "-o", f"{work}/frame{dim}.png"] + view, capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == f"{work}/frame{dim}.png", out.stderr

fig = plt.figure()
ax, _, _ = render_frame.plot_particles(fig, x, 3, "3d", dict(c=x[:, 1], s=2))
print("vertical axis:", ax.get_zlabel(), ax.get_zlim3d(), " depth axis:", ax.get_ylabel(), ax.get_ylim3d())
assert ax.get_zlabel().startswith("y") and np.allclose(ax.get_zlim3d(), (0, 0.5))
assert ax.get_ylabel().startswith("z") and np.allclose(ax.get_ylim3d(), (0, 0.2))
assert ax.get_xlabel().startswith("x") and np.allclose(ax.get_xlim3d(), (0, 0.1))
box = np.asarray(ax.get_box_aspect() if hasattr(ax, "get_box_aspect") else ax._box_aspect)
print("box aspect:", box)
assert np.allclose(box / box[0], (1, 2, 5)), box  # x : z : y = 0.1 : 0.2 : 0.5
print("ok")
PY
echo PASS
