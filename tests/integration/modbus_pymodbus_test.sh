#!/bin/bash
# hilgate's Modbus client polls a third-party device played by pymodbus 3.0 (floats in ABCD and CDAB, i32, f64,
# scaled u16, bit fields, coils) next to hilgate's own emulator, which stops answering mid-run: the emulated
# device must go stale and come back through a reconnect while the pymodbus device keeps its schedule.
set -euo pipefail
: "${HILGATE:?}" "${HILGATE_SOURCE_DIR:?}"
PY=/usr/bin/python3  # Debian's interpreter, where python3-pymodbus lives
$PY -c "from pymodbus.server import StartTcpServer" || { echo "FAIL: pymodbus cannot start a server (tools/dev doctor)" >&2; exit 1; }
dir=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$dir"' EXIT
free_port() { $PY -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
py_port=$(free_port); hg_port=$(free_port)

$PY "$HILGATE_SOURCE_DIR/tests/integration/modbus_pymodbus_device.py" "$py_port" 2>"$dir/py.log" & pids+=($!)
for _ in $(seq 50); do
    $PY -c "import socket,sys; socket.create_connection(('127.0.0.1',$py_port),0.2)" 2>/dev/null && break; sleep 0.1
done
# Started once pymodbus is up, and polled once it listens: its fault window counts from its own start, and a
# slow start (a sanitizer build, a loaded machine) must not eat the good polls before the fault.
"$HILGATE" emulate modbus --tcp "127.0.0.1:$hg_port" --no-response --fault-at 2 --fault-until 4.5 --duration 12 \
    2>"$dir/emu.log" & pids+=($!)
for _ in $(seq 100); do grep -q "tcp server on" "$dir/emu.log" && break; sleep 0.1; done

cat >"$dir/ctrl-map.toml" <<'MAP'
[[register]]
name = "static_pressure_hpa"
table = "holding"
address = 0
type = "f32"
unit = "hPa"
[[register]]
name = "temperature_degc"
table = "holding"
address = 2
type = "f32"
order = "CDAB"
unit = "degC"
[[register]]
name = "counter"
table = "holding"
address = 4
type = "i32"
[[register]]
name = "pitot_hpa"
table = "holding"
address = 6
type = "u16"
scale = 0.01
unit = "hPa"
[[register]]
name = "static_inhg"
table = "holding"
address = 8
type = "f64"
unit = "inHg"
[[register]]
name = "ready"
table = "input"
address = 0
type = "bits"
bit = 0
[[register]]
name = "leak_test_done"
table = "input"
address = 0
type = "bits"
bit = 2
[[register]]
name = "vent_valve"
table = "coil"
address = 2
[[register]]
name = "alarm"
table = "discrete"
address = 1
MAP
cat >"$dir/ats-map.toml" <<'MAP'
[[register]]
name = "altitude_ft"
table = "holding"
address = 0
type = "f32"
unit = "ft"
[[register]]
name = "status"
table = "holding"
address = 10
type = "u16"
MAP
cat >"$dir/poll.toml" <<CFG
[[device]]
name = "ctrl"
tcp = "127.0.0.1:$py_port"
map = "ctrl-map.toml"
period_ms = 50

[[device]]
name = "ats"
tcp = "127.0.0.1:$hg_port"
map = "ats-map.toml"
period_ms = 50
response_timeout_ms = 100
retries = 0
stale_after = 3
backoff_min_ms = 200
backoff_max_ms = 800
CFG

"$HILGATE" modbus poll "$dir/poll.toml" --duration 8 >"$dir/out.jsonl"
$PY - "$dir/out.jsonl" <<'CHECK'
import json, math, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
values = [r for r in rows if "name" in r]
summary = {r["device"]: r for r in rows if "polls" in r}

def last_ok(dev, name):
    ok = [r for r in values if r["device"] == dev and r["name"] == name and r["status"] == "ok"]
    assert ok, f"no ok value for {dev}.{name}"
    return ok[-1]["value"]

expect = {"static_pressure_hpa": 1013.25, "temperature_degc": -12.5, "counter": -123456, "pitot_hpa": 42.0,
          "static_inhg": 29.9212598425, "ready": 1, "leak_test_done": 1, "vent_valve": 1, "alarm": 1}
for name, want in expect.items():
    got = last_ok("ctrl", name)
    assert math.isclose(got, want, rel_tol=1e-12), f"ctrl.{name}: {got} != {want}"
ats = [r for r in values if r["device"] == "ats"]
statuses = [r["status"] for r in ats]
assert "stale" in statuses, f"ats never went stale: {set(statuses)}"
first_stale = statuses.index("stale")
assert "ok" in statuses[:first_stale] and "ok" in statuses[first_stale:], "ats must be ok before and after"
t_stale = ats[first_stale]["t_ns"]
t_back = next(r["t_ns"] for r in ats[first_stale:] if r["status"] == "ok")
during = [r for r in values if r["device"] == "ctrl" and r["name"] == "static_pressure_hpa"
          and t_stale < r["t_ns"] < t_back and r["status"] == "ok"]
# The outage lasts about 2 s; at 20 Hz the other device must keep being polled through it.
assert len(during) >= 10, f"ctrl was starved during the outage: {len(during)} polls"
assert summary["ctrl"]["timeouts"] == 0 and summary["ctrl"]["exceptions"] == 0, summary["ctrl"]
assert summary["ats"]["timeouts"] >= 3 and summary["ats"]["reconnects"] >= 1, summary["ats"]
assert summary["ats"]["stale"] is False, summary["ats"]
print("ok:", {d: {k: s[k] for k in ("polls", "ok", "timeouts", "reconnects")} for d, s in summary.items()})
CHECK
