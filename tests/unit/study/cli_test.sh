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
# Options and values out of range are refused up front (exit 2, no folder, the range named), never
# run with a substitute (a rate <= 0 used to run at 1 /s, --threads 100000 crashed the OpenMP
# runtime, k_n = 1e-300 or p0' = 1e12 kPa ran for minutes).
refused() {  # refused "what" "expected message" ARGS...
  what=$1; msg=$2; shift 2
  "$G" "$@" -o "$T/bad" > "$T/out_bad" 2> "$T/err_bad"; rc=$?
  [ $rc -eq 2 ] || fail "$what: exit $rc, expected 2: $(cat "$T/err_bad")"
  grep -q -- "$msg" "$T/err_bad" || fail "$what: message: $(cat "$T/err_bad")"
  [ ! -e "$T/bad" ] || fail "$what: a folder was made"
}
refused "--threads 0" "--threads: expected an integer in \[1, " triaxial --threads 0
refused "--threads -1" "--threads: expected an integer in \[1, " triaxial --threads -1
refused "--threads 100000" "got 100000" triaxial --threads 100000
refused "--rate 0" "--rate: expected a finite number > 0, got 0" triaxial --rate 0
refused "--rate -1" "--rate: expected a finite number > 0, got -1" triaxial --rate -1
refused "--inertial-number 0" "--inertial-number: expected a finite number > 0" triaxial --inertial-number 0
refused "study --jobs -1" "--jobs: expected an integer in \[0, " study --jobs -1
refused "study --index-library missing" "--index-library: expected a folder of index records or none, got '$T/nolib' (no such folder)" study --index-library "$T/nolib"
refused "bench --threads 100000" "--threads: expected an integer in \[1, " bench --threads 100000
# bench's refusals, with the cache folder (and no -o folder) left unmade.
bench_refused() {  # what, message, args...
  local what="$1" msg="$2"; shift 2
  "$G" bench --cache "$T/bench-cache" "$@" > "$T/out_bad" 2> "$T/err_bad"; rc=$?
  [ $rc -eq 2 ] || fail "$what: exit $rc, expected 2: $(cat "$T/err_bad")"
  grep -q -- "$msg" "$T/err_bad" || fail "$what: message: $(cat "$T/err_bad")"
  [ ! -e "$T/bench-cache" ] || fail "$what: a cache folder was made"
}
bench_refused "bench tiled case in a wall box" "is a tiled periodic cell: give --boundary periodic" --case cu1.1-19k-tiled
bench_refused "bench unknown case" "unknown case 'cu9' (known: cu1.1-2429 | cu1.1-18k" --case cu9
bench_refused "bench negative warm-up" "--warmup-steps: Value -5 not in range" --warmup-steps -5
bench_refused "bench tiled case with -o" "is a tiled periodic cell" --case cu1.1-19k-tiled -o "$T/bench-out"
[ ! -e "$T/bench-out" ] || fail "bench refused: an -o folder was made"
# bench -o never writes over an earlier bench.json (exit 2 before anything is built) ...
mkdir -p "$T/bo_old" && echo '{}' > "$T/bo_old/bench.json"
"$G" bench --cache "$T/bc" --steps 20 -o "$T/bo_old" > /dev/null 2> "$T/err_bo2"; rc=$?
[ $rc -eq 2 ] || fail "bench -o into a result: exit $rc"
grep -q "bench.json' already exists" "$T/err_bo2" || fail "bench -o into a result: message: $(cat "$T/err_bo2")"
[ "$(cat "$T/bo_old/bench.json")" = "{}" ] || fail "bench -o into a result: bench.json changed"
[ ! -e "$T/bc" ] || fail "bench -o into a result: the assembly was built"
# ... and writes the --json document into DIR/bench.json.
"$G" bench --cache "$T/bc" --steps 20 --warmup-steps 0 -o "$T/bo" > /dev/null 2> "$T/err_bo"; rc=$?
[ $rc -eq 0 ] || fail "bench -o: exit $rc: $(cat "$T/err_bo")"
grep -q '"particle_steps_per_s"' "$T/bo/bench.json" || fail "bench -o: no bench.json"
refused "output interval above the final strain" "shear.output_interval = 0.5 is above the final strain 0.1" \
  triaxial --output-interval 0.5 --final-strain 0.1
refused "zero rate in the file" "the test has no loading rate" triaxial --set shear.strain_rate_per_s=0
refused "p0 1e12 kPa" "shear.p0_kPa: expected a number in (0, 1000000\]" triaxial --p0-kPa 1e12
refused "k_n 1e300" "materials.m.kn_N_per_m: expected a number in (0, 1000000000000\]" triaxial --kn 1e300
refused "k_n 1e-300" "stiffness number k_n/(p0' d50) = 2.78e-303: expected at least 100" triaxial --kn 1e-300
refused "k_n 30 N/m (kN/mm slip)" "k_n/(p0' d50) = 0.0833" triaxial --kn 30
"$G" triaxal > "$T/out_sub" 2> "$T/err_sub"; rc=$?
[ $rc -eq 2 ] || fail "unknown subcommand: exit $rc"
grep -q "unknown subcommand 'triaxal'; expected one of: .*triaxial" "$T/err_sub" || fail "unknown subcommand message: $(cat "$T/err_sub")"
# A re-run into a finished folder asked with other inputs is refused (exit 2), naming what differs;
# the same request finds its results; --force runs into a new folder.
printf '[study]\nname = "tiny"\njobs = 1\n[materials.glass]\nmu = 0.453\n[gradings.g]\ncu = 1.5\n[specimens.a]\ngrading = "g"\nmaterial = "glass"\nspheres = 60\nseed = 3\n[consolidation]\nrest_check_inertial_times = 0\nunbalanced_tolerance = 0.05\n[shear]\nfinal_strain = 0.001\noutput_interval = 0.0005\nstrain_rate_per_s = 10\n[outputs]\nsnapshots = []\n[tests.t]\nspecimen = "a"\nloading = "CIUC"\n' > "$T/tiny.toml"
"$G" study "$T/tiny.toml" -o "$T/tiny" > "$T/out6" 2> "$T/err6"; rc=$?
[ $rc -eq 0 ] || fail "tiny study: exit $rc: $(tail -3 "$T/err6")"
[ -f "$T/tiny/t/request.json" ] || fail "tiny study: no request.json"
"$G" study "$T/tiny.toml" -o "$T/tiny" > "$T/out7" 2> "$T/err7"; rc=$?
[ $rc -eq 0 ] || fail "same request: exit $rc: $(tail -3 "$T/err7")"
"$G" study "$T/tiny.toml" --set materials.glass.mu=0.3 -o "$T/tiny" > "$T/out8" 2> "$T/err8"; rc=$?
[ $rc -eq 2 ] || fail "other inputs: exit $rc"
grep -q "tiny/t' holds a finished test asked with other inputs" "$T/err8" || fail "other inputs message: $(cat "$T/err8")"
grep -q "material.mu: 0.453 → 0.3" "$T/err8" || fail "other inputs: the difference is not named: $(cat "$T/err8")"
[ ! -s "$T/out8" ] || fail "other inputs: old results printed"
# Progress during preparation says what converges against its goal, the step cap and an ETA (an
# estimate "~" while the servo converges, else a bound "≤" from the cap); the shear line has its ETA.
"$G" triaxial --spheres 300 --seed 2 --e0 0.82 --final-strain 0.002 --rate 10 -o "$T/prog" > /dev/null 2> "$T/err_prog"; rc=$?
[ $rc -eq 0 ] || fail "progress run: exit $rc: $(tail -3 "$T/err_prog")"
grep -q "servo.* step 20000: sigma .* kPa, e = 0\.[0-9]*, unbalanced .* (goal 400 kPa ±0.5 %, unbalanced ≤ 1e-02; cap 400000 steps) ETA [~≤]" \
  "$T/err_prog" || fail "progress: no servo line with goal, cap and ETA: $(grep servo "$T/err_prog" | head -2)"
grep -q "growth step [0-9]*: sigma .* (goal 400 kPa" "$T/err_prog" || fail "progress: no growth line: $(head -5 "$T/err_prog")"
grep -q "preparation 1: mu_prep = " "$T/err_prog" || fail "progress: no preparation line"
grep -q "^\[triaxial\] done .* ETA 0s$" "$T/err_prog" || fail "progress: no done line: $(tail -5 "$T/err_prog")"
# A second signal exits at once (128 + its number), saying that work since the last checkpoint is lost; the
# first alone would stop at the next check and leave the folder resumable.
"$G" triaxial --spheres 3000 --seed 9 --final-strain 0.01 -o "$T/sig" > /dev/null 2> "$T/err_sig" &
pid=$!
n=0
while [ ! -e "$T/sig" ] && [ $n -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
sleep 0.5
# Two different signals back to back: the same one twice may merge into one pending signal.
kill -TERM $pid; kill -INT $pid
wait $pid; rc=$?
[ $rc -eq 130 ] || [ $rc -eq 143 ] || fail "second signal: exit $rc: $(tail -3 "$T/err_sig")"
grep -q "second signal: exiting now" "$T/err_sig" || fail "second signal: no message: $(tail -3 "$T/err_sig")"
echo "study/triaxial CLI: all checks passed"
