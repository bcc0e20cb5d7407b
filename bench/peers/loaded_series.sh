#!/usr/bin/env bash
# grainlab against LIGGGHTS 3.8 on the same loaded assembly, interleaved, with the ratio per round.
#
#   bench/peers/loaded_series.sh [-n ROUNDS] [-g GRAINLAB] [-c CACHE] CASE[:STEPS] ...
#
# For each CASE of `grainlab bench` (cu1.1-2429, cu1.1-18k, cu5-16k): the assembly is exported as
# a text packing once, then every round runs `grainlab bench --case CASE --threads 1 --steps STEPS`
# and bench/peers/liggghts_loaded.sh on its packing with grainlab's Δt, one after the other, and
# takes the ratio of their particle-steps per second in that round (the machine's speed drifts
# between rounds; a ratio of two runs side by side in time does not). Every JSON line goes to
# stderr; stdout gets one JSON line per case with the medians over the rounds.
# Defaults: 3 rounds, build/grainlab, build/bench-cache, STEPS = 4.8e7 / N (about 5 s of grainlab).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rounds=3; grainlab=build/grainlab; cache=build/bench-cache
while getopts "n:g:c:" o; do
    case $o in n) rounds=$OPTARG ;; g) grainlab=$OPTARG ;; c) cache=$OPTARG ;; *) exit 2 ;; esac
done
shift $((OPTIND - 1))
[[ $# -ge 1 ]] || { echo "usage: $0 [-n ROUNDS] [-g GRAINLAB] [-c CACHE] CASE[:STEPS] ..." >&2; exit 2; }
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "$0: ROUNDS must be a positive integer, got '$rounds'" >&2; exit 2; }
[[ -x "$grainlab" ]] || { echo "$0: '$grainlab' is not an executable (build first, or give -g)" >&2; exit 2; }
work="$(mktemp -d "${TMPDIR:-/tmp}/loaded_series.XXXXXX")"; trap 'rm -rf "$work"' EXIT

for spec in "$@"; do
    IFS=: read -r case steps <<< "$spec"
    "$grainlab" bench --case "$case" --cache "$cache" --steps 10 --json --export-packing "$work/$case.txt" \
        > "$work/$case.export.json" || { echo "$0: grainlab bench --case $case failed" >&2; exit 1; }
    n=$(grep -cv '^\s*\(#\|$\)' "$work/$case.txt")
    [[ -n "$steps" ]] || steps=$(( (48000000 + n - 1) / n ))
    dt=$(/usr/bin/python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['dt_s']))" "$work/$case.export.json")
    for ((i = 1; i <= rounds; i++)); do
        "$grainlab" bench --case "$case" --cache "$cache" --threads 1 --steps "$steps" --json \
            | /usr/bin/python3 -c "import json,sys; d=json.load(sys.stdin); d['code']='grainlab'; print(json.dumps(d))" \
            | tee -a "$work/$case.grainlab" >&2
        "$here/liggghts_loaded.sh" "$work/$case.txt" "$steps" "$dt" 2>/dev/null | tee -a "$work/$case.liggghts" >&2
        echo "# $case round $i done, $(uptime)" >&2
    done
    /usr/bin/python3 - "$case" "$work/$case.grainlab" "$work/$case.liggghts" <<'PY'
import json, statistics, sys
case, g, l = sys.argv[1], [json.loads(s) for s in open(sys.argv[2])], [json.loads(s) for s in open(sys.argv[3])]
rg = [d["particle_steps_per_s"] for d in g]; rl = [d["particle_steps_per_s"] for d in l]
print(json.dumps({"case": case, "particles": g[0]["particles"], "steps": g[0]["steps"], "dt_s": g[0]["dt_s"],
                  "rounds": len(rg), "grainlab_median": statistics.median(rg), "liggghts_median": statistics.median(rl),
                  "ratio_median": statistics.median(a / b for a, b in zip(rg, rl)),
                  "ratios": [a / b for a, b in zip(rg, rl)],
                  "contacts": {"grainlab": g[-1].get("contacts"), "liggghts": l[-1].get("contacts")},
                  "neighbour_pairs": {"grainlab": g[-1].get("neighbour_pairs"), "liggghts": l[-1].get("neighbor_pairs")}}))
PY
done
