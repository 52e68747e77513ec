#!/usr/bin/env bash
# `hilgate demo` end to end on real ptys: every scripted fault detected, no false alarm, exit 0; the system
# under test's view of the republished bus carries words flagged while parameters were failed.
set -euo pipefail
h=${HILGATE:?}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$h" demo --no-status >"$out" 2>&1 || { cat "$out"; echo "FAIL: demo exited $?"; exit 1; }
fail() { cat "$out"; echo "FAIL: $*" >&2; exit 1; }
grep -q "VERDICT: PASS" "$out" || fail "no PASS verdict"
[ "$(grep -c '^  DETECTED' "$out")" -ge 5 ] || fail "fewer than 5 faults detected"
grep -q "False alarms (FAILED with no fault): 0" "$out" || fail "false alarms"
grep -Eq "system-under-test view: [1-9][0-9]* words, [1-9][0-9]* normal, [1-9][0-9]* flagged" "$out" || fail "readback"
grep -Eq "^sut-429 +0 +[1-9]" "$out" || fail "nothing republished"
# every bus counter of lost data is zero on the input buses
awk '$1 ~ /^(adc|nav)-429$/ && ($5 != 0 || $6 != 0 || $7 != 0 || $8 != 0) { bad = 1 } END { exit bad }' "$out" ||
    fail "framing/parity/unknown/dropped counters are not zero"
echo "demo: PASS with every fault detected"
