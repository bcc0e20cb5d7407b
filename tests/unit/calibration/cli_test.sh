#!/bin/sh
# grainlab calibrate: bad input is refused with exit code 2 and a message naming the file, line
# and key, before any DEM run (no specimens/ or evals/ folder appears). Usage: cli_test.sh GRAINLAB
set -u
G="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# A drained lab curve (grainlab history format) to 1 % strain.
awk 'BEGIN {
  print "t_s,eps_a,eps_v,eps_d,sigma1_kPa,sigma2_kPa,sigma3_kPa,q_kPa,p_kPa,du_kPa,e_void,z,unbalanced_max,unbalanced_mean,inertial_number,kinetic_J,q_lw_kPa,p_lw_kPa"
  for (k = 0; k <= 10; k++) { e = k * 0.001; q = k * 20; p = 400 + q / 3
    printf "0,%g,%g,%g,%g,400,400,%g,%g,0,0.7,4,0,0,0,0,%g,%g\n", e, 0.3 * e, e, 400 + q, q, p, q, p }
}' > "$T/lab.csv"
# Lines 1-6; the parameter tables start on line 7.
base='[drained]
lab = "lab.csv"
[shear]
strain_rate_per_s = 5.0
[misfit]
eps_end = 0.01
'
check() {  # name, extra TOML, expected message part, [--set ...]
  name=$1; extra=$2; want=$3; shift 3
  printf '%s%s' "$base" "$extra" > "$T/$name.toml"
  "$G" calibrate "$T/$name.toml" -o "$T/out-$name" "$@" 2> "$T/$name.err"; rc=$?
  [ $rc -eq 2 ] || fail "$name: exit $rc: $(cat "$T/$name.err")"
  grep -qF -- "$want" "$T/$name.err" || fail "$name: message: $(cat "$T/$name.err")"
  [ ! -e "$T/out-$name/specimens" ] && [ ! -e "$T/out-$name/evals" ] || fail "$name: a DEM run started"
}
mu='[parameters.mu]
lo = 0.2
hi = 0.8
'
check inverted '[parameters.mu]
lo = 0.8
hi = 0.2
' "inverted.toml:9: parameters.mu: expected lo < hi, got lo = 0.8 >= hi = 0.2"
check unknown '[parameters.phi]
lo = 0.1
hi = 0.2
' "unknown.toml:8: parameters.phi: unknown parameter 'phi' (expected one of kn_N_per_m, ks_N_per_m, mu, damping_normal, damping_shear, rolling_friction, rolling_stiffness_factor, rolling_damping: the numeric keys of law 'linear')"
check logzero '[parameters.kn_N_per_m]
lo = 0
hi = 1e8
log = true
' "logzero.toml:8: parameters.kn_N_per_m: log = true needs lo > 0"
check short "$mu" "short.toml:2: drained.lab" --set misfit.eps_end=0.02
grep -qF "reaches eps_a = 0.01 only, shorter than the strain grid (misfit.eps_end = 0.02)" "$T/short.err" ||
  fail "short message: $(cat "$T/short.err")"
check missing "$mu"'[undrained]
lab = "nope.csv"
' "missing.toml:11: undrained.lab: cannot read"
check unknownkey "$mu"'step = 0.1
' "unknownkey.toml:10: unknown key 'parameters.mu.step'"
check evaluate "$mu" "unknown parameter 'phi'" --evaluate phi=3
echo "calibrate CLI: all checks passed"
