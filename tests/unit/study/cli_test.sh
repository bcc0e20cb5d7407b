#!/bin/sh
# grainlab study / triaxial: bad input is refused with exit code 2 before anything runs, and the
# message names the file, line and key. Usage: cli_test.sh GRAINLAB
set -u
G="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$G" triaxial --specimen "$T/none.ckpt" --type CIUC -o "$T/tx" 2> "$T/err1"; rc=$?
[ $rc -eq 2 ] || fail "missing --specimen: exit $rc"
grep -q "none.ckpt" "$T/err1" || fail "missing --specimen message: $(cat "$T/err1")"
[ ! -e "$T/tx" ] || fail "missing --specimen: a run folder was made"

printf '[materials.glass]\nmu = 0.453\n[specimens.s1]\nmaterial = "glass"\ncheckpoint = "spec.ckpt"\n[tests.t1]\nspecimen = "s1"\nloading = "CIUC"\n' > "$T/study.toml"
"$G" study "$T/study.toml" -o "$T/st" 2> "$T/err2"; rc=$?
[ $rc -eq 2 ] || fail "missing checkpoint: exit $rc"
grep -q "study.toml:5: specimens.s1.checkpoint: cannot read '$T/spec.ckpt'" "$T/err2" || fail "missing checkpoint message: $(cat "$T/err2")"

echo placeholder > "$T/spec.ckpt"  # found now: the misspelt key is what is left
"$G" study "$T/study.toml" --set tests.t1.strain_rat=1 -o "$T/st" 2> "$T/err3"; rc=$?
[ $rc -eq 2 ] || fail "unknown key: exit $rc"
grep -q "unknown key 'tests.t1.strain_rat'" "$T/err3" || fail "unknown key message: $(cat "$T/err3")"
[ ! -e "$T/st" ] || fail "bad study: a study folder was made"
# A state out of the preparation's reach is listed, not a failed run (exit 0); --fidelity with a
# FILE is refused (it only chooses a built-in study).
printf '[study]\nname = "u"\njobs = 1\n[materials.glass]\nmu = 0.453\n[gradings.g]\ncu = 1.5\n[specimens.a]\ngrading = "g"\nmaterial = "glass"\nspheres = 80\nseed = 3\ne0 = 0.30\n[consolidation]\nrest_check_inertial_times = 0\n[shear]\nfinal_strain = 0.002\noutput_interval = 0.001\nstrain_rate_per_s = 10\n[outputs]\nsnapshots = []\n[tests.t]\nspecimen = "a"\nloading = "CIUC"\n' > "$T/unreach.toml"
"$G" study "$T/unreach.toml" -o "$T/un" > "$T/out4" 2> "$T/err4"; rc=$?
[ $rc -eq 0 ] || fail "state not reached: exit $rc: $(cat "$T/err4")"
grep -q "STATE NOT REACHED" "$T/out4" || fail "state not reached: not in the table: $(cat "$T/out4")"
grep -q '"status": "state_not_reached"' "$T/un/study.json" || fail "state not reached: not in study.json"
"$G" study "$T/unreach.toml" --fidelity paper -o "$T/un2" 2> "$T/err5"; rc=$?
[ $rc -eq 2 ] || fail "--fidelity with FILE: exit $rc"
grep -q "cannot be used with FILE" "$T/err5" || fail "--fidelity with FILE message: $(cat "$T/err5")"
echo "study/triaxial CLI: all checks passed"
