#!/usr/bin/env bash
# `hilgate demo --bench closed-loop` end to end: the flight commands an emulated ADTS over SCPI/TCP, the
# air data computer is validated against the test set's readback; the scripted test-set leak must show as a
# stimulus fault without blaming the sensor, the scripted ADC bias must be detected, exit 0, safe state sent.
# The record keeps the stimulus traffic and readbacks; replay re-validates with the recorded readbacks as truth.
set -euo pipefail
: "${HILGATE:?}"
dir=$(mktemp -d)
out=$dir/demo.out
trap 'rm -rf "$dir"' EXIT
fail() { tail -40 "$out"; echo "FAIL: $*" >&2; exit 1; }
"$HILGATE" demo --bench closed-loop --no-status --record "$dir/cl.db" >"$out" 2>&1 || fail "demo exit $?"
grep -q 'VERDICT: PASS' "$out" || fail "verdict"
grep -q 'DETECTED  bias adc.cas_mps' "$out" || fail "the ADC fault was not detected"
grep -q 'adts.altitude did not settle within 20 s' "$out" || fail "the test-set leak is not a stimulus fault"
grep -q 'False alarms (FAILED with no fault): 0' "$out" || fail "the sensor was blamed"
grep -q 'stimulus adts: safe state sent (SOUR:GTGR)' "$out" || fail "no safe state"
grep -Eq 'adts +stimulus +running .*altitude' "$out" || fail "no stimulus status line"
grep -q 'Stimulus: commanded, applied and measured' "$dir/cl.html" || fail "no stimulus section in the report"
"$HILGATE" replay "$dir/cl.db" --out "$dir/replay.db" >"$dir/replay.out" 2>&1 || { out=$dir/replay.out; fail "replay"; }
grep -Eq 'Stimulus: [1-9][0-9]* recorded readbacks were the truth' "$dir/replay.out" || { out=$dir/replay.out; fail "replay readbacks"; }
/usr/bin/python3 - "$dir/cl.db" "$dir/replay.db" <<'PY' || fail "record / replay of the stimulus"
import sqlite3, sys
live, rep = sqlite3.connect(sys.argv[1]), sqlite3.connect(sys.argv[2])
kinds = dict(live.execute("SELECT kind, count(*) FROM stimulus GROUP BY kind"))
assert kinds.get("command", 0) > 1000 and kinds.get("reply", 0) > 1000 and kinds.get("readback", 0) > 500, kinds
assert any(t.startswith("running") for (t,) in live.execute("SELECT text FROM stimulus WHERE kind = 'state'"))
# During the leak the test set is far from its set-point (the record keeps SI: m). When that happens in run time
# depends on how fast the run went (the test set's clock is the wall clock x 4): the window is read from the
# record, not assumed.
far = [t for (t,) in live.execute("SELECT t_s FROM stimulus WHERE kind = 'readback' AND quantity = 'altitude' AND "
                                  "abs(actual - commanded) > 200 ORDER BY t_s")]  # m
assert len(far) >= 10, f"the leak left {len(far)} readbacks far from the set-point"
lo, hi = far[0], far[-1]
# ... and the replayed references follow what it applied, not the profile: the ADC stays within metres of them.
p = rep.execute("SELECT idx FROM parameters WHERE name = 'pressure_altitude'").fetchone()[0]
worst, n = rep.execute("SELECT max(abs(measured - expected)), count(*) FROM samples WHERE parameter = ? AND "
                       "silent = 0 AND t_capture_s BETWEEN ? AND ?", (p, lo, hi)).fetchone()
assert n > 20 and worst < 60, (n, worst, lo, hi)
gap = len(far)
paused = rep.execute("SELECT count(*) FROM samples WHERE parameter = ? AND reasons & 128", (p,)).fetchone()[0]
assert paused > 50, paused
print(f"stimulus record ok: leak {lo:.0f}-{hi:.0f} s ({gap} readbacks > 200 m off), replayed residual < {worst:.1f} m over {n} samples, {paused} paused")
PY
# identify takes a closed-loop record's truth from its readbacks: the ADC against what the test set applied
# (leak included) fits; the same record without its readbacks has no truth to offer.
t0=$EPOCHREALTIME
"$HILGATE" identify "$dir/cl.db" --sensor adc --output pressure_altitude_m --json >"$dir/id.json" 2>"$dir/id.err" ||
    [ $? -eq 1 ] || { out=$dir/id.err; fail "identify of the closed-loop record"; }
echo "identify of the closed-loop record: $(awk "BEGIN { printf \"%.2f\", $EPOCHREALTIME - $t0 }") s"
/usr/bin/python3 - "$dir/id.json" <<'PY' || fail "identify against the readbacks"
import json, sys
o = json.load(open(sys.argv[1]), parse_constant=lambda c: sys.exit("non-finite " + c))["outputs"][0]
fit, bias, gm = o["dynamics"]["fit_percent"], o["errors"]["bias"]["value"], o["errors"]["gauss_markov"]
# Against the commanded truth the 30 s leak (hundreds of metres) would be the error; against the readbacks it is not.
assert fit > 90 and abs(bias) < 20 and (gm is None or gm["sigma"]["value"] < 20), (fit, bias, gm)
print(f"identify: fit {fit:.1f} %, bias {bias:.2f} m against the readbacks")
PY
"$HILGATE" report "$dir/cl.db" --identify adc --out "$dir/idr.html" >"$dir/idr.out" 2>&1 || { out=$dir/idr.out; fail "report --identify"; }
grep -q '<h2>Identification</h2>' "$dir/idr.html" && grep -q 'Allan deviation' "$dir/idr.html" || fail "no identification in the report"
/usr/bin/python3 -c "import json, sys; j = json.load(open(sys.argv[1])); assert [o['output'] for o in j['identify']] == ['cas_mps', 'pressure_altitude_m'], j.get('identify')" "$dir/idr.json" || fail "no identification in the report's JSON"
cp "$dir/cl.db" "$dir/nostim.db"
/usr/bin/python3 -c "import sqlite3, sys; d = sqlite3.connect(sys.argv[1]); d.execute('DELETE FROM stimulus'); d.commit()" "$dir/nostim.db"
rc=0; "$HILGATE" identify "$dir/nostim.db" --sensor adc >/dev/null 2>"$dir/id.err" || rc=$?
[ $rc -eq 2 ] && grep -q 'ran on \[\[stimulus\]\] readbacks and keeps too few' "$dir/id.err" || { out=$dir/id.err; fail "identify without readbacks: rc $rc"; }
echo "demo_closed_loop_test: passed"
