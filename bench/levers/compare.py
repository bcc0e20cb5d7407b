#!/usr/bin/python3
"""The two levers of a quasi-static test's cost (strain rate, mass scaling of the fines) against
the specimen's seed-to-seed scatter (docs/triaxial.md, "The two levers").

usage: compare.py STUDY_DIR [--seeds T1,T2,T3] [--base T] [--levers L1,L2] [--end 0.2]
       compare.py STUDY_DIR --means --seeds A1,A2,A3 --lever-seeds B1,B2,B3 [--end 0.2]

Reads each test's history.csv (independently of grainlab), puts q, p' and eps_v on one axial
strain grid (every 0.2 % up to --end, linear interpolation), and prints:
  scatter  the root-mean-square difference between two seeds' curves, averaged over the pairs
  lever    the root-mean-square difference between the lever's curve and the base test's
           (same seed), and whether it is below the scatter (the lever then changes less than a
           new specimen would).
With --means (a chaotic test, where one curve against one curve stays at about one seed scatter
whatever the lever: docs/triaxial.md §6f): the same seeds run at both settings, A at the base and
B with the lever halved; it prints the scatter within A and within B and the RMS difference
between the two mean curves, against the scatter (mean of A's and B's). Without any effect of the
lever, chaos alone gives the means a difference of about sqrt(1/n) x scatter for n seeds per
setting (0.58 for 3): printed beside it as the chance level.
"""
import argparse
import csv
import itertools
import math
import os
import sys


def curve(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    head, body = rows[0], rows[1:]
    col = {n: k for k, n in enumerate(head)}
    out = {n: [] for n in ("eps_a", "q_kPa", "p_kPa", "eps_v")}
    for r in body:
        for n in out:
            out[n].append(float(r[col[n]]))
    return out


def on_grid(c, name, grid):
    x, y = c["eps_a"], c[name]
    out, j = [], 0
    for g in grid:
        while j + 1 < len(x) and x[j + 1] < g:
            j += 1
        if j + 1 >= len(x) or g > x[-1]:
            out.append(float("nan"))
            continue
        t = (g - x[j]) / (x[j + 1] - x[j]) if x[j + 1] > x[j] else 0.0
        out.append(y[j] + t * (y[j + 1] - y[j]))
    return out


def rms(a, b):
    d = [(u - v) ** 2 for u, v in zip(a, b) if math.isfinite(u) and math.isfinite(v)]
    return math.sqrt(sum(d) / len(d)) if d else float("nan")


MEASURES = (("q_kPa", "q (kPa)", 1.0), ("p_kPa", "p' (kPa)", 1.0), ("eps_v", "eps_v (%)", 100.0))
measures = MEASURES


def read_curves(study, names, grid):
    curves = {}
    for n in dict.fromkeys(names):
        p = os.path.join(study, n, "history.csv")
        if not os.path.exists(os.path.join(study, n, "summary.json")):
            sys.exit(f"compare.py: {os.path.join(study, n)}: no summary.json (the test is not finished)")
        c = curve(p)
        curves[n] = {m: on_grid(c, m, grid) for m in ("q_kPa", "p_kPa", "eps_v")}
    return curves


def pair_scatter(curves, names, m, scale):
    pairs = [rms(curves[s][m], curves[t][m]) * scale for s, t in itertools.combinations(names, 2)]
    return sum(pairs) / len(pairs), pairs


def mean_curve(curves, names, m):
    cols = list(zip(*(curves[n][m] for n in names)))
    return [sum(c) / len(c) if all(math.isfinite(x) for x in c) else float("nan") for c in cols]


def compare_means(a, grid):
    base, lever = a.seeds.split(","), a.lever_seeds.split(",")
    if len(base) < 2 or len(base) != len(lever):
        sys.exit("compare.py: --means needs --seeds and --lever-seeds of the same length, at least 2 each")
    curves = read_curves(a.study, base + lever, grid)
    chance = math.sqrt(1.0 / len(base))
    print(f"grid: eps_a = 0.2 % ... {100 * a.end:.1f} %, {len(grid)} points; {len(base)} seeds per setting; "
          f"chance level of the means' difference {chance:.2f} x scatter")
    verdict = True
    for m, label, scale in MEASURES:
        sa, pa = pair_scatter(curves, base, m, scale)
        sb, pb = pair_scatter(curves, lever, m, scale)
        scatter = 0.5 * (sa + sb)
        if scatter < 1e-9:
            print(f"{label:>10}: 0 to round-off in every test (a constant-volume test): not compared")
            continue
        d = rms(mean_curve(curves, base, m), mean_curve(curves, lever, m)) * scale
        ok = d < scatter
        verdict = verdict and ok
        print(f"{label:>10}: scatter base {sa:.4g} (pairs {', '.join(f'{p:.4g}' for p in pa)}), "
              f"lever {sb:.4g} (pairs {', '.join(f'{p:.4g}' for p in pb)}); means differ by {d:.4g} = "
              f"{d / scatter:.2f} x scatter (chance {chance:.2f}): {'below the scatter' if ok else 'NOT below the scatter'}")
    return 0 if verdict else 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("study")
    ap.add_argument("--seeds", default="t4-seed4,t4-seed14,t4-seed24")
    ap.add_argument("--base", default="t4-seed4")
    ap.add_argument("--levers", default="rate_half,mass_half")
    ap.add_argument("--end", type=float, default=0.2)
    ap.add_argument("--means", action="store_true", help="compare the mean curves of --seeds and --lever-seeds")
    ap.add_argument("--lever-seeds", default="", help="with --means: the same seeds with the lever halved")
    a = ap.parse_args()
    grid = [k * 0.002 for k in range(1, int(round(a.end / 0.002)) + 1)]
    if a.means:
        return compare_means(a, grid)
    names = a.seeds.split(",") + [a.base] + a.levers.split(",")
    curves = read_curves(a.study, names, grid)
    seeds = a.seeds.split(",")
    print(f"grid: eps_a = 0.2 % ... {100 * a.end:.1f} %, {len(grid)} points")
    scatter = {}
    for m, label, scale in measures:
        pairs = [rms(curves[s][m], curves[t][m]) * scale for s, t in itertools.combinations(seeds, 2)]
        scatter[m] = sum(pairs) / len(pairs)
        print(f"scatter {label:>10}: {scatter[m]:9.4g}  (pairs: {', '.join(f'{p:.4g}' for p in pairs)})")
    # An undrained test holds eps_v at 0 (round-off, 1e-14 %): no scatter to compare with.
    constant_volume = scatter["eps_v"] < 1e-9
    if constant_volume:
        print("eps_v is 0 to round-off in every seed (a constant-volume test): not compared")
    verdict = True
    for lever in a.levers.split(","):
        for m, label, scale in measures:
            if m == "eps_v" and constant_volume:
                continue
            d = rms(curves[lever][m], curves[a.base][m]) * scale
            ok = d < scatter[m] or (d == 0 and scatter[m] == 0)
            verdict = verdict and ok
            print(f"{lever:>10} {label:>10}: {d:9.4g}  ({d / scatter[m] if scatter[m] > 0 else 0:.2f} x scatter) "
                  f"{'below the scatter' if ok else 'NOT below the scatter'}")
    return 0 if verdict else 1


if __name__ == "__main__":
    sys.exit(main())
