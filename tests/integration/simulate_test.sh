#!/usr/bin/env bash
# `hilgate simulate`: the CSV contract, determinism per seed, fault windows, CSV truth round trip, config errors.
set -euo pipefail
h=${HILGATE:?}
src=${HILGATE_SOURCE_DIR:?}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Every example runs; header starts with t_s and truth columns; one row per step (60 s at 5 Hz -> 301 rows).
for cfg in "$src"/examples/sim-*.toml; do
    "$h" simulate "$cfg" --duration 60 --rate 5 --out "$work/ex.csv" --event gear_up@20 --quiet ||
        fail "simulate $(basename "$cfg")"
    python3 - "$work/ex.csv" "$(basename "$cfg")" <<'PY' || fail "contract of $(basename "$cfg")"
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
head = rows[0]
assert head[0] == "t_s" and head[1] == "truth.latitude_deg", head[:3]
assert len(rows) == 302, (sys.argv[2], len(rows))
assert all(len(r) == len(head) for r in rows)
assert abs(float(rows[-1][0]) - 60.0) < 1e-9
sensors = [c for c in head if not c.startswith("truth.") and c != "t_s"]
assert sensors and all("." in c for c in sensors), sensors
PY
done

cat > "$work/base.toml" <<'EOF2'
[[sensor]]
name = "baro"
type = "baro_altimeter"
[[sensor]]
name = "gnss"
type = "gnss"
EOF2
cp "$work/base.toml" "$work/fault.toml"
cat >> "$work/fault.toml" <<'EOF2'
[[fault]]
target = "baro.altitude_m"
type = "bias"
value = 50
start_s = 10
end_s = 20
[[fault]]
target = "gnss.latitude_deg"
type = "dropout"
start_s = 30
end_s = 35
EOF2

# Same seed: bit-identical files; another seed: different sensor values, same truth.
"$h" simulate "$work/base.toml" --duration 60 --seed 3 --out "$work/a.csv" --quiet
"$h" simulate "$work/base.toml" --duration 60 --seed 3 --out "$work/b.csv" --quiet
"$h" simulate "$work/base.toml" --duration 60 --seed 4 --out "$work/c.csv" --quiet
cmp -s "$work/a.csv" "$work/b.csv" || fail "one seed gave two different files"
cmp -s "$work/a.csv" "$work/c.csv" && fail "two seeds gave the same file"

# The fault run differs from the clean run exactly by +50 m inside [10, 20) and by nothing outside;
# the GNSS latitude is empty inside [30, 35).
"$h" simulate "$work/fault.toml" --duration 60 --seed 3 --out "$work/f.csv" --reference --quiet
python3 - "$work/a.csv" "$work/f.csv" <<'PY' || fail "fault windows"
import csv, sys
a = list(csv.DictReader(open(sys.argv[1])))
f = list(csv.DictReader(open(sys.argv[2])))
for ra, rf in zip(a, f):
    t = float(ra["t_s"])
    d = float(rf["baro.altitude_m"]) - float(ra["baro.altitude_m"])
    want = 50.0 if 10 <= t < 20 else 0.0
    assert abs(d - want) < 1e-9, (t, d)
    assert (rf["gnss.latitude_deg"] == "") == (30 <= t < 35), (t, rf["gnss.latitude_deg"])
    # Reference columns: the clean realisation lies within 6 sigma of the expected value.
    e, s = float(rf["baro.altitude_m.expected"]), float(rf["baro.altitude_m.sigma"])
    assert abs(float(ra["baro.altitude_m"]) - e) < 6 * s, (t, e, s)
PY

# A recorded flight drives the models: simulate output fed back as [truth] source = "csv".
cat > "$work/replay.toml" <<EOF2
[truth]
source = "csv"
file = "a.csv"
[[sensor]]
name = "radalt"
type = "radio_altimeter"
EOF2
"$h" simulate "$work/replay.toml" --duration 50 --rate 2 --out "$work/r.csv" --quiet
python3 - "$work/a.csv" "$work/r.csv" <<'PY' || fail "csv truth replay"
import csv, sys
a = {r["t_s"]: r for r in csv.DictReader(open(sys.argv[1]))}
for r in csv.DictReader(open(sys.argv[2])):
    src = a[r["t_s"]]
    for q in ("latitude_deg", "longitude_deg", "height_m", "heading_deg"):
        assert abs(float(r["truth." + q]) - float(src["truth." + q])) < 1e-9, (r["t_s"], q)
PY

# Configuration errors: file:line, exit 2.
printf '[[sensor]]\nname = "baro"\ntype = "baro_altimeter"\ncolour = 3\n' > "$work/bad.toml"
set +e
msg=$("$h" simulate "$work/bad.toml" --duration 1 --out "$work/x.csv" 2>&1)
rc=$?
set -e
[ $rc -eq 2 ] || fail "unknown key: exit $rc"
case "$msg" in *bad.toml:4:*"unknown key 'colour'"*) ;; *) fail "unknown key message: $msg" ;; esac
printf '[[sensor]]\nname = "x"\ntype = "sextant"\n' > "$work/bad2.toml"
set +e
msg=$("$h" simulate "$work/bad2.toml" --duration 1 --out "$work/x.csv" 2>&1)
rc=$?
set -e
[ $rc -eq 2 ] || fail "unknown type: exit $rc"
case "$msg" in *bad2.toml:3:*"unknown sensor type 'sextant'"*) ;; *) fail "unknown type message: $msg" ;; esac
manual=$("$h" help simulate)
case "$manual" in *baro_altimeter*sigma_h0_m*) ;; *) fail "the manual lists the sensor types and parameters" ;; esac
echo "simulate: all checks passed"
