#!/usr/bin/env bash
# hilgate's stimulus driver against an independent SCPI test set (tests/integration/scpi_instrument.py, no code
# shared with `hilgate emulate testset`), over TCP and over a socat pty pair for the serial transport:
# set-points written and verified, readbacks as truth, the safe state (SOUR:GTGR) on the end of a run, on
# SIGINT and on SIGTERM, and the faults - no answer, garbage, a refusing error queue, a dropped connection.
set -euo pipefail
: "${HILGATE:?}" "${HILGATE_SOURCE_DIR:?}"
PY=/usr/bin/python3
dir=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$dir"' EXIT
fail() { for f in "$dir"/*.log "$dir"/*.out; do [ -f "$f" ] && { echo "== $f"; tail -25 "$f"; }; done; echo "FAIL: $*" >&2; exit 1; }
instrument="$HILGATE_SOURCE_DIR/tests/integration/scpi_instrument.py"

# start_instrument NAME ARGS...: the instrument on a free TCP port; sets $port
start_instrument() {
    local name=$1; shift
    rm -f "$dir/$name.ready"
    $PY "$instrument" --tcp 0 --ready-file "$dir/$name.ready" --log "$dir/$name.log" "$@" 2>/dev/null & pids+=($!)
    for _ in $(seq 100); do [ -s "$dir/$name.ready" ] && break; sleep 0.05; done
    port=$(cat "$dir/$name.ready") || fail "$name did not start"
}

# bench NAME ENDPOINT-LINE DURATION: the closed-loop example on this instrument, at speed 1
bench() {
    sed -e "s|^tcp = .*|$2|" -e "s|/tmp/hilgate-demo/cl-adc|$dir/$1-adc|" \
        -e "s|/tmp/hilgate-demo/closed-loop.sock|$dir/$1.sock|" -e 's/^speed = .*/speed = 1/' \
        -e "s/^duration_s = 240/duration_s = $3/" "$HILGATE_SOURCE_DIR/examples/closed-loop.toml" >"$dir/$1.toml"
}
run() { "$HILGATE" run "$dir/$1.toml" --no-status --no-record >"$dir/$1.out" 2>&1; }
count() { grep -ci -- "$2" "$dir/$1.log" || true; }

# 1. A clean run: set-points, verification, readback as truth, the safe state at the end.
start_instrument clean
bench clean "tcp = \"127.0.0.1:$port\"" 12
"$HILGATE" check "$dir/clean.toml" >/dev/null || fail "check"
"$HILGATE" run "$dir/clean.toml" --no-status --no-record >"$dir/clean.out" 2>&1 &
run_pid=$!
sleep 6
"$HILGATE" ctl "$dir/clean.sock" status >"$dir/status.json" || fail "ctl status"
wait $run_pid || fail "clean run exit $?"
$PY - "$dir/status.json" <<'PYEOF' || fail "status mid-run"
import json, sys
s = json.load(open(sys.argv[1]))
d = s["stimuli"][0]
assert d["name"] == "adts" and d["state"] == "running", d
assert d["cycles"] > 20 and d["no_answer"] == 0 and d["garbage"] == 0, d
q = {x["name"]: x for x in d["quantities"]}
assert q["altitude"]["readbacks"] > 20, q
# on the ground, taxiing: the test set holds field pressure altitude; CAS follows the taxi speed
assert abs(q["altitude"]["actual_si"] - q["altitude"]["commanded_si"]) < 20, q
print("status ok:", d["cycles"], "cycles")
PYEOF
[ "$(count clean 'RX #[0-9]* SOUR:PRES ALT,')" -gt 20 ] || fail "no altitude set-points"
[ "$(count clean 'RX #[0-9]* SOUR:PRES? ALT')" -gt 20 ] || fail "set-points not read back"
[ "$(count clean 'RX #[0-9]* SYST:ERR?')" -gt 20 ] || fail "error queue not checked"
[ "$(count clean 'RX #[0-9]* SOUR:RATE ALT,6000')" -eq 1 ] || fail "rate not sent once"
tail -3 "$dir/clean.log" | grep -qi 'SOUR:GTGR' || grep -qi 'RX #[0-9]* SOUR:GTGR$' "$dir/clean.log" || fail "no safe state at the end"
grep -q 'stimulus adts: safe state sent (SOUR:GTGR)' "$dir/clean.out" || fail "safe state not reported"
grep -q 'Stimulus faults' "$dir/clean.out" || fail "no stimulus summary"

# 2. SIGINT and SIGTERM: the safe state before exit.
for sig in INT TERM; do
    start_instrument "sig$sig"
    bench "sig$sig" "tcp = \"127.0.0.1:$port\"" 60
    "$HILGATE" run "$dir/sig$sig.toml" --no-status --no-record >"$dir/sig$sig.out" 2>&1 &
    p=$!
    sleep 3
    kill -"$sig" $p
    wait $p || true
    [ "$(count "sig$sig" 'RX #[0-9]* SOUR:GTGR$')" -ge 1 ] || fail "SIG$sig: no safe state"
done

# 3. No answer: FAILED, validation paused (reason stimulus), the safe state attempted, counted.
start_instrument mute --mute-after 40
bench mute "tcp = \"127.0.0.1:$port\"" 6
run mute || true
grep -q 'stimulus adts: FAILED: no answer' "$dir/mute.out" || fail "mute: not FAILED"
grep -q 'adts FAILED' "$dir/mute.out" || fail "mute: FAILED not in the summary"
[ "$(count mute 'RX #[0-9]* SOUR:GTGR$')" -ge 1 ] || fail "mute: safe state not attempted"

# 4. Garbage replies: FAILED as garbage.
start_instrument garbage --garbage-after 30
bench garbage "tcp = \"127.0.0.1:$port\"" 4
run garbage || true
grep -q 'stimulus adts: FAILED: garbage' "$dir/garbage.out" || fail "garbage: not FAILED"

# run_with_status NAME AFTER CHECK: the run in the background, its control socket's stimulus status AFTER
# seconds in, then CHECK (a Python expression on d, the first stimulus device) on that status.
run_with_status() {
    "$HILGATE" run "$dir/$1.toml" --no-status --no-record >"$dir/$1.out" 2>&1 &
    local p=$!
    sleep "$2"
    "$HILGATE" ctl "$dir/$1.sock" status >"$dir/$1.json" || fail "$1: ctl"
    wait $p || true
    $PY -c "import json,sys; d=json.load(open(sys.argv[1]))['stimuli'][0]; assert $3, d" "$dir/$1.json" ||
        fail "$1: $3"
}

# 5. A device that refuses a command (its error queue): counted, the device stays up.
start_instrument refuse --error-on SOUR:PRES
bench refuse "tcp = \"127.0.0.1:$port\"" 8
run_with_status refuse 5 'd["device_errors"] > 10 and d["state"] == "running" and d["failures"] == 0'

# 6. The connection drops: FAILED, reconnected with backoff, running again.
start_instrument drop --drop-after 60
bench drop "tcp = \"127.0.0.1:$port\"" 10
run_with_status drop 8 'd["reconnects"] >= 1 and d["failures"] >= 1 and d["state"] == "running"'
[ "$(grep -c -- '-- client connected' "$dir/drop.log")" -ge 2 ] || fail "drop: the instrument saw one connection"

# 7. The serial transport: the same instrument on one end of a socat pty pair, hilgate on the other.
socat -d -d "pty,raw,echo=0,link=$dir/tty-a" "pty,raw,echo=0,link=$dir/tty-b" 2>"$dir/socat.log" & pids+=($!)
for _ in $(seq 50); do [ -e "$dir/tty-a" ] && [ -e "$dir/tty-b" ] && break; sleep 0.1; done
$PY "$instrument" --serial "$dir/tty-a" --ready-file "$dir/serial.ready" --log "$dir/serial.log" 2>/dev/null & pids+=($!)
for _ in $(seq 100); do [ -s "$dir/serial.ready" ] && break; sleep 0.05; done
bench serial "serial = \"$dir/tty-b\"" 5
run serial || fail "serial run"
[ "$(count serial 'RX #[0-9]* SOUR:PRES ALT,')" -gt 10 ] || fail "serial: no set-points"
[ "$(count serial 'RX #[0-9]* SOUR:GTGR$')" -ge 1 ] || fail "serial: no safe state"
echo "stimulus_scpi_test: all cases passed"
