#!/usr/bin/env bash
# Time YADE 2023.02 (Debian package `yade`) on a grainlab packing export.
#
#   bench/peers/yade_bench.sh PACKING_FILE STEPS [THREADS]
#
# Same packing format and physics as liggghts_bench.sh (see bench/peers/README.md).
# THREADS: OpenMP threads (yade -j), default 1. Prints ONE JSON line on stdout.
# Environment: YADE (binary, default yade), YADE_SKIN (m, default 0.1 * median diameter).
# Exit: 0 success, 1 failed run, 2 bad input.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage() { echo "usage: $0 PACKING_FILE STEPS [THREADS]" >&2; exit 2; }
[[ $# -ge 2 && $# -le 3 ]] || usage
packing="$1"; steps="$2"; threads="${3:-1}"
[[ -r "$packing" ]] || { echo "$0: cannot read packing file '$packing'" >&2; exit 2; }
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || { echo "$0: STEPS must be a positive integer, got '$steps'" >&2; exit 2; }
[[ "$threads" =~ ^[1-9][0-9]*$ ]] || { echo "$0: THREADS must be a positive integer, got '$threads'" >&2; exit 2; }
bin="${YADE:-yade}"
command -v "$bin" >/dev/null || { echo "$0: '$bin' not found (apt-get install yade)" >&2; exit 1; }
work="$(mktemp -d "${TMPDIR:-/tmp}/yade_bench.XXXXXX")"
trap 'rm -rf "$work"' EXIT
packing_abs="$(cd "$(dirname "$packing")" && pwd)/$(basename "$packing")"
echo "yade_bench: $packing, $steps steps, $threads thread(s)" >&2
status=0
(cd "$work" && OMP_NUM_THREADS="$threads" "$bin" -n -j "$threads" -x "$here/yade_bench.py" \
    "$packing_abs" "$steps" "$work/result.json" "${YADE_SKIN:-}") > "$work/log.txt" 2>&1 || status=$?
if [[ $status -ne 0 || ! -s "$work/result.json" ]]; then
    echo "$0: YADE failed (exit $status); last lines:" >&2
    tail -n 20 "$work/log.txt" >&2
    exit 1
fi
cat "$work/result.json"; echo
