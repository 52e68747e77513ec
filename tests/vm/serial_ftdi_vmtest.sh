#!/bin/bash
# The emulated FTDI adapter (qemu usb-serial, 0403:6001, serial HG0001): `hilgate ports` shows its USB identity,
# `udevadm test` with our rules gives the stable symlink, and the libserialport backend writes COBS frames to it
# (qemu's file chardev records them; decoded here by an independent COBS reader).
# vm-options: --ftdi HG0001
set -euo pipefail
: "${HILGATE:?}" "${HILGATE_SOURCE_DIR:?}" "${HILGATE_VM_RUN:?}"
fail() { echo "FAIL: $*" >&2; exit 1; }
w="$HILGATE_VM_RUN"
for _ in $(seq 50); do [[ -e /dev/ttyUSB0 ]] && break; sleep 0.1; done
[[ -e /dev/ttyUSB0 ]] || fail "no /dev/ttyUSB0"
"$HILGATE" ports --json > "$w/ports.json"
python3 -c "
import json
p = {p['name']: p for p in json.load(open('$w/ports.json'))}['/dev/ttyUSB0']
assert p['transport'] == 'usb' and p['usb_vid'] == '0403' and p['usb_pid'] == '6001', p
assert p['serial_number'] == 'HG0001', p
" || fail "ports: $(cat "$w/ports.json")"
"$HILGATE" ports | grep -E '^/dev/ttyUSB0 +usb +0403:6001 +HG0001' || fail "ports table"
# udev reads /run/udev/rules.d too; /run is the guest's tmpfs, so the rules can be tried without installing
mkdir -p /run/udev/rules.d
cp "$HILGATE_SOURCE_DIR/udev/60-hilgate-serial.rules" /run/udev/rules.d/
udevadm test --action=add /sys/class/tty/ttyUSB0 > "$w/udev.log" 2>&1 || true
grep -q 'hilgate/serial/0403_6001-HG0001' "$w/udev.log" || fail "no symlink: $(tail -40 "$w/udev.log")"
grep -q 'ID_MM_DEVICE_IGNORE=1' "$w/udev.log" || fail "ModemManager not told off"
# the libserialport backend through the stable name (made by hand: no udevd runs in the VM)
ln -sf /dev/ttyUSB0 "$w/hilgate-ftdi"
printf '[[word]]\nlabel = "203"\nrate_hz = 50\nvalue = 35000\n' > "$w/s.toml"
"$HILGATE" emulate a429 --port "$w/hilgate-ftdi" --backend libserialport --baud 921600 --framing cobs --schedule "$w/s.toml" --duration 2
sleep 0.5
python3 - "$w/ftdi.out" <<'PY'
import sys
data = open(sys.argv[1], "rb").read()
words = []
for frame in data.split(b"\x00")[:-1]:
    out, i = bytearray(), 0
    while i < len(frame):
        code = frame[i]; out += frame[i + 1:i + code]; i += code
        if code < 0xFF and i < len(frame): out.append(0)
    assert len(out) == 8, frame.hex()
    words.append(int.from_bytes(out[4:], "little"))
# 203 = 0xC1 in wire order, 35000 ft at 1 ft from bit 12, SSM 3: every word the same
assert len(words) >= 90, len(words)
assert all(w & 0xFF == 0xC1 and (w >> 11) & 0x1FFFF == 35000 and (w >> 29) & 3 == 3 for w in words), hex(words[0])
print("ftdi: ok,", len(words), "frames")
PY
