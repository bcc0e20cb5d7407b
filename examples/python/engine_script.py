#!/usr/bin/python3
"""The DEM engine scripted from Python: a cloud of spheres compressed to p' by the wall servo, then
sheared (z walls at a constant strain rate, x and y walls servoed at p'), and the curves plotted.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/engine_script.py [-o DIR] [--small]

Writes DIR/packing.txt (the initial cloud, "x y z r" [m]), DIR/engine_shear.csv (eps_a, q_kPa,
p_kPa, e, Z, unbalanced) and, when Matplotlib is installed, DIR/engine_shear.png (q against
eps_a, and e against eps_a); without Matplotlib the figure is skipped and the script says so.
This is a hand-made protocol for illustration: grainlab's triaxial test (grainlab.Study) adds the
preparation to a state, the stop rules, checkpoints and the analysis.
"""
import argparse
import os
import sys

import numpy as np

import grainlab


def lattice_cloud(path, n, grading, seed):
    """n^3 spheres of the grading's sizes on a cubic lattice (no overlaps), written as a text packing."""
    d_mm = grading.sample(n ** 3, seed=seed)["diameters_mm"]
    rng = np.random.default_rng(seed)
    rng.shuffle(d_mm)
    r = d_mm * 0.5e-3                      # radii [m]
    a = 1.02 * 2 * r.max()                 # lattice spacing [m]: no two spheres touch
    ijk = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    x = (ijk + 0.5) * a
    with open(path, "w") as f:
        f.write(f"# box 0 0 0 {n * a!r} {n * a!r} {n * a!r}\n")
        for (cx, cy, cz), ri in zip(x, r):
            f.write(f"{cx!r} {cy!r} {cz!r} {ri!r}\n")


def state(world):
    s = world.boundary_stress()            # [Pa], compression positive
    return s, (s[2] - 0.5 * (s[0] + s[1])) / 1e3, s.mean() / 1e3


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="grainlab-runs/engine-script", help="output folder")
    ap.add_argument("--small", action="store_true", help="tiny settings for the test suite (seconds)")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    os.makedirs(a.output, exist_ok=True)
    n, p0, strain, rate = (5, 100e3, 0.01, 5.0) if a.small else (8, 100e3, 0.05, 2.0)

    packing = os.path.join(a.output, "packing.txt")
    if os.path.exists(packing):
        sys.exit(f"{packing} exists: choose another -o (results are never overwritten)")
    lattice_cloud(packing, n, grainlab.Grading(d50_mm=0.9, cu=1.5), seed=1)
    world = grainlab.World.from_packing(packing, material={"mu": 0.3, "damping": 0.628}, threads=a.threads)
    print(f"{len(world)} spheres, dt = {world.time_step:.3g} s", file=sys.stderr)

    # Compression: every axis servoed to p0 until the stresses are within 1 % and the unbalanced
    # ratio is below 0.1 (or a step cap).
    world.set_servo((p0, p0, p0), max_wall_speed_m_per_s=0.5)
    settled = False
    for _ in range(300 if a.small else 1000):
        world.step(1000)
        s, q, p = state(world)
        m = world.measure()
        if np.all(np.abs(s / p0 - 1) < 0.01) and m["unbalanced_max_ratio"] < 0.1:
            settled = True
            break
    print(f"compressed: p' = {p:.1f} kPa, e = {m['void_ratio']:.3f}, Z = {m['coordination']:.2f}, unbalanced "
          f"{m['unbalanced_max_ratio']:.3f} after {world.step_count} steps{'' if settled else ' (step cap)'}",
          file=sys.stderr)

    # Shear: z walls closing at `rate` (1/s), x and y walls servoed at p0.
    world.set_servo((p0, p0, None))
    lz0 = world.boundary_lengths()[2]
    v = rate * lz0
    world.set_wall_velocity("z-", +0.5 * v)
    world.set_wall_velocity("z+", -0.5 * v)
    steps_total = int(strain / rate / world.time_step)
    m = world.measure()
    rows = [(0.0, q, p, m["void_ratio"], m["coordination"], m["unbalanced_max_ratio"])]  # the start of shear
    chunks = 40
    for _ in range(chunks):
        world.step(max(1, steps_total // chunks))
        s, q, p = state(world)
        m = world.measure()
        eps_a = 1 - world.boundary_lengths()[2] / lz0
        rows.append((eps_a, q, p, m["void_ratio"], m["coordination"], m["unbalanced_max_ratio"]))
    world.hold()
    data = np.array(rows)
    csv = os.path.join(a.output, "engine_shear.csv")
    np.savetxt(csv, data, delimiter=",", header="eps_a,q_kPa,p_kPa,e,Z,unbalanced_max_ratio", comments="")
    print(f"sheared to eps_a = {data[-1, 0]:.4f}: q = {data[-1, 1]:.1f} kPa, p' = {data[-1, 2]:.1f} kPa")
    print(f"data: {csv}")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print(f"matplotlib is not installed (apt-get install python3-matplotlib): figure skipped; the curves are in {csv}")
        return 0
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.5))
    ax1.plot(data[:, 0] * 100, data[:, 1])
    ax1.set_xlabel("ε_a [%]")
    ax1.set_ylabel("q [kPa]")
    ax2.plot(data[:, 0] * 100, data[:, 3])
    ax2.set_xlabel("ε_a [%]")
    ax2.set_ylabel("void ratio e")
    fig.tight_layout()
    png = os.path.join(a.output, "engine_shear.png")
    fig.savefig(png, dpi=120)
    print(f"figure: {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
