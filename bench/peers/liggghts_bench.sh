#!/usr/bin/env bash
# Time LIGGGHTS 3.8 (Debian package `liggghts`) on a grainlab packing export.
#
#   bench/peers/liggghts_bench.sh PACKING_FILE STEPS [THREADS]
#
# PACKING_FILE: grainlab plain-text export ('# box xmin ymin zmin xmax ymax zmax', then
# 'x y z r' per sphere, SI; '#' lines are comments). STEPS: time steps to time.
# THREADS: MPI ranks (LIGGGHTS-PUBLIC has no threads; default 1 = serial run).
# Prints ONE JSON line on stdout; progress and errors go to stderr.
# Environment: LIGGGHTS (binary, default liggghts),
# LIGGGHTS_SKIN (m, default 0.1 * median diameter), LIGGGHTS_KEEP=1 keeps the work folder,
# LIGGGHTS_MPIRUN=1 starts even a 1-rank run through mpirun (default: plain serial start).
# Exit: 0 success, 1 failed run, 2 bad input.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage() { echo "usage: $0 PACKING_FILE STEPS [THREADS]" >&2; exit 2; }
[[ $# -ge 2 && $# -le 3 ]] || usage
packing="$1"; steps="$2"; threads="${3:-1}"
[[ -r "$packing" ]] || { echo "$0: cannot read packing file '$packing'" >&2; exit 2; }
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || { echo "$0: STEPS must be a positive integer, got '$steps'" >&2; exit 2; }
[[ "$threads" =~ ^[1-9][0-9]*$ ]] || { echo "$0: THREADS must be a positive integer, got '$threads'" >&2; exit 2; }
bin="${LIGGGHTS:-liggghts}"
command -v "$bin" >/dev/null || { echo "$0: '$bin' not found (apt-get install liggghts)" >&2; exit 1; }
newton=off  # LIGGGHTS: "Pair granular with shear history requires newton pair off"

work="$(mktemp -d "${TMPDIR:-/tmp}/liggghts_bench.XXXXXX")"
if [[ "${LIGGGHTS_KEEP:-0}" != 1 ]]; then trap 'rm -rf "$work"' EXIT; else echo "work folder: $work" >&2; fi

# Convert the packing to a LIGGGHTS data file; prints 'N d50 xlo xhi ylo yhi zlo zhi'.
read -r natoms d50 xlo xhi ylo yhi zlo zhi < <(
/usr/bin/python3 - "$packing" "$work/packing.data" "$here" <<'PY'
import sys
src, dst = sys.argv[1], sys.argv[2]
sys.path.insert(0, sys.argv[3])
from text_packing import read_text_packing, median_diameter, write_liggghts_data
try:
    box, spheres = read_text_packing(src)
except (OSError, ValueError) as err:
    sys.stderr.write("%s\n" % err); sys.exit(2)
write_liggghts_data(spheres, [(box[k], box[k + 3]) for k in range(3)], dst, src)
print(len(spheres), repr(median_diameter(spheres)), *(repr(v) for k in range(3) for v in (box[k], box[k+3])))
PY
) || { echo "$0: could not convert '$packing'" >&2; exit 2; }
[[ -n "${natoms:-}" ]] || { echo "$0: could not convert '$packing'" >&2; exit 2; }

skin="${LIGGGHTS_SKIN:-$(/usr/bin/python3 -c "print(repr(0.1*$d50))")}"
echo "liggghts_bench: $natoms spheres, d50 = $d50 m, skin = $skin m, $steps steps, $threads rank(s), newton $newton" >&2

args=(-echo none -screen none -log "$work/log.liggghts" -in "$here/liggghts_bench.in"
      -var datafile "$work/packing.data" -var steps "$steps" -var skin "$skin"
      -var xlo "$xlo" -var xhi "$xhi" -var ylo "$ylo" -var yhi "$yhi" -var zlo "$zlo" -var zhi "$zhi")
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
status=0
# The subshell's `times` gives the CPU seconds (user + sys) of the whole LIGGGHTS process tree.
(cd "$work" && if [[ "$threads" == 1 && "${LIGGGHTS_MPIRUN:-0}" != 1 ]]; then "$bin" "${args[@]}"; else mpirun -np "$threads" "$bin" "${args[@]}"; fi
 rc=$?; times > "$work/times.txt"; exit $rc) > "$work/stdout.txt" 2>&1 || status=$?
if [[ $status -ne 0 ]] || ! grep -q '^Loop time of' "$work/log.liggghts" 2>/dev/null; then
    echo "$0: LIGGGHTS failed (exit $status); last lines:" >&2
    tail -n 20 "$work/log.liggghts" "$work/stdout.txt" >&2 2>/dev/null || true
    exit 1
fi

/usr/bin/python3 - "$work/log.liggghts" "$steps" "$skin" "$newton" "$threads" "$work/times.txt" <<'PY'
import json, re, sys
log, steps, skin, newton, ranks = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4], int(sys.argv[5])
text = open(log).read()
def cpu_seconds(path):
    """Children line of bash `times`: '0m1.234s 0m0.010s' -> user + sys seconds."""
    try:
        lines = open(path).read().split("\n")
        return sum(int(m) * 60 + float(sec) for m, sec in re.findall(r"(\d+)m([\d.]+)s", lines[1]))
    except (OSError, IndexError, ValueError):
        return None
m = re.search(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", text, re.M)
wall, nsteps, natoms = float(m.group(1)), int(m.group(3)), int(m.group(4))
# thermo lines: step atoms ke rke pairs walls (first at step 0, last at the final step)
rows = [l.split() for l in text.splitlines() if re.match(r"^\s*\d+\s+\d+\s+\S+\s+\S+\s+\S+\s+\S+\s*$", l)]
out = {"code": "liggghts", "particles": natoms, "steps": nsteps, "wall_s": wall,
       "particle_steps_per_s": natoms * nsteps / wall}
if rows:
    last = rows[-1]
    out["contacts"] = int(round(float(last[4])))
    out["wall_contacts"] = int(round(float(last[5])))
    out["contacts_start"] = int(round(float(rows[0][4])))
def grab(pat, conv=float):
    mm = re.search(pat, text, re.M)
    return conv(mm.group(1)) if mm else None
nb = grab(r"^Total # of neighbors = (\d+)", int)
if nb is not None: out["neighbor_pairs"] = nb
nb = grab(r"^Neighbor list builds = (\d+)", int)
if nb is not None: out["neighbor_builds"] = nb
pt = grab(r"^Pair\s+time \(%\) = \S+ \((\S+)\)")
if pt is not None: out["pair_time_pct"] = pt
ver = grab(r"^(LIGGGHTS \(Version [^)]*\))", str)
if ver: out["version"] = ver
cpu = cpu_seconds(sys.argv[6])
if cpu is not None: out["process_cpu_s"] = round(cpu, 3)  # whole process, set-up included
out.update({"ranks": ranks, "dt_s": 8.26e-8, "skin_m": skin, "newton": newton})
print(json.dumps(out))
PY
