#!/usr/bin/env bash
# `hilgate demo` end to end on real ptys: every scripted fault detected, no false alarm, exit 0; the system
# under test's view of the republished bus carries words flagged while parameters were failed.
set -euo pipefail
h=${HILGATE:?}
dir=$(mktemp -d)
out=$dir/demo.out
trap 'rm -rf "$dir"' EXIT
rc=0; "$h" demo --no-status --record "$dir/demo.db" >"$out" 2>&1 || rc=$?
[ $rc -eq 0 ] || { cat "$out"; echo "FAIL: demo exited $rc"; exit 1; }
fail() { cat "$out"; echo "FAIL: $*" >&2; exit 1; }
grep -q "VERDICT: PASS" "$out" || fail "no PASS verdict"
[ "$(grep -c '^  DETECTED' "$out")" -ge 5 ] || fail "fewer than 5 faults detected"
grep -q "False alarms (FAILED with no fault): 0" "$out" || fail "false alarms"
# the final status table: one line per bus, counters that are zero left out (but the first two)
bus() { grep -E "^$1 " "$out" | tail -1; }
for b in sut-429 sut-can; do
    bus $b | grep -Eq "readback_normal [1-9][0-9]* readback_flagged [1-9]" || fail "$b: readback shows no flagged frames"
done
bus sut-429 | grep -Eq "words_out [1-9]" || fail "nothing republished on ARINC-429"
bus sut-can | grep -Eq "frames_out [1-9]" || fail "nothing republished on CAN"
bus air-data-test-set | grep -Eq "values_in [1-9]" || fail "the Modbus stimulus device was not polled"
# every counter of lost or malformed data is zero on the input buses
for b in adc-429 nav-429 ins-can air-data-test-set; do
    if bus $b | grep -Eq "(framing|parity|garbage|overruns|unknown|bad_values|write_drops|read_errors|decode_errors|lost|repeated|failed_polls|timeouts|queue_dropped|kernel_rx_dropped)[a-z_]* [1-9]"; then
        fail "$b: lost or malformed data counted"
    fi
done
# the failed baro altitude and the GNSS position through its dropout were replaced by fused substitutes
for p in baro_altitude gnss_latitude; do
    grep -Eq "^  $p +[0-9]+ substitutes, +[1-9][0-9]* fused" "$out" || fail "$p: no fused substitute"
done
# The whole identification of the demo's record: every sensor, each output against the truth the record keeps
# (outputs without a truth quantity are skipped with a warning), JSON without NaN, timed.
t0=$EPOCHREALTIME
for sensor in $(/usr/bin/python3 -c "import sqlite3, sys; print(' '.join(r[0] for r in sqlite3.connect(sys.argv[1]).execute('SELECT DISTINCT sensor FROM parameters WHERE sensor IS NOT NULL')))" "$dir/demo.db"); do
    rc=0; "$h" identify "$dir/demo.db" --sensor "$sensor" --json >"$dir/id-$sensor.json" 2>"$dir/id.err" || rc=$?
    [ $rc -le 1 ] || { cat "$dir/id.err"; fail "identify $sensor: exit $rc"; }
    /usr/bin/python3 -c "import json, sys; assert json.load(open(sys.argv[1]), parse_constant=lambda c: sys.exit('non-finite ' + c))['outputs']" "$dir/id-$sensor.json" || fail "identify $sensor: JSON"
done
echo "identify of every sensor of the demo's record: $(awk "BEGIN { printf \"%.2f\", $EPOCHREALTIME - $t0 }") s"
echo "demo: PASS with every fault detected"
