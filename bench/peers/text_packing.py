"""grainlab's plain-text packing (`# box xmin ymin zmin xmax ymax zmax`, then `x y z r` per line,
SI; other `#` lines are comments), read by every peer script (liggghts_bench.sh, yade_bench.py,
yade_triaxial.py). A bad file raises ValueError('FILE:LINE: what was expected')."""
import math


def read_text_packing(path):
    """Returns (box, spheres): box = [xmin, ymin, zmin, xmax, ymax, zmax], spheres = [(x, y, z, r)]."""
    def fail(lineno, msg):
        raise ValueError("%s:%d: %s" % (path, lineno, msg))

    def inside(c):
        return all(box[k] <= v <= box[k + 3] for k, v in enumerate(c))

    box, spheres = None, []
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                w = s[1:].split()
                if w and w[0] == "box":
                    if box is not None:
                        fail(lineno, "second '# box' line")
                    try:
                        box = [float(v) for v in w[1:]]
                    except ValueError:
                        fail(lineno, "expected '# box xmin ymin zmin xmax ymax zmax' (numbers)")
                    if (len(box) != 6 or not all(math.isfinite(v) for v in box)
                            or not all(box[i] < box[i + 3] for i in range(3))):
                        fail(lineno, "expected '# box xmin ymin zmin xmax ymax zmax' with min < max")
                continue
            w = s.split()
            if len(w) != 4:
                fail(lineno, "expected 'x y z r' (4 numbers), got %d fields" % len(w))
            try:
                x, y, z, r = (float(v) for v in w)
            except ValueError:
                fail(lineno, "expected 'x y z r' (numbers)")
            if not all(math.isfinite(v) for v in (x, y, z, r)) or r <= 0:
                fail(lineno, "need finite x y z and r > 0")
            if box is not None and not inside((x, y, z)):
                fail(lineno, "sphere centre outside the '# box' (the box line must come first)")
            spheres.append((x, y, z, r))
    if box is None:
        fail(1, "missing '# box xmin ymin zmin xmax ymax zmax' line")
    if not spheres:
        fail(1, "no spheres")
    if not all(inside(sp[:3]) for sp in spheres):
        fail(1, "the '# box' line must come before the spheres")
    return box, spheres


def median_diameter(spheres):
    """The number median of 2r over the packing [m] (the peers' skin is 0.1 of it)."""
    d = sorted(2 * s[3] for s in spheres)
    n = len(d)
    return d[n // 2] if n % 2 else 0.5 * (d[n // 2 - 1] + d[n // 2])


def write_liggghts_data(spheres, bounds, path, source):
    """A LIGGGHTS data file (atom_style granular, type 1 = spheres of density 2500 kg/m^3, two atom
    types: 2 = walls) with the simulation box `bounds` = [(xlo, xhi), (ylo, yhi), (zlo, zhi)]."""
    with open(path, "w") as g:
        g.write("LIGGGHTS data from %s\n\n%d atoms\n2 atom types\n\n" % (source, len(spheres)))
        for (lo, hi), a in zip(bounds, "xyz"):
            g.write("%.17g %.17g %slo %shi\n" % (lo, hi, a, a))
        g.write("\nAtoms\n\n")
        for i, (x, y, z, r) in enumerate(spheres, 1):
            g.write("%d 1 %.17g 2500 %.17g %.17g %.17g\n" % (i, 2 * r, x, y, z))
