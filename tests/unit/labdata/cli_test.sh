#!/bin/sh
# End to end: `grainlab analyze` reads a lab column in the unit its header names, and a unit it
# cannot convert is bad input (exit 2) named with file and column. Usage: cli_test.sh GRAINLAB_EXE SOURCE_DIR
set -u
exe=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# The same test in kPa and in MPa (the example mapping says stress_unit = "kPa"): the same q_s.
printf 'Axial strain (%%),Deviator stress (kPa),Pore pressure (kPa),Cell pressure (kPa)\n' > "$tmp/kpa.csv"
printf 'Axial strain (%%),Deviator stress (MPa),Pore pressure (kPa),Cell pressure (kPa)\n' > "$tmp/mpa.csv"
i=0
while [ $i -le 25 ]; do
  q=$(awk -v i=$i 'BEGIN { e = i / 100; printf "%.6f", 300 * e / (0.02 + e) }')
  u=$(awk -v i=$i 'BEGIN { e = i / 100; printf "%.6f", 200 + 100 * e / (0.05 + e) }')
  printf '%s,%s,%s,600\n' "$i" "$q" "$u" >> "$tmp/kpa.csv"
  printf '%s,%s,%s,600\n' "$i" "$(awk -v q=$q 'BEGIN { printf "%.9f", q / 1000 }')" "$u" >> "$tmp/mpa.csv"
  i=$((i + 1))
done
for f in kpa mpa; do
  "$exe" analyze "$tmp/$f.csv" --mapping "$src/examples/lab/mapping.toml" --format csv >"$tmp/$f.out" 2>"$tmp/$f.err" \
    || fail "$f.csv: exit $?: $(cat "$tmp/$f.err")"
done
# Same results apart from the file name column.
sed 's/[^,]*kpa.csv//' "$tmp/kpa.out" > "$tmp/kpa.cmp"
sed 's/[^,]*mpa.csv//' "$tmp/mpa.out" > "$tmp/mpa.cmp"
cmp -s "$tmp/kpa.cmp" "$tmp/mpa.cmp" \
  || fail "MPa file gives other results: $(diff "$tmp/kpa.cmp" "$tmp/mpa.cmp" | head -5)"
grep -q "column 2 ('Deviator stress (MPa)') read in MPa as its header says" "$tmp/mpa.err" || fail "no unit warning"

# A force unit on the deviator column: exit 2, file and column named.
sed '1s/(kPa)/(kN)/' "$tmp/kpa.csv" > "$tmp/kn.csv"
"$exe" analyze "$tmp/kn.csv" --mapping "$src/examples/lab/mapping.toml" >/dev/null 2>"$tmp/kn.err"; rc=$?
[ $rc -eq 2 ] || fail "kN deviator: exit $rc, expected 2"
grep -q "kn.csv:1: column 2 ('Deviator stress (kN)'): 'kN' is a force unit" "$tmp/kn.err" \
  || fail "kN message: $(cat "$tmp/kn.err")"
echo "cli_test: all checks passed"
