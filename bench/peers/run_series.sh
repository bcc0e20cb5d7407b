#!/usr/bin/env bash
# Median-of-N side-by-side series of the peer codes on one or more packings.
#
#   bench/peers/run_series.sh [-n RUNS] [-t THREADS] [-c liggghts,yade] PACKING[:STEPS_LIGGGHTS[:STEPS_YADE]] ...
#
# Runs are interleaved (code by code, packing by packing, repeated RUNS times) so that a
# burst of load on a shared machine hits all cases alike. Every individual JSON line goes to
# stderr; the medians (bench/peers/median.py) go to stdout. Default steps: LIGGGHTS 4.8e7 and
# YADE 7e6 particle-steps per run (a few seconds each on one core).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
runs=3; threads=1; codes=liggghts,yade
while getopts "n:t:c:" o; do
    case $o in n) runs=$OPTARG ;; t) threads=$OPTARG ;; c) codes=$OPTARG ;; *) exit 2 ;; esac
done
shift $((OPTIND - 1))
[[ $# -ge 1 ]] || { echo "usage: $0 [-n RUNS] [-t THREADS] [-c liggghts,yade] PACKING[:STEPS_L[:STEPS_Y]] ..." >&2; exit 2; }
all="$(mktemp)"; trap 'rm -f "$all"' EXIT
for ((i = 1; i <= runs; i++)); do
    for spec in "$@"; do
        IFS=: read -r pk sl sy <<< "$spec"
        [[ -r "$pk" ]] || { echo "$0: cannot read '$pk'" >&2; exit 2; }
        n=$(grep -cv '^\s*\(#\|$\)' "$pk")
        [[ -n "$sl" ]] || sl=$(( (48000000 + n - 1) / n ))
        [[ -n "$sy" ]] || sy=$(( (7000000 + n - 1) / n ))
        for code in ${codes//,/ }; do
            if [[ $code == liggghts ]]; then line=$("$here/liggghts_bench.sh" "$pk" "$sl" "$threads" 2>/dev/null)
            else line=$("$here/yade_bench.sh" "$pk" "$sy" "$threads" 2>/dev/null); fi
            echo "$line" | tee -a "$all" >&2
        done
    done
    echo "# run $i done, $(uptime)" >&2
done
"$here/median.py" < "$all"
