#!/usr/bin/python3
"""The paper's Table 2 at quick fidelity from Python, and its figure: q against eps_a and q against p'.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/table2_quick.py [-o DIR] [--small]

Runs grainlab's built-in study (the one `grainlab study` runs: Table 2 at D_r = 0.42, quick
fidelity, about 20 min on 2 cores) into DIR (default grainlab-runs/table2-quick-py), then writes
DIR/table2_q.csv (each test's eps_a, q_kPa, p_kPa) and, when Matplotlib is installed, the figure
DIR/table2_q.png. Matplotlib is not part of grainlab's set-up (Debian's python3-matplotlib pulls
about 350 MB): without it the figure is skipped and the script says so.

--small is the test suite's setting: Table 2's literal-e0 built-in study ('table2-e0') with 60
spheres per specimen and 0.4 % axial strain, a few seconds in all; its numbers are not Table 2's.
Run it again with the same DIR and finished tests are read back, not recomputed; Ctrl-C leaves
checkpoints that a new run continues (resume=True below).
"""
import argparse
import csv
import os
import sys

import grainlab


def small_overrides():
    sets = ["shear.final_strain=0.004", "shear.output_interval=0.001", "shear.strain_rate_per_s=10",
            "outputs.snapshots=[]", "consolidation.unbalanced_tolerance=0.02", "study.jobs=2"]
    for k in range(1, 6):
        sets.append(f"specimens.s{k}.spheres=60")
    return sets


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="grainlab-runs/table2-quick-py", help="study folder")
    ap.add_argument("--small", action="store_true", help="tiny settings for the test suite (seconds)")
    a = ap.parse_args()

    if a.small:
        study = grainlab.Study.builtin("quick", "table2-e0", overrides=small_overrides())
    else:
        study = grainlab.Study.builtin("quick", "table2")
    print(f"{len(study.tests)} tests of '{study.name}' in {a.output}", file=sys.stderr)
    run = study.run(a.output, resume=True, progress=not a.small)
    print(run.table)

    rows = []
    for t in run.tests:
        if t.status not in ("finished", "already_done"):
            print(f"test {t.name}: {t.status}: {t.error}", file=sys.stderr)
            continue
        h = t.history  # history.csv's columns as NumPy arrays (eps_a [-], q_kPa, p_kPa, ...)
        rows.append((t.name, t.summary["test"]["loading"], h))
    data = os.path.join(a.output, "table2_q.csv")
    with open(data, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["test", "eps_a", "q_kPa", "p_kPa"])
        for name, _, h in rows:
            for e, q, p in zip(h["eps_a"], h["q_kPa"], h["p_kPa"]):
                w.writerow([name, repr(float(e)), repr(float(q)), repr(float(p))])
    print(f"data: {data}")

    try:
        import matplotlib
        matplotlib.use("Agg")  # files only, no display needed
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed (apt-get install python3-matplotlib): figure skipped; "
              f"the curves are in {data}")
        return 0
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for name, loading, h in rows:
        label = f"{name} {loading}".strip()
        ax1.plot(h["eps_a"] * 100, h["q_kPa"], label=label)
        ax2.plot(h["p_kPa"], h["q_kPa"], label=label)
    ax1.set_xlabel("axial strain ε_a [%]")
    ax1.set_ylabel("deviator stress q [kPa]")
    ax2.set_xlabel("mean effective stress p' [kPa]")
    ax2.set_ylabel("q [kPa]")
    ax1.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(a.output, "table2_q.png")
    fig.savefig(png, dpi=120)
    print(f"figure: {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
