#!/bin/bash
# The libserialport backend on real 16550 UARTs: guest ttyS1 <-> ttyS2 joined by one qemu socket chardev.
# vm-options: --uart-pair
set -euo pipefail
: "${HILGATE:?}" "${HILGATE_SOURCE_DIR:?}" "${HILGATE_VM_RUN:?}"
fail() { echo "FAIL: $*" >&2; exit 1; }
w="$HILGATE_VM_RUN"
# 1. libserialport enumerates both UARTs as native ports
"$HILGATE" ports --json > "$w/ports.json"
python3 -c "
import json, sys
ports = {p['name']: p for p in json.load(open('$w/ports.json'))}
for n in ('/dev/ttyS1', '/dev/ttyS2'):
    assert n in ports and ports[n]['transport'] == 'native', ports
" || fail "ports: $(cat "$w/ports.json")"
# 2. the driver's own cases: settings readback (57600 7E2) and bytes across the pair, opened through a symlink
# (bounded: a crashing test binary can hang in doctest's signal handler instead of exiting)
rc=0
HILGATE_UART_PAIR=/dev/ttyS1:/dev/ttyS2 timeout -k 5 60 "${HILGATE_TEST_DRIVERS:?}" -tc='*real UART pair*' -s \
    > "$w/drivers.log" 2>&1 || rc=$?
cat "$w/drivers.log"
[[ "$rc" == 0 ]] || fail "driver case exit $rc (124: timed out)"
grep -q "HILGATE_UART_PAIR not set" "$w/drivers.log" && fail "UART case skipped"
# 3. emulator -> ttyS1 ... ttyS2 -> monitor, both on libserialport at 115200 8N1, the monitor via a symlink
ln -sf /dev/ttyS2 "$w/a429-rx"
cat > "$w/s.toml" <<'TOML'
equipment = "adc"
[[word]]
label = "203"
rate_hz = 20
value = 12000
[[word]]
label = "213"
period_ms = 300
value = -56.5
TOML
"$HILGATE" monitor a429 "$w/a429-rx" --backend libserialport --baud 115200 --framing cobs --json --duration 4 --interval 4 > "$w/mon.json" &
mon=$!
sleep 0.5
"$HILGATE" emulate a429 --port /dev/ttyS1 --backend libserialport --baud 115200 --framing cobs --schedule "$w/s.toml" --duration 3
wait "$mon"
python3 - "$w/mon.json" <<'PY' || fail "monitor: $(cat "$w/mon.json")"
import json, sys
rows = {j["label"]: j for j in map(json.loads, open(sys.argv[1])) if "label" in j}
assert rows["203"]["value"] == 12000 and rows["203"]["count"] >= 50, rows["203"]
assert rows["213"]["value"] == -56.5, rows["213"]
assert abs(rows["203"]["min_interval_ms"] - 50) < 0.01, rows["203"]
print("uart: ok", rows["203"]["count"], "x 203")
PY
