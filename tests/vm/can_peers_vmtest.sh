#!/bin/bash
# hilgate against independent peers on real vcan: can-utils (cangen, candump, canplayer) and python-can.
set -euo pipefail
: "${HILGATE:?}" "${HILGATE_CAN_FORWARD:?bench_can_forward not built}" "${HILGATE_SOURCE_DIR:?}"
T="$(mktemp -d)"
PY=/usr/bin/python3
pass() { echo "PASS: $*"; }
SYNC=1FFFFFFF  # start_candump's marker frame (extended id, no data): dropped from what the checks compare
frames() { awk -v s="$SYNC#" '$3 != s {print $3}' "$1"; }  # the ID#DATA column of a candump log
no_sync() { grep -v " $SYNC#" "$1" || true; }
stop() { kill -INT "$@" 2>/dev/null || true; wait "$@" 2>/dev/null || true; }
# Starts candump -L on the interfaces into OUT (line-buffered, a deep receive queue) and returns once it has
# heard a marker frame on each: on a loaded TCG VM a fixed sleep missed the first frames. Sets cd_pid.
start_candump() {
    local out=$1 ifc
    shift
    stdbuf -oL candump -L -r 8000000 "$@" > "$out" &
    cd_pid=$!
    for ifc in "$@"; do
        for _ in $(seq 200); do
            cansend "$ifc" "$SYNC#"
            grep -qs " $ifc $SYNC#" "$out" && continue 2
            sleep 0.05
        done
        echo "FAIL: candump on $ifc never started"; exit 1
    done
}
# Waits (up to 20 s) until the frames of LOG on IFACE, marker frames aside, number at least N.
wait_frames() {
    for _ in $(seq 400); do
        (( $(awk -v i="$2" -v s="$SYNC#" '$2 == i && $3 != s' "$1" | wc -l) >= $3 )) && return 0
        sleep 0.05
    done
}
# Waits until FILE exists and contains PATTERN (monitor opens --log after its socket; the forwarder says ready).
wait_for() {
    for _ in $(seq 300); do
        if [[ -n "${2:-}" ]]; then grep -qs "$2" "$1" && return 0; else [[ -e "$1" ]] && return 0; fi
        sleep 0.1
    done
    echo "FAIL: $1 never showed '${2:-}'"; exit 1
}

# 1. cangen -> hilgate (monitor --log) and candump side by side: the same frames with the same kernel timestamps.
start_candump "$T/cd.log" vcan0
"$HILGATE" monitor can vcan0 --json --log "$T/hg.log" > "$T/mon.json" &  # until told: the VM's pace varies
mon=$!
wait_for "$T/hg.log"
sleep 0.2
cangen vcan0 -n 400 -g 1 -L 8
cangen vcan0 -n 100 -g 1 -e
cangen vcan0 -n 100 -g 1 -f
cangen vcan0 -n 50 -g 1 -R
wait_frames "$T/cd.log" vcan0 650
wait_frames "$T/hg.log" vcan0 650  # the monitor flushes its log with every table it prints
stop $cd_pid $mon
no_sync "$T/cd.log" > "$T/cd_frames.log"
[[ "$(wc -l < "$T/cd_frames.log")" == 650 ]] || { echo "candump saw $(wc -l < "$T/cd_frames.log") frames, not 650"; exit 1; }
diff "$T/cd_frames.log" "$T/hg.log" > "$T/diff" ||
    { head "$T/diff"; echo "FAIL: hilgate's log differs from candump -L"; exit 1; }
$PY - "$T/mon.json" <<'PY'
import json, sys
last = [json.loads(l) for l in open(sys.argv[1])][-1]
assert last.get("final"), last
assert sum(r["count"] for r in last["ids"]) == 650, last["counters"]
assert last["counters"]["rx_dropped"] == 0 and last["state"] == "error-active"
PY
pass "cangen -> hilgate monitor: 650 frames, log identical to candump -L (ids, data, kernel timestamps)"

# 2. hilgate's recording replays through canplayer unchanged (onto vcan1, recorded by candump).
start_candump "$T/replay.log" vcan1
canplayer -I "$T/hg.log" vcan1=vcan0
wait_frames "$T/replay.log" vcan1 650
stop $cd_pid
diff <(frames "$T/hg.log") <(frames "$T/replay.log") > "$T/diff" ||
    { head "$T/diff"; echo "FAIL: replay differs ($(frames "$T/replay.log" | wc -l) of 650 frames heard)"; exit 1; }
pass "hilgate's candump-format recording replays through canplayer frame for frame"

# 3. canplayer replays a hand-made CANaerospace log into hilgate: values, names and message-code errors.
"$HILGATE" monitor can vcan2 --canaerospace --json --log "$T/canas.log" > "$T/canas.json" &  # until told
mon=$!
wait_for "$T/canas.log"
canplayer -I "$HILGATE_SOURCE_DIR/tests/vm/data/canaerospace.log" vcan2=can0
wait_frames "$T/canas.log" vcan2 "$(grep -c '^(' "$HILGATE_SOURCE_DIR/tests/vm/data/canaerospace.log")"
stop $mon
$PY - "$T/canas.json" <<'PY'
import json, sys
last = [json.loads(l) for l in open(sys.argv[1])][-1]
ids = {r["id"]: r for r in last["ids"]}
assert ids["13B"]["values"] == {"indicated_airspeed": 51.5} and ids["13B"]["unit"] == "m/s", ids["13B"]
assert ids["13B"]["count"] == 4 and ids["13B"]["lost"] == 1 and ids["13B"]["repeated"] == 0
assert ids["141"]["values"] == {"heading_angle": 90.25} and ids["141"]["repeated"] == 1 and ids["141"]["lost"] == 0
assert ids["142"]["values"] == {"standard_altitude": 1000.0}
assert ids["42E"]["values"] == {"radio_height": 152.5} and ids["42E"]["node_id"] == 10
assert ids["7E0"]["decode_errors"] == 1 and ids["7E0"]["values"] == {}
PY
pass "canplayer -> hilgate --canaerospace: values, units, 1 lost and 1 repeated frame counted"

# 4. cangen -> hilgate's forwarder (SocketCanBus in and out) -> candump: every frame, in order.
"$HILGATE_CAN_FORWARD" --forward vcan0:vcan1 --raw > "$T/fwd.json" 2> "$T/fwd.err" &  # until told
fwd=$!
wait_for "$T/fwd.err" ready
start_candump "$T/both.log" vcan0 vcan1
cangen vcan0 -n 500 -g 1 -f -b
cangen vcan0 -n 500 -g 1 -e
wait_frames "$T/both.log" vcan1 1000
stop $cd_pid $fwd
diff <(awk -v s="$SYNC#" '$2=="vcan0" && $3 != s {print $3}' "$T/both.log") \
    <(awk -v s="$SYNC#" '$2=="vcan1" && $3 != s {print $3}' "$T/both.log") > "$T/diff" ||
    { head "$T/diff"; cat "$T/fwd.json" "$T/fwd.err"; echo "FAIL: forwarded frames differ"; exit 1; }
[[ "$(awk -v s="$SYNC#" '$2=="vcan1" && $3 != s' "$T/both.log" | wc -l)" == 1000 ]] || { echo "FAIL: not 1000 frames forwarded"; exit 1; }
pass "cangen -> SocketCanBus forwarder -> candump: 1000 FD/extended frames in order"

# 5. python-can as an independent sender and receiver, through the CANaerospace decode -> republish path.
"$HILGATE_CAN_FORWARD" --forward vcan2:vcan3 --node-id 77 > "$T/canas_fwd.json" 2> "$T/canas_fwd.err" &
fwd=$!
"$HILGATE" monitor can vcan2 --log "$T/py.log" --json > /dev/null &
mon=$!
wait_for "$T/canas_fwd.err" ready
wait_for "$T/py.log"
$PY "$HILGATE_SOURCE_DIR/tests/vm/can_python_peer.py" vcan2 vcan3 "$T/py_expected.txt" ||
    { stop $fwd; cat "$T/canas_fwd.json" "$T/canas_fwd.err"; exit 1; }
sleep 0.5
stop $mon $fwd  # both run until told: python's start-up time in the VM is not predictable
diff "$T/py_expected.txt" <(frames "$T/py.log") || { echo "FAIL: hilgate recorded other frames than python-can sent"; exit 1; }
pass "python-can -> hilgate: recorded frames match python's own rendering; republished values and codes checked"
rm -rf "$T"
