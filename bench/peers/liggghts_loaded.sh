#!/usr/bin/env bash
# Time LIGGGHTS 3.8 (Debian package `liggghts`) on a LOADED grainlab assembly: consolidated at
# 400 kPa by a wall servo, then held by it (bench/peers/liggghts_loaded.in has the physics).
#
#   bench/peers/liggghts_loaded.sh PACKING_FILE STEPS [DT_S]
#
# PACKING_FILE: grainlab's text export of a bench assembly (`grainlab bench --export-packing`),
# which is at 400 kPa already; LIGGGHTS re-loads it with its own servo (the export has no
# contact history), then times STEPS steps of the servo hold after 1000 untimed ones.
# DT_S: the time step (default 6.56e-8 s, grainlab's automatic Δt of the cu1.1 cases: pass the
# bench's "dt_s" so both codes take the same step). One serial LIGGGHTS process.
# Prints ONE JSON line on stdout (progress on stderr). Exit: 0 success, 1 failed run, 2 bad input.
# Environment: LIGGGHTS (binary), LIGGGHTS_KEEP=1 keeps the work folder, LIGGGHTS_CONS (servo
# steps per consolidation chunk, default 10000), LIGGGHTS_MAXCONS (chunks at most, default 5).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage() { echo "usage: $0 PACKING_FILE STEPS [DT_S]" >&2; exit 2; }
[[ $# -ge 2 && $# -le 3 ]] || usage
packing="$1"; steps="$2"; dt="${3:-6.56e-8}"
[[ -r "$packing" ]] || { echo "$0: cannot read packing file '$packing'" >&2; exit 2; }
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || { echo "$0: STEPS must be a positive integer, got '$steps'" >&2; exit 2; }
/usr/bin/python3 -c "import math,sys; v=float(sys.argv[1]); sys.exit(0 if math.isfinite(v) and 0 < v < 1e-5 else 1)" "$dt" 2>/dev/null ||
  { echo "$0: DT_S must be a time step in (0, 1e-5) s, got '$dt'" >&2; exit 2; }
bin="${LIGGGHTS:-liggghts}"
command -v "$bin" >/dev/null || { echo "$0: '$bin' not found (apt-get install liggghts)" >&2; exit 1; }

work="$(mktemp -d "${TMPDIR:-/tmp}/liggghts_loaded.XXXXXX")"
if [[ "${LIGGGHTS_KEEP:-0}" != 1 ]]; then trap 'rm -rf "$work"' EXIT; else echo "work folder: $work" >&2; fi

# The data file, six square STL walls at the box faces (15 % wider than the box, so the spheres
# never meet an edge), and walls.inc; prints 'N d50'.
read -r natoms d50 < <(
/usr/bin/python3 - "$packing" "$work" "$here" <<'PY'
import sys
src, out = sys.argv[1], sys.argv[2]
sys.path.insert(0, sys.argv[3])
from text_packing import read_text_packing, median_diameter, write_liggghts_data
try:
    box, spheres = read_text_packing(src)
except (OSError, ValueError) as err:
    sys.stderr.write("%s\n" % err); sys.exit(2)
n, d50 = len(spheres), median_diameter(spheres)
lo3, hi3 = box[:3], box[3:]
span = max(hi3[k] - lo3[k] for k in range(3))
lo, hi = min(lo3) - 0.15 * span, max(hi3) + 0.15 * span
write_liggghts_data(spheres, [(lo, hi)] * 3, out + "/pack.data", src)
def stl(path, axis, pos, a, b):
    o = [k for k in range(3) if k != axis]
    def vertex(u, v):
        p = [0.0] * 3; p[axis] = pos; p[o[0]] = u; p[o[1]] = v
        return "vertex %.17g %.17g %.17g\n" % tuple(p)
    nrm = [0] * 3; nrm[axis] = 1
    with open(path, "w") as g:
        g.write("solid w\n")
        for tri in (((a, a), (b, a), (b, b)), ((a, a), (b, b), (a, b))):
            g.write("facet normal %d %d %d\nouter loop\n" % tuple(nrm))
            for u, v in tri: g.write(vertex(u, v))
            g.write("endloop\nendfacet\n")
        g.write("endsolid w\n")
m = 0.01 * span
names = ["x0", "x1", "y0", "y1", "z0", "z1"]
walls = [lo3[0], hi3[0], lo3[1], hi3[1], lo3[2], hi3[2]]
for k, nm in enumerate(names):
    stl("%s/w%s.stl" % (out, nm), k // 2, walls[k], lo + m, hi - m)
with open(out + "/walls.inc", "w") as g:
    for k, nm in enumerate(names):
        g.write("variable %s0 equal %.17g\n" % (nm, walls[k]))
    g.write("variable natoms0 equal %d\nvariable d50 equal %.17g\n" % (n, d50))
print(n, repr(d50))
PY
) || { echo "$0: could not convert '$packing'" >&2; exit 2; }
[[ -n "${natoms:-}" ]] || { echo "$0: could not convert '$packing'" >&2; exit 2; }
skin="$(/usr/bin/python3 -c "print(repr(0.1*$d50))")"
echo "liggghts_loaded: $natoms spheres, d50 = $d50 m, skin = $skin m, dt = $dt s, $steps timed steps" >&2

status=0
# (-screen none would crash LIGGGHTS 3.8 when it reads the STL meshes: it prints to the screen.)
(cd "$work" && "$bin" -echo none -log "$work/log.liggghts" -in "$here/liggghts_loaded.in" \
   -var DIR "$work" -var DT "$dt" -var SKIN "$skin" -var NSTEPS "$steps" \
   -var CONS "${LIGGGHTS_CONS:-10000}" -var MAXCONS "${LIGGGHTS_MAXCONS:-5}"
 rc=$?; times > "$work/times.txt"; exit $rc) > "$work/stdout.txt" 2>&1 || status=$?
if [[ $status -ne 0 ]] || ! grep -q '^BENCHDONE' "$work/log.liggghts" 2>/dev/null; then
    echo "$0: LIGGGHTS failed (exit $status); last lines:" >&2
    tail -n 20 "$work/log.liggghts" "$work/stdout.txt" >&2 2>/dev/null || true
    exit 1
fi

/usr/bin/python3 - "$work/log.liggghts" "$dt" "$skin" <<'PY'
import json, re, sys
text = open(sys.argv[1]).read()
loops = re.findall(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", text, re.M)
wall, _, nsteps, natoms = loops[-1]
wall, nsteps, natoms = float(wall), int(nsteps), int(natoms)
def fields(tag):
    m = re.search(r"^%s (.*)$" % tag, text, re.M)
    return {k: float(v) for k, v in re.findall(r"(\w+)=(\S+)", m.group(1))} if m else {}
cons, done = fields("CONSOLIDATED"), fields("BENCHDONE")
out = {"code": "liggghts", "protocol": "loaded (servo hold at 400 kPa)", "particles": natoms,
       "steps": nsteps, "wall_s": wall, "particle_steps_per_s": natoms * nsteps / wall,
       "dt_s": float(sys.argv[2]), "skin_m": float(sys.argv[3]),
       "consolidation_steps": int(cons.get("steps", 0)), "consolidated": cons.get("conv") == 1.0,
       "contacts": int(round(done.get("Nc", 0))), "coordination": done.get("Z"),
       "p_kPa": done.get("p", 0) / 1e3,
       "sigma_kPa": [done.get(k, 0) / 1e3 for k in ("sx", "sy", "sz")], "unbalanced": done.get("unb")}
m = re.findall(r"^Pair\s+time \(%\) = \S+ \((\S+)\)", text, re.M)
if m: out["pair_time_pct"] = float(m[-1])
nb = re.findall(r"^Total # of neighbors = (\d+)", text, re.M)
if nb: out["neighbor_pairs"] = int(nb[-1])
ver = re.search(r"^(LIGGGHTS \(Version [^)]*\))", text, re.M)
if ver: out["version"] = ver.group(1)
print(json.dumps(out))
PY
