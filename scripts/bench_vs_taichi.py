#!/usr/bin/python3
"""Caldera against Taichi per core on the same 3D sand column, alternating the two programs.

    /usr/bin/python3 scripts/bench_vs_taichi.py --taichi-script PATH/taichi_sand3d.py \
        [--python /tmp/taichi-venv/bin/python] [--rounds 5] [--steps 40] [--model stvk_hencky]

The Taichi script is the peer program (not part of Caldera; pass its path). Both run the column of
`bench_mechanics -scene column`: 64^3 grid, 8 particles per cell, 147,456 particles, float64, one
core. Runs alternate C T C T ... so that the machine's load drifts over both alike; the result is
the ratio of the medians, with each round's ratio and the load average, since the machine is shared.
Every table starts with the CPU model, its vector extensions and the kernels Caldera ran with
(a portable build picks them at run time: CALDERA_ISA=default|avx2|avx512 narrows the choice).
--also BIN (repeatable) runs more bench_mechanics binaries in the same rounds (a native build
against the portable one), each with its ratio to the first.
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
ap.add_argument("--also", action="append", default=[], help="another bench_mechanics to alternate with --caldera")
a = ap.parse_args()
for path in (a.taichi_script, a.python, a.caldera, *a.also):
    if not os.path.exists(path):
        sys.exit(f"bench_vs_taichi: {path}: no such file")

env = dict(os.environ, OMP_NUM_THREADS="1")


def caldera(binary):
    out = subprocess.run([binary, "-scene", "column", "-model", a.model, "-n", str(a.grid), "-steps", str(a.steps)],
                         env=env, check=True, capture_output=True, text=True).stdout
    kernels = re.search(r"rank\(s\), (\w+) kernels\)", out)
    return float(re.search(r"particle-steps/s\s+([0-9.e+]+)", out).group(1)), kernels.group(1) if kernels else "(kernels not named: an older build)"


def cpu():
    """The CPU model and the vector extensions of /proc/cpuinfo that matter to the kernels."""
    model, flags = "unknown CPU", set()
    try:
        for line in open("/proc/cpuinfo"):
            key, _, value = line.partition(":")
            if key.strip() == "model name":
                model = value.strip()
            elif key.strip() == "flags":
                flags = set(value.split())
                break
    except OSError:
        pass
    wanted = ["sse2", "sse4_2", "avx", "avx2", "fma", "avx512f", "avx512dq", "avx512bw", "avx512vl"]
    return model, " ".join(f for f in wanted if f in flags)


def taichi():
    out = subprocess.run([a.python, a.taichi_script, "--threads", "1", "--fp", "f64", "--grid", str(a.grid),
                          "--steps", str(a.steps)], env=env, check=True, capture_output=True, text=True).stdout
    return float(json.loads(out.strip().splitlines()[-1])["particle_steps_per_s"])


def load():
    return os.getloadavg()[0]


binaries = [a.caldera, *a.also]
model, extensions = cpu()
rows = []
header = f"round  caldera ({a.model})" + "".join(f"  also {i + 1:<10} ratio" for i in range(len(a.also)))
first = True
for r in range(a.rounds):
    runs = [caldera(b) for b in binaries]
    t = taichi()
    rows.append(([c for c, _ in runs], t))
    if first:
        print(f"CPU: {model}; vector extensions: {extensions}; {os.cpu_count()} cpus", flush=True)
        print("Caldera kernels: " + ", ".join(f"{os.path.relpath(b)} {k}" for b, (_, k) in zip(binaries, runs)), flush=True)
        print(header + "  taichi (stvk_hencky)  ratio  load(1 min)", flush=True)
        first = False
    c = runs[0][0]
    also = "".join(f"  {x:15.3e} {x / c:5.3f}" for x, _ in runs[1:])
    print(f"{r + 1:5d}  {c:18.3e}{also}  {t:20.3e}  {c / t:5.2f}  {load():5.1f}", flush=True)
mc, mt = statistics.median(x[0] for x, _ in rows), statistics.median(y for _, y in rows)
also = "".join(f"  {statistics.median(x[i] for x, _ in rows):15.3e} {statistics.median(x[i] / x[0] for x, _ in rows):5.3f}"
               for i in range(1, len(binaries)))
print(f"median {mc:18.3e}{also}  {mt:20.3e}  {mc / mt:5.2f}  (median of round ratios {statistics.median(x[0] / y for x, y in rows):.2f})")
