#!/usr/bin/env bash
# A recorded engine run (written by the record doctest) -> `hilgate report` and `hilgate export`; the HTML is
# rendered in headless Chromium: the screenshot must not be blank, the page script must run, no console error.
set -euo pipefail
h=${HILGATE:?}
build=${HILGATE_BUILD_DIR:?}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

HILGATE_RECORD_DB="$work/run.db" "$build/tests/test_bridge" -tc="record: an engine run*" \
    >"$work/doctest.log" 2>&1 || { cat "$work/doctest.log"; fail "the recording doctest"; }
[ -s "$work/run.db" ] || fail "no record written"

"$h" report "$work/run.db" --out "$work/report.html" >"$work/report.out" || fail "hilgate report"
[ -s "$work/report.html" ] && [ -s "$work/report.json" ] || fail "report.html / report.json missing"
python3 - "$work" <<'PY' || fail "report.json against the record"
import json, sqlite3, sys
work = sys.argv[1]
j = json.load(open(f"{work}/report.json"))
db = sqlite3.connect(f"file:{work}/run.db?mode=ro", uri=True)
names = [r[0] for r in db.execute("SELECT name FROM parameters ORDER BY idx")]
assert [p["name"] for p in j["parameters"]] == names, j["parameters"]
for i, p in enumerate(j["parameters"]):
    n = db.execute("SELECT count(*) FROM samples WHERE parameter = ? AND silent = 0", (i,)).fetchone()[0]
    assert p["samples"] == n and n > 0, (p["name"], p["samples"], n)
    silent = db.execute("SELECT count(*) FROM samples WHERE parameter = ? AND silent = 1", (i,)).fetchone()[0]
    assert p["sent_while_silent"] == silent, (p["name"], p["sent_while_silent"], silent)
    assert p["budget_samples"] + p["samples_in_faults"] + p["samples_without_reference"] == n
assert j["verdict"] == db.execute("SELECT value FROM meta WHERE key = 'verdict'").fetchone()[0]
faults = [f for f in j["faults"] if f["parameter"] == "baro_altitude"]
assert len(faults) == 1 and faults[0]["start_s"] == 15, j["faults"]
if faults[0]["detected_s"] is not None:
    assert abs(faults[0]["time_to_detect_s"] - (faults[0]["detected_s"] - 15)) < 1e-9
PY
html_size=$(stat -c %s "$work/report.html")
[ "$html_size" -lt 2000000 ] || fail "report.html is $html_size bytes"
grep -q "https\?://[a-z]" <(grep -v 'xmlns="http://www.w3.org/2000/svg"' "$work/report.html" | grep -o 'http[s]*://[^" ]*' || true) &&
    fail "the report references an external URL"

# Exports: one CSV per table with the record's row counts; ARINC words whose label decodes to the parameter's.
"$h" export "$work/run.db" --csv "$work/csv" --per-parameter --a429 "$work/words.txt" 2>/dev/null || fail "hilgate export"
python3 - "$work" <<'PY' || fail "exports against the record"
import csv, sqlite3, sys
work = sys.argv[1]
db = sqlite3.connect(f"file:{work}/run.db?mode=ro", uri=True)
for table in ["meta", "parameters", "samples", "health", "faults", "counters", "outcomes"]:
    rows = list(csv.reader(open(f"{work}/csv/{table}.csv")))
    n = db.execute(f"SELECT count(*) FROM {table}").fetchone()[0]
    assert len(rows) == n + 1, (table, len(rows), n)
first = db.execute("SELECT measured FROM samples ORDER BY rowid LIMIT 1").fetchone()[0]
assert float(list(csv.DictReader(open(f"{work}/csv/samples.csv")))[0]["measured"]) == first
labels = dict(db.execute("SELECT name, source_label FROM parameters"))
per = sum(len(list(csv.reader(open(f"{work}/csv/samples/{name}.csv")))) - 1 for name in labels)
assert per == db.execute("SELECT count(*) FROM samples").fetchone()[0]
# The record holds every raw ARINC-429 word in and out: the export lists those, with their bus and direction.
words = [l.split() for l in open(f"{work}/words.txt") if not l.startswith("#")]
# Raw frames are packed into frame_blocks (bridge/record/frame_block.hpp): unpacked here with struct.
import struct
frames = []
for (records,) in db.execute("SELECT records FROM frame_blocks ORDER BY rowid"):
    at = 0
    while at < len(records):
        bus, kind, direction, flags, n, id_, t, ns = struct.unpack_from("<HBBBBIdq", records, at)
        frames.append((kind, direction))
        at += 26 + n
raw = sum(1 for k, d in frames if k == 0)
assert len(list(csv.reader(open(f"{work}/csv/frames.csv")))) == len(frames) + 1  # one row per frame
assert raw > 0 and len(words) == raw, (len(words), raw)
assert raw + sum(1 for k, d in frames if k == 1) == db.execute("SELECT sum(count) FROM frame_blocks").fetchone()[0]
buses = {r[0] for r in db.execute("SELECT name FROM buses WHERE kind = 'a429'")}
ins = sum(1 for k, d in frames if k == 0 and d == 0)
assert sum(1 for w in words if w[2] == "in") == ins
for t, bus, direction, label, sdi, ssm, word in words:
    w = int(word, 16)
    low = w & 0xFF
    rev = int(f"{low:08b}"[::-1], 2)          # wire order: the label's MSB is bit 0
    assert f"{rev:03o}" == label and bus in buses and direction in ("in", "out"), (word, label, bus)
    assert int(ssm) == (w >> 29) & 3 and int(sdi) == (w >> 8) & 3
source_labels = set(labels.values())
assert all(w[3] in source_labels for w in words if w[2] == "in"), "a word in with no bound label"
PY

# Bad input: exit 2 with one line.
set +e
"$h" report "$work/none.db" --out "$work/x.html" 2>/dev/null; [ $? -eq 2 ] || fail "missing record: exit 2"
"$h" export "$work/run.db" 2>/dev/null; [ $? -eq 2 ] || fail "export without a target: exit 2"
echo "not a database" >"$work/junk.db"
"$h" report "$work/junk.db" --out "$work/x.html" 2>/dev/null; [ $? -eq 2 ] || fail "junk record: exit 2"
set -e

# Render offline in headless Chromium.
chromium=$(command -v chromium || command -v chromium-browser || true)
[ -n "$chromium" ] || fail "chromium is not installed (tools/deps/test.txt)"
flags=(--headless --no-sandbox --disable-gpu --disable-background-networking --disable-component-update
       --disable-sync --no-first-run --user-data-dir="$work/profile" --enable-logging=stderr --v=0)
timeout 120 "$chromium" "${flags[@]}" --window-size=1280,2000 --screenshot="$work/shot.png" \
    "file://$work/report.html" >"$work/shot.log" 2>&1 || { cat "$work/shot.log"; fail "chromium screenshot"; }
timeout 120 "$chromium" "${flags[@]}" --dump-dom "file://$work/report.html" >"$work/dom.html" 2>"$work/dom.log" ||
    fail "chromium --dump-dom"
grep -q "rendered 6 plots" "$work/dom.html" || fail "the page script did not run (no marker in the DOM)"
if grep -E "Uncaught|ERROR:CONSOLE|CONSOLE\([0-9]+\)" "$work/shot.log" "$work/dom.log"; then
    fail "console errors while rendering"
fi
python3 - "$work/shot.png" <<'PY' || fail "the screenshot is blank"
# A PNG decoder in the standard library (8-bit RGB/RGBA, non-interlaced, as Chromium writes them).
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n"
pos, idat = 8, b""
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
assert depth == 8 and color in (2, 6) and interlace == 0, (depth, color, interlace)
bpp = 3 if color == 2 else 4
raw, stride = zlib.decompress(idat), w * bpp
prev, rows, i = bytearray(stride), [], 0
for _ in range(h):
    f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
    i += 1 + stride
    for x in range(stride):
        a = line[x - bpp] if x >= bpp else 0
        b, c = prev[x], prev[x - bpp] if x >= bpp else 0
        if f == 1: line[x] = (line[x] + a) & 255
        elif f == 2: line[x] = (line[x] + b) & 255
        elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(line)
    prev = line
nonwhite = coloured = 0
for line in rows:
    for x in range(0, stride, bpp):
        r, g, b = line[x], line[x + 1], line[x + 2]
        nonwhite += (r, g, b) != (255, 255, 255)
        coloured += max(r, g, b) - min(r, g, b) > 60   # plot colours, not text grey
total = w * h
print(f"screenshot {w}x{h}: {100 * nonwhite / total:.1f} % non-white, {100 * coloured / total:.1f} % coloured")
assert nonwhite > 0.03 * total and coloured > 0.005 * total
PY
# `tools/dev docs` (HILGATE_DOCS_SCREENSHOT=docs/report.png) keeps this checked screenshot as the README's picture.
if [ -n "${HILGATE_DOCS_SCREENSHOT:-}" ]; then
    cp "$work/shot.png" "$HILGATE_DOCS_SCREENSHOT" && echo "screenshot copied to $HILGATE_DOCS_SCREENSHOT"
fi
echo "report render test: OK ($html_size bytes)"
