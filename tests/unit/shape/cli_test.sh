#!/usr/bin/env bash
# grainlab shape at the command line: files written, JSON on stdout, exit codes (0 ok, 1 no
# grains, 2 bad input), never overwriting. Usage: cli_test.sh GRAINLAB SHAPE_MAKE_GRAINS
set -u
gl=$1 make=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
fail=0
check() {  # check EXPECTED_RC DESCRIPTION -- command...
  local want=$1 what=$2
  shift 3
  "$@" >out.txt 2>err.txt
  local rc=$?
  if [[ $rc != "$want" ]]; then
    echo "FAIL: $what: exit $rc, expected $want"; cat err.txt; fail=1
  else
    echo "ok: $what (exit $rc)"
  fi
}
"$make" grains.png 600 400 24 4 >/dev/null 2>&1 || { echo "cannot make test image"; exit 1; }
"$make" grains.jpg 600 400 24 4 --dark >/dev/null 2>&1 || exit 1
check 0 "PNG + JPEG to -o res" -- "$gl" shape grains.png grains.jpg --pixel-size 0.01 -o res
for f in grains.csv summary.json beta_histogram.csv beta_histogram.svg overlay_grains.png overlay_grains-2.png; do
  [[ -s res/$f ]] || { echo "FAIL: res/$f missing"; fail=1; }
done
rows=$(($(wc -l <res/grains.csv) - 1))
[[ $rows == 48 ]] || { echo "FAIL: grains.csv has $rows rows, expected 48"; fail=1; }
head -1 res/grains.csv | grep -q ',L_M_mm,L_m_mm$' || { echo "FAIL: no mm columns"; fail=1; }
check 2 "refuses to overwrite res" -- "$gl" shape grains.png -o res
check 0 "--json" -- "$gl" shape grains.png --json -o res2
python3 -c 'import json,sys; d=json.load(open("out.txt")); assert d["summary"]["count"]==24, d["summary"]; assert d["images"][0]["grains_phase"]=="bright"' \
  || { echo "FAIL: --json output is not the expected JSON document"; fail=1; }
: >empty.png
check 2 "empty file" -- "$gl" shape empty.png -o res3
grep -q "empty.png: empty file" err.txt || { echo "FAIL: message does not name the empty file"; fail=1; }
echo "not an image" >text.png
check 2 "not an image" -- "$gl" shape text.png -o res3
check 2 "missing file" -- "$gl" shape nothere.png -o res3
check 2 "bad --threshold" -- "$gl" shape grains.png --threshold 1.5 -o res3
check 2 "bad --pixel-size" -- "$gl" shape grains.png --pixel-size 0 -o res3
check 1 "no grain above --min-area" -- "$gl" shape grains.png --min-area 1e9 -o res3
[[ ! -e res3/grains.csv ]] || { echo "FAIL: a failed run wrote results"; fail=1; }
exit $fail
