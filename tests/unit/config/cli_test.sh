#!/bin/sh
# End to end: a binary file given as a TOML config is bad input (exit 2), and its bytes never reach
# the terminal. Usage: cli_test.sh GRAINLAB_EXE
set -u
exe=$1
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

printf '\211PNG\r\n\032\n\000\000\000\rIHDR\033[2J\033[31m' > "$tmp/specimen.toml"
"$exe" prepare "$tmp/specimen.toml" -o "$tmp/out" >"$tmp/out.txt" 2>"$tmp/err.txt"; rc=$?
[ $rc -eq 2 ] || fail "binary config: exit $rc, expected 2"
grep -q "specimen.toml: binary data at byte 1 (0x89, line 1): expected a TOML text file" "$tmp/err.txt" \
  || fail "binary config message: $(cat "$tmp/err.txt")"
# No control byte but LF, and no byte of the file (0x89 is not UTF-8), in what was printed.
LC_ALL=C tr -d '\n\040-\176' < "$tmp/err.txt" > "$tmp/rest"
[ ! -s "$tmp/rest" ] || fail "stderr holds non-printable bytes: $(od -c "$tmp/rest" | head -3)"
[ ! -s "$tmp/out.txt" ] || fail "stdout not empty"
echo "cli_test: all checks passed"
