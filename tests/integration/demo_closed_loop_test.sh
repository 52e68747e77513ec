#!/usr/bin/env bash
# `hilgate demo --bench closed-loop` end to end: the flight commands an emulated ADTS over SCPI/TCP, the
# air data computer is validated against the test set's readback; the scripted test-set leak must show as a
# stimulus fault without blaming the sensor, the scripted ADC bias must be detected, exit 0, safe state sent.
set -euo pipefail
: "${HILGATE:?}"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
fail() { tail -40 "$out"; echo "FAIL: $*" >&2; exit 1; }
"$HILGATE" demo --bench closed-loop --no-status --no-record >"$out" 2>&1 || fail "demo exit $?"
grep -q 'VERDICT: PASS' "$out" || fail "verdict"
grep -q 'DETECTED  bias adc.cas_mps' "$out" || fail "the ADC fault was not detected"
grep -q 'adts.altitude did not settle within 20 s' "$out" || fail "the test-set leak is not a stimulus fault"
grep -q 'False alarms (FAILED with no fault): 0' "$out" || fail "the sensor was blamed"
grep -q 'stimulus adts: safe state sent (SOUR:GTGR)' "$out" || fail "no safe state"
grep -Eq 'adts +stimulus +running .*altitude' "$out" || fail "no stimulus status line"
echo "demo_closed_loop_test: passed"
