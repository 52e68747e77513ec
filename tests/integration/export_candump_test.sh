#!/usr/bin/env bash
# `hilgate export --candump` checked by independent parsers: a record with CAN frames written by hand through
# Python's sqlite3 (classic, extended, FD with BRS, remote; in and out) - schema 3 (frames packed into
# frame_blocks with struct, from the layout in bridge/record/frame_block.hpp) and schema 2 (a row per frame) -
# exported, then read back by can-utils' own log parser (log2long: canplayer needs a CAN socket even to parse,
# this kernel has none) and by python-can's CanutilsLogReader when it is installed.
set -euo pipefail
h=${HILGATE:?}
dir=$(mktemp -d "${HILGATE_BUILD_DIR:-/tmp}/export-candump-test.XXXXXX")
trap 'rm -rf "$dir"' EXIT
fail() { cat "$dir/can.log" "$dir/long.txt" 2>/dev/null; echo "FAIL: $*" >&2; exit 1; }
command -v log2long >/dev/null || fail "log2long missing (apt-get install can-utils)"

for schema in 3 2; do
python3 - "$dir/run.db" $schema <<'PY'
import sqlite3, struct, sys
schema = int(sys.argv[2])
db = sqlite3.connect(sys.argv[1])
db.executescript("""
DROP TABLE IF EXISTS meta; DROP TABLE IF EXISTS samples; DROP TABLE IF EXISTS buses;
DROP TABLE IF EXISTS frames; DROP TABLE IF EXISTS frame_blocks;
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE samples(parameter INTEGER);
CREATE TABLE buses(idx INTEGER PRIMARY KEY, name TEXT, kind TEXT, interface TEXT);
CREATE TABLE frames(bus INTEGER, kind INTEGER, direction INTEGER, id INTEGER, flags INTEGER, len INTEGER,
  data BLOB, t_capture_s REAL, t_capture_ns INTEGER);
CREATE TABLE frame_blocks(first_t_s REAL, last_t_s REAL, count INTEGER, records BLOB);
INSERT INTO buses VALUES(0, 'adc-429', 'a429', '/tmp/x'), (1, 'nav-can', 'can', 'vcan3');
""")
db.execute("DROP TABLE frame_blocks" if schema == 2 else "DROP TABLE frames")
db.execute("INSERT INTO meta VALUES('schema_version', ?)", (str(schema),))
t0 = 1_700_000_000_000_000_000
rows = [
    (1, 1, 0, 0x123, 0, 3, bytes([0x11, 0x22, 0x33])),           # classic 11-bit
    (1, 1, 0, 0x80000000 | 0x18FEF100, 0, 8, bytes(range(8))),  # extended
    (1, 1, 1, 0x456, 1 | 2, 12, bytes(range(12))),              # FD + BRS, sent by us
    (1, 1, 0, 0x7FF, 4, 4, bytes(4)),                           # remote, 4 bytes requested
    (0, 0, 0, 0o203, 0, 4, bytes([0xC1, 0x40, 0x7E, 0x65])),     # an ARINC-429 word: not in the log
]
blocks = [b"", b""]
for i, (bus, kind, d, id_, flags, n, data) in enumerate(rows):
    t, ns = i * 0.25, t0 + i * 250_000_000
    if schema == 2:
        db.execute("INSERT INTO frames VALUES(?,?,?,?,?,?,?,?,?)", (bus, kind, d, id_, flags, n, data, t, ns))
    else:  # u16 bus, u8 kind, u8 direction, u8 flags, u8 len, u32 id, f64 t_capture_s, i64 t_capture_ns, data
        blocks[i // 3] += struct.pack("<HBBBBIdq", bus, kind, d, flags, n, id_, t, ns) + data
for b in blocks if schema == 3 else []:
    db.execute("INSERT INTO frame_blocks VALUES(0, 0, 0, ?)", (b,))
db.commit()
PY
"$h" export "$dir/run.db" --candump "$dir/can.log" 2>"$dir/err" || fail "export: $(cat "$dir/err")"
grep -q "4 CAN frames" "$dir/err" || fail "export count: $(cat "$dir/err")"
log2long <"$dir/can.log" >"$dir/long.txt"
python3 - "$dir/long.txt" <<'PY' || fail "log2long output"
import sys
lines = [l.split() for l in open(sys.argv[1]) if l.strip()]
assert len(lines) == 4, lines
# log2long: (time) iface id [len] bytes...
assert lines[0][:4] == ["(1700000000.000000)", "vcan3", "123", "[3]"] and lines[0][4:7] == ["11", "22", "33"], lines[0]
assert lines[1][2] == "18FEF100" and lines[1][3] == "[8]" and lines[1][4:12] == ["00", "01", "02", "03", "04", "05", "06", "07"], lines[1]
assert lines[2][0] == "(1700000000.500000)" and lines[2][2] == "456" and lines[2][3] == "[12]", lines[2]
assert lines[3][2] == "7FF" and "remote" in " ".join(lines[3]), lines[3]
PY
"$h" export "$dir/run.db" --candump "$dir/out.log" --direction out 2>/dev/null
[ "$(wc -l <"$dir/out.log")" = 1 ] || fail "direction out: $(cat "$dir/out.log")"
grep -q "456##1000102030405060708090A0B" "$dir/out.log" || fail "direction out: $(cat "$dir/out.log")"
if python3 -c 'import can' 2>/dev/null; then
    python3 - "$dir/can.log" <<'PY' || fail "python-can"
import can, sys
msgs = list(can.CanutilsLogReader(sys.argv[1]))
assert len(msgs) == 4, msgs
assert msgs[0].arbitration_id == 0x123 and bytes(msgs[0].data) == b"\x11\x22\x33" and not msgs[0].is_extended_id
assert msgs[1].arbitration_id == 0x18FEF100 and msgs[1].is_extended_id
assert msgs[2].is_fd and msgs[2].bitrate_switch and len(msgs[2].data) == 12
assert msgs[3].is_remote_frame
assert abs(msgs[1].timestamp - 1700000000.25) < 1e-6
PY
else
    echo "python-can not installed: checked with log2long only"
fi
echo "schema $schema: ok"
done
# A block cut short is refused with its rowid, never read past.
python3 - "$dir/run.db" <<'PY'
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
db.execute("DROP TABLE frames")
db.execute("CREATE TABLE frame_blocks(first_t_s REAL, last_t_s REAL, count INTEGER, records BLOB)")
db.execute("INSERT INTO frame_blocks VALUES(0, 0, 1, x'0100010000030000')")
db.commit()
PY
if "$h" export "$dir/run.db" --candump "$dir/bad.log" 2>"$dir/err"; then fail "a truncated block was accepted"; fi
grep -q "frame block 1 is malformed" "$dir/err" || fail "truncated block error: $(cat "$dir/err")"
echo "export candump test passed"
