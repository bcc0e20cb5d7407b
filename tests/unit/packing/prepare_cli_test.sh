#!/bin/sh
# grainlab prepare: bad configurations are refused with exit code 2 and a message naming the
# file, line and key (no preparation is run). Usage: prepare_cli_test.sh GRAINLAB
set -u
G="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

printf '[specimen]\nspheres = 100\neo = 0.7\n' > "$T/unknown.toml"
"$G" prepare "$T/unknown.toml" -o "$T/out1" 2> "$T/err1"; rc=$?
[ $rc -eq 2 ] || fail "unknown key: exit $rc"
grep -q "unknown.toml:3: unknown key 'specimen.eo'" "$T/err1" || fail "unknown key message: $(cat "$T/err1")"

printf '[specimen]\nspheres = 100\ne0 = 4.0\n' > "$T/range.toml"
"$G" prepare "$T/range.toml" -o "$T/out2" 2> "$T/err2"; rc=$?
[ $rc -eq 2 ] || fail "range: exit $rc"
grep -q "range.toml:3: specimen.e0: expected a number in (0, 3), got 4" "$T/err2" || fail "range message: $(cat "$T/err2")"

printf '[specimen]\nspheres = 100\n' > "$T/ok.toml"
"$G" prepare "$T/ok.toml" --set specimen.e0=abc -o "$T/out3" 2> "$T/err3"; rc=$?
[ $rc -eq 2 ] || fail "override: exit $rc"
grep -q -- "--set specimen.e0=abc: specimen.e0: expected a number" "$T/err3" || fail "override message: $(cat "$T/err3")"

printf '[specimen\n' > "$T/syntax.toml"
"$G" prepare "$T/syntax.toml" -o "$T/out4" 2> "$T/err4"; rc=$?
[ $rc -eq 2 ] || fail "syntax: exit $rc"
grep -q "syntax.toml:1:" "$T/err4" || fail "syntax message: $(cat "$T/err4")"
# A key renamed to the study's name is refused with the new name and its line (never ignored).
printf '[specimen]\nspheres = 100\ne0 = 0.7\n[preparation]\nfriction_max = 0.3\n' > "$T/renamed.toml"
"$G" prepare "$T/renamed.toml" -o "$T/out5" 2> "$T/err5"; rc=$?
[ $rc -eq 2 ] || fail "renamed: exit $rc"
grep -q "renamed.toml:5: preparation.friction_max is now specimen.prep_friction_max" "$T/err5" || fail "renamed message: $(cat "$T/err5")"

printf '[specimen]\nspheres = 100\ne0 = 0.7\n[servo]\nmax_wall_speed_m_s = 0.3\n' > "$T/servo.toml"
"$G" prepare "$T/servo.toml" -o "$T/out7" 2> "$T/err7"; rc=$?
[ $rc -eq 2 ] || fail "renamed servo key: exit $rc"
grep -q "servo.toml:5: servo.max_wall_speed_m_s is now consolidation.servo_max_wall_speed_m_per_s" "$T/err7" || fail "renamed servo key message: $(cat "$T/err7")"

# No state: prepare does not pick an e0 of its own.
printf '[specimen]\nspheres = 100\n' > "$T/nostate.toml"
"$G" prepare "$T/nostate.toml" -o "$T/out6" 2> "$T/err6"; rc=$?
[ $rc -eq 2 ] || fail "no state: exit $rc"
grep -q "nostate.toml: specimen: give e0 or relative_density" "$T/err6" || fail "no state message: $(cat "$T/err6")"
[ ! -e "$T/out6" ] || fail "no state: an output folder was made"

echo "prepare CLI: all checks passed"
