#!/bin/sh
# End-to-end checks of `grainlab grading`: exit codes, files, JSON on stdout, no overwrite.
# Usage: cli_test.sh GRAINLAB_EXE SOURCE_DIR
set -u
exe=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$exe" grading "$src/examples/gradings/cu_2.5.csv" --n 2000 --seed 4 --mix --e 0.539 --json -o "$tmp/a" >"$tmp/a.json" 2>"$tmp/a.err" \
  || fail "example run exit $?: $(cat "$tmp/a.err")"
for f in cu_2.5_target.csv cu_2.5_realised.csv cu_2.5_diameters.csv cu_2.5_mix.csv grading.svg summary.json; do
  [ -s "$tmp/a/$f" ] || fail "missing $f"
done
grep -q '"max_passing_error"' "$tmp/a.json" || fail "no max_passing_error in JSON"
grep -q '"dry_mass_g"' "$tmp/a.json" || fail "no dry_mass_g in JSON"
[ "$(head -c 1 "$tmp/a.json")" = "{" ] || fail "stdout is not one JSON document"
head -1 "$tmp/a/cu_2.5_target.csv" | grep -qx 'diameter_mm,passing_percent' || fail "target CSV header"
[ "$(wc -l < "$tmp/a/cu_2.5_diameters.csv")" -eq 2001 ] || fail "2000 diameters expected"
grep -qi 'nan' "$tmp/a/cu_2.5_realised.csv" && fail "NaN in realised CSV"
# The written target reads back.
"$exe" grading "$tmp/a/cu_2.5_target.csv" -o "$tmp/b" >/dev/null 2>&1 || fail "target CSV does not read back"

# Never overwrite: the same folder again is a failed run (1).
"$exe" grading "$src/examples/gradings/cu_2.5.csv" --n 2000 -o "$tmp/a" >/dev/null 2>&1; rc=$?
[ $rc -eq 1 ] || fail "rerun into the same folder: exit $rc, expected 1"

# Bad input: exit 2 with file:line in the message.
printf 'size_mm,percent_passing\n0.25,0\n0.5,30\n1,20\n2,100\n' > "$tmp/bad.csv"
"$exe" grading "$tmp/bad.csv" -o "$tmp/c" >/dev/null 2>"$tmp/c.err"; rc=$?
[ $rc -eq 2 ] || fail "bad file: exit $rc, expected 2"
grep -q 'bad.csv:4: column 2' "$tmp/c.err" || fail "bad file message: $(cat "$tmp/c.err")"
"$exe" grading --d50 0.9 --cu 0.5 -o "$tmp/d" >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "Cu < 1: exit $rc, expected 2"
"$exe" grading --d50 0.9 --cu 2 --mix --dr 42 --emax 1 --emin 0.6 -o "$tmp/e" >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "D_r in percent: exit $rc, expected 2"
"$exe" grading -o "$tmp/f" >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "no grading given: exit $rc, expected 2"
# A binary file as a sieve table: exit 2, the file and the byte named, none of its bytes printed.
printf '\211PNG\r\n\032\n\000\000\000\rIHDR\033[2J' > "$tmp/scan.csv"
"$exe" grading "$tmp/scan.csv" -o "$tmp/g" >/dev/null 2>"$tmp/g.err"; rc=$?
[ $rc -eq 2 ] || fail "binary file: exit $rc, expected 2"
grep -q 'scan.csv: binary data at byte 7 (0x1A): expected a text CSV sieve table' "$tmp/g.err" \
  || fail "binary file message: $(cat "$tmp/g.err")"
LC_ALL=C tr -d '\n\040-\176' < "$tmp/g.err" > "$tmp/g.rest"
[ ! -s "$tmp/g.rest" ] || fail "stderr holds non-printable bytes: $(od -c "$tmp/g.rest" | head -3)"
echo "cli_test: all checks passed"
