#!/usr/bin/env bash
# hilgate emulate a429 -> socat pty pair -> hilgate monitor a429, for every framing; and emulate --pty (the
# virtual bus hilgate creates) -> monitor. Expected values come from the schedule (constants) and the label DB.
set -euo pipefail
: "${HILGATE:?}" "${HILGATE_SOURCE_DIR:?}"
work=$(mktemp -d /tmp/hilgate-a429-XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > "$work/schedule.toml" <<'TOML'
equipment = "adc"
[[word]]
label = "203"
rate_hz = 20
value = 12000
[[word]]
label = "213"
period_ms = 300
value = -56.5
[[word]]
label = "212"
rate_hz = 10
value = -800
bad_parity_every = 5
TOML

check() {  # check <json-lines file> <framing>
    python3 - "$1" "$2" <<'PY'
import json, sys
rows = {}
status = None
for line in open(sys.argv[1]):
    j = json.loads(line)
    if "framer" in j: status = j
    else: rows[j["label"]] = j
framing = sys.argv[2]
assert status is not None, "no status line"
assert set(rows) == {"203", "213", "212"}, f"labels seen: {sorted(rows)}"
assert rows["203"]["value"] == 12000 and rows["203"]["unit"] == "ft", rows["203"]
assert rows["213"]["value"] == -56.5, rows["213"]
assert rows["212"]["value"] == -800, rows["212"]
# ~2.5 s of a 20 Hz label: at least 35 words; every 5th 212 word has bad parity
assert rows["203"]["count"] >= 35, rows["203"]
assert rows["203"]["parity_errors"] == 0
n = rows["212"]["count"]
assert n >= 15 and abs(rows["212"]["parity_errors"] - n / 5) <= 1.01, rows["212"]
assert status["framer"]["framing_errors"] == 0, status
if framing in ("cobs", "ascii"):  # converter timestamps: intervals exact to the microsecond
    assert abs(rows["203"]["min_interval_ms"] - 50) < 0.01 and abs(rows["203"]["max_interval_ms"] - 50) < 0.01, rows["203"]
    assert rows["203"]["status"] == "ok", rows["203"]
print(f"{framing}: ok, {rows['203']['count']} x 203, {n} x 212 ({rows['212']['parity_errors']} parity errors)")
PY
}

for framing in cobs sync7 ascii raw-le raw-be; do
    socat "pty,raw,echo=0,link=$work/tx" "pty,raw,echo=0,link=$work/rx" & pids+=($!)
    for _ in $(seq 50); do [[ -e $work/tx && -e $work/rx ]] && break; sleep 0.1; done
    "$HILGATE" monitor a429 "$work/rx" --framing "$framing" --json --duration 3 --interval 3 > "$work/$framing.json" &
    mon=$!
    sleep 0.3
    "$HILGATE" emulate a429 --port "$work/tx" --framing "$framing" --schedule "$work/schedule.toml" --duration 3 2> "$work/emu.log"
    wait "$mon" || fail "monitor exited $?"
    check "$work/$framing.json" "$framing" || fail "$framing: $(cat "$work/$framing.json")"
    kill "${pids[-1]}"; wait "${pids[-1]}" 2>/dev/null || true
done

# The virtual bus: hilgate creates the pty and publishes the link, removes it on exit.
"$HILGATE" emulate a429 --pty "$work/bus" --framing cobs --schedule "$work/schedule.toml" --duration 4 2> "$work/emu.log" &
emu=$!
for _ in $(seq 50); do [[ -L $work/bus ]] && break; sleep 0.1; done
[[ -L $work/bus ]] || fail "no symlink $work/bus"
"$HILGATE" monitor a429 "$work/bus" --framing cobs --json --duration 3 --interval 3 > "$work/bus.json"
wait "$emu"
check "$work/bus.json" cobs
[[ ! -e $work/bus ]] || fail "symlink left behind"

# Bad input: exit 2 with one line.
set +e
"$HILGATE" monitor a429 "$work/nope" --framing cobs --duration 1 2> "$work/err"; rc=$?
[[ $rc == 2 ]] || fail "missing port: exit $rc"
"$HILGATE" emulate a429 --pty "$work/x" --framing slip --schedule "$work/schedule.toml" 2> "$work/err"; rc=$?
[[ $rc == 2 ]] && grep -q "unknown framing" "$work/err" || fail "bad framing: exit $rc"
printf '[[word]]\nlabel = "203"\nrate_hz = 1\nvalue = 999999\n' > "$work/bad.toml"
"$HILGATE" emulate a429 --pty "$work/x" --framing cobs --schedule "$work/bad.toml" 2> "$work/err"; rc=$?
[[ $rc == 2 ]] && grep -q "bad.toml:1:" "$work/err" || fail "bad schedule: exit $rc $(cat "$work/err")"
echo "all ok"
