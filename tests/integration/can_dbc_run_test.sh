#!/usr/bin/env bash
# `hilgate run` with CAN buses bound to DBC signals (examples/can_dbc.toml) on the in-process loopback: the
# emulated air data computer's AIR_DATA frames are decoded, validated and republished in AIR_DATA_OUT, read
# back on the second bus; nothing malformed, nothing withheld, no false alarm; the replay of the record
# reproduces every sample's health. `hilgate check` reports DBC binding errors as file:line.
set -euo pipefail
h=${HILGATE:?}
src=${HILGATE_SOURCE_DIR:?}
dir=$(mktemp -d "${HILGATE_BUILD_DIR:-/tmp}/can-dbc-run-test.XXXXXX")
trap '[ -n "${KEEP:-}" ] || rm -rf "$dir"' EXIT
fail() { cat "$dir"/*.out 2>/dev/null | tail -40; echo "FAIL: $*" >&2; exit 1; }

# interfaces no machine has, so the run is on the loopback even where vcan0/vcan1 exist
cp "$src/examples/can_dbc.dbc" "$dir/"
sed -e "s/vcan0/hg-dbc-it-in/" -e "s/vcan1/hg-dbc-it-out/" -e 's/^duration_s = 60/duration_s = 30\nspeed = 20/' \
    "$src/examples/can_dbc.toml" >"$dir/bench.toml"
"$h" check "$dir/bench.toml" >"$dir/check.out" || fail "check"
grep -q "OK: 2 buses, 2 parameters" "$dir/check.out" || fail "check output"
"$h" run "$dir/bench.toml" --no-status --record "$dir/run.db" >"$dir/run.out" 2>&1 || fail "run exited $?"
bus() { grep -E "^$1 " "$dir/run.out" | tail -1; }
bus adc-can | grep -Eq "frames_in [1-9][0-9]{2,}" || fail "adc-can received (almost) nothing"
bus sut-can | grep -Eq "frames_out [1-9][0-9]{2,}" || fail "nothing republished on sut-can"
bus sut-can | grep -Eq "readback_normal [1-9][0-9]{2,}" || fail "the system under test read nothing back"
for b in adc-can sut-can; do
    if bus $b | grep -Eq "(unknown_ids|decode_errors|out_of_range|send_errors|withheld|kernel_rx_dropped)[a-z_]* [1-9]"; then
        fail "$b: dropped, malformed or withheld frames counted"
    fi
done
grep -q "False alarms (FAILED with no fault): 0" "$dir/run.out" || fail "false alarms"
grep -q "CANaerospace and DBC .*can_dbc.dbc (2 messages)" "$dir/run.out" || fail "bus description"
python3 - "$dir/run.db" <<'PY' || fail "record"
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
rows = db.execute("SELECT p.name, count(*), sum(s.health = 0) FROM samples s JOIN parameters p ON p.idx = s.parameter GROUP BY p.name").fetchall()
got = {name: (n, ok) for name, n, ok in rows}
assert set(got) == {"baro_altitude", "computed_airspeed"}, got
# ~35 ms per frame over 30 s; both signals from every frame, all healthy
assert all(n > 500 and ok == n for n, ok in got.values()), got
assert got["baro_altitude"][0] == got["computed_airspeed"][0], got
PY
# The recorded configuration, with no --onto: its relative dbc path resolves as it did live.
"$h" replay "$dir/run.db" --out "$dir/replay.db" >"$dir/replay.out" 2>&1 || fail "replay exited $?"
grep -q "health differs from the record on 0 samples" "$dir/replay.out" || fail "replay differs from the live run"
python3 - "$dir/run.db" "$dir/replay.db" <<'PY' || fail "replay sigma"
import sqlite3, sys
live, rep = (sqlite3.connect(p) for p in sys.argv[1:3])
q = "SELECT parameter, t_capture_s, expected, sigma FROM samples ORDER BY rowid"
a, b = live.execute(q).fetchall(), rep.execute(q).fetchall()
assert len(a) == len(b) > 1000, (len(a), len(b))
# sigma includes the signal's resolution (1 ft, 0.01 kt: q^2/12) in replay as live, where the reference is the same
same = [(x, y) for x, y in zip(a, b) if x[2] == y[2]]
assert len(same) > 0.95 * len(a) and all(x == y for x, y in same), next((x, y) for x, y in same if x != y)
PY

expect_error() {  # config text, expected "file:line: message" (file relative to $dir)
    printf '%s\n' "$1" >"$dir/bad.toml"
    set +e
    err=$("$h" check "$dir/bad.toml" 2>&1)
    rc=$?
    set -e
    [ $rc = 2 ] || fail "check exited $rc for: $2 ($err)"
    [[ "$err" == *"$dir/$2"* ]] || fail "expected '$dir/$2', got: $err"
}
sed '/^# message by name/,$d' "$dir/bench.toml" >"$dir/head.toml"  # [bench], both buses, both sensors
base=$(cat "$dir/head.toml")
lines=$(printf '%s\n' "$base" | wc -l)
expect_error "$base
[[parameter]]
name = \"alt\"
model = \"baro.altitude_m\"
source = { bus = \"adc-can\", message = \"AIR_DATA\", signal = \"Altitude\" }" \
    "bad.toml:$((lines + 4)): message 'AIR_DATA' has no signal 'Altitude'"
expect_error "$base
[[parameter]]
name = \"alt\"
model = \"baro.altitude_m\"
source = { bus = \"adc-can\", message = \"AIR_DATA\", signal = \"Cas\" }" \
    "bad.toml:$((lines + 4)): the bus unit converts to 'm/s', parameter 'alt' is in 'm'"
echo "can dbc run: PASS"
