#!/usr/bin/python3
"""Caldera against Taichi per core on the same 3D sand column, alternating the two programs.

    /usr/bin/python3 scripts/bench_vs_taichi.py --taichi-script PATH/taichi_sand3d.py \
        [--python /tmp/taichi-venv/bin/python] [--rounds 5] [--steps 40] [--model stvk_hencky]

The Taichi script is the peer program (not part of Caldera; pass its path). Both run the column of
`bench_mechanics -scene column`: 64^3 grid, 8 particles per cell, 147,456 particles, float64, one
core. Runs alternate C T C T ... so that the machine's load drifts over both alike; the result is
the ratio of the medians, with each round's ratio and the load average, since the machine is shared.
"""
import argparse, json, os, re, statistics, subprocess, sys

ap = argparse.ArgumentParser()
ap.add_argument("--taichi-script", required=True, help="path of the peer's taichi_sand3d.py")
ap.add_argument("--python", default="/tmp/taichi-venv/bin/python", help="python with taichi 1.7.4")
ap.add_argument("--caldera", default=os.path.join(os.path.dirname(__file__), "..", "build", "apps", "bench_mechanics"))
ap.add_argument("--rounds", type=int, default=5)
ap.add_argument("--steps", type=int, default=40)
ap.add_argument("--grid", type=int, default=64)
ap.add_argument("--model", default="stvk_hencky", help="Caldera's sand model (the peer is always Klar's StVK-Hencky)")
a = ap.parse_args()
for path in (a.taichi_script, a.python, a.caldera):
    if not os.path.exists(path):
        sys.exit(f"bench_vs_taichi: {path}: no such file")

env = dict(os.environ, OMP_NUM_THREADS="1")


def caldera():
    out = subprocess.run([a.caldera, "-scene", "column", "-model", a.model, "-n", str(a.grid), "-steps", str(a.steps)],
                         env=env, check=True, capture_output=True, text=True).stdout
    return float(re.search(r"particle-steps/s\s+([0-9.e+]+)", out).group(1))


def taichi():
    out = subprocess.run([a.python, a.taichi_script, "--threads", "1", "--fp", "f64", "--grid", str(a.grid),
                          "--steps", str(a.steps)], env=env, check=True, capture_output=True, text=True).stdout
    return float(json.loads(out.strip().splitlines()[-1])["particle_steps_per_s"])


def load():
    return os.getloadavg()[0]


rows = []
print(f"round  caldera ({a.model})  taichi (stvk_hencky)  ratio  load(1 min)", flush=True)
for r in range(a.rounds):
    c = caldera()
    t = taichi()
    rows.append((c, t))
    print(f"{r + 1:5d}  {c:18.3e}  {t:20.3e}  {c / t:5.2f}  {load():5.1f}", flush=True)
mc, mt = statistics.median(x for x, _ in rows), statistics.median(y for _, y in rows)
print(f"median {mc:18.3e}  {mt:20.3e}  {mc / mt:5.2f}  (median of round ratios {statistics.median(x / y for x, y in rows):.2f}, "
      f"cpus {os.cpu_count()})")
