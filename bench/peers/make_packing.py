#!/usr/bin/python3
"""Make a dense, confined test packing in grainlab's plain-text export format.

Benchmark input only (no physics claims). The spheres sit on a simple cubic lattice of
spacing s = 2*R (R = nominal radius). Each sphere gets radius R + e_i, with e_i drawn
uniformly from [c - a/2, c + a/2]: a neighbour pair overlaps (is in contact) when
e_i + e_j > 0, so a chosen fraction of the 3 lattice neighbour pairs per sphere touches
(overlap at most a + 2c, i.e. ~1e-8 m as in the 400 kPa state of the study) and the
rest are separated by a gap far below the neighbour skin, like the real assembly
(1.8 contacts and 1.5 non-touching neighbour pairs per sphere). The box faces are at
s/2 outside the outer lattice planes, so outer spheres touch a wall when e_i > 0.

Output: first line '# box xmin ymin zmin xmax ymax zmax' (m), then 'x y z r' (m) per line.

  make_packing.py NX NY NZ -o FILE [--radius 4.5e-4] [--max-overlap 2e-8]
                  [--touch-fraction 0.55] [--seed 1] [--shuffle]
"""
import argparse
import math
import random
import sys


def offset_ratio(p):
    """t = 2c/a such that P(e_i + e_j > 0) = p for e uniform in [c - a/2, c + a/2].

    X = (e_i + e_j - 2c)/a is triangular on [-1, 1]; P(X > -t) = 1 - (1 - t)^2 / 2 for
    0 <= t <= 1 (p >= 0.5) and (1 + t)^2 / 2 for -1 <= t <= 0 (p <= 0.5).
    """
    if p >= 0.5:
        return 1.0 - math.sqrt(2.0 * (1.0 - p))
    return math.sqrt(2.0 * p) - 1.0


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("n", nargs=3, type=int, metavar=("NX", "NY", "NZ"))
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--radius", type=float, default=4.5e-4, help="nominal radius R (m)")
    ap.add_argument("--max-overlap", type=float, default=2.0e-8,
                    help="largest sphere-sphere overlap (m)")
    ap.add_argument("--touch-fraction", type=float, default=0.55,
                    help="fraction of lattice neighbour pairs in contact (0..1)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--shuffle", action="store_true",
                    help="write spheres in random order (default: lattice order)")
    args = ap.parse_args()

    nx, ny, nz = args.n
    if min(nx, ny, nz) < 1 or args.radius <= 0 or args.max_overlap <= 0:
        sys.exit("make_packing.py: need NX NY NZ >= 1, radius > 0, max-overlap > 0")
    if not 0.0 < args.touch_fraction < 1.0:
        sys.exit("make_packing.py: touch-fraction must be in (0, 1)")

    t = offset_ratio(args.touch_fraction)
    a = args.max_overlap / (1.0 + t)  # max overlap = a + 2c = a (1 + t)
    c = 0.5 * a * t
    s = 2.0 * args.radius
    rng = random.Random(args.seed)

    spheres = []
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                r = args.radius + c + a * (rng.random() - 0.5)
                spheres.append(((i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s, r))
    if args.shuffle:
        rng.shuffle(spheres)

    with open(args.output, "w") as f:
        f.write("# box %.17g %.17g %.17g %.17g %.17g %.17g\n" % (0.0, 0.0, 0.0, nx * s, ny * s, nz * s))
        f.write("# simple cubic test packing %dx%dx%d, R=%g m, max overlap %g m, touch fraction %g, "
                "seed %d%s\n" % (nx, ny, nz, args.radius, args.max_overlap, args.touch_fraction,
                                 args.seed, ", shuffled" if args.shuffle else ""))
        for x, y, z, r in spheres:
            f.write("%.17g %.17g %.17g %.17g\n" % (x, y, z, r))
    print("%s: %d spheres, box %.4g x %.4g x %.4g m" % (args.output, len(spheres), nx * s, ny * s, nz * s),
          file=sys.stderr)


if __name__ == "__main__":
    main()
