#!/usr/bin/env bash
# `hilgate gnss solve`: the DESIGN.md contract against an epoch built by hand from known geometry.
set -euo pipefail
h=${HILGATE:?}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Receiver at 50.4N 30.45E 300 m with clock bias 12345.678 m and drift 3.5 m/s, moving; 8 satellites.
python3 - "$work" <<'PY'
import json, math, sys
a, f = 6378137.0, 1 / 298.257223563
e2 = f * (2 - f)
def ecef(lat, lon, h):
    lat, lon = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
    return [(n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon), (n * (1 - e2) + h) * math.sin(lat)]
rx = ecef(50.4, 30.45, 300.0)
vr = [12.0, -80.0, 40.0]
bias, drift = 12345.678, 3.5
sats = []
for i, (az, el) in enumerate([(0, 70), (60, 30), (120, 45), (180, 20), (240, 55), (300, 25), (30, 15), (200, 80)]):
    # a satellite 20,200 km along the direction (az, el) in the local frame
    lat, lon = math.radians(50.4), math.radians(30.45)
    n, e, u = math.cos(math.radians(el)) * math.cos(math.radians(az)), math.cos(math.radians(el)) * math.sin(math.radians(az)), math.sin(math.radians(el))
    d = [-math.sin(lat) * math.cos(lon) * n - math.sin(lon) * e + math.cos(lat) * math.cos(lon) * u,
         -math.sin(lat) * math.sin(lon) * n + math.cos(lon) * e + math.cos(lat) * math.sin(lon) * u,
         math.cos(lat) * n + math.sin(lat) * u]
    pos = [rx[k] + 2.02e7 * d[k] for k in range(3)]
    vel = [1000.0 * math.cos(i), 2000.0 * math.sin(i), 500.0]
    rng = math.dist(pos, rx)
    rate = sum((pos[k] - rx[k]) * (vel[k] - vr[k]) for k in range(3)) / rng + drift
    sats.append({"id": "G%02d" % (i + 1), "position_m": pos, "velocity_mps": vel, "pseudorange_m": rng + bias, "pseudorange_rate_mps": rate})
json.dump({"satellites": sats}, open(sys.argv[1] + "/epoch.json", "w"))
json.dump({"satellites": [{k: v for k, v in s.items() if k not in ("velocity_mps", "pseudorange_rate_mps")} for s in sats]}, open(sys.argv[1] + "/norate.json", "w"))
json.dump({"satellites": sats[:3]}, open(sys.argv[1] + "/three.json", "w"))
same = [dict(sats[0]) for _ in range(5)]
json.dump({"satellites": same}, open(sys.argv[1] + "/singular.json", "w"))
mixed = [dict(s) for s in sats]
del mixed[2]["pseudorange_rate_mps"]
json.dump({"satellites": mixed}, open(sys.argv[1] + "/mixed.json", "w"))
json.dump({"truth": {"position_m": rx, "velocity_mps": vr, "bias": bias, "drift": drift}}, open(sys.argv[1] + "/truth.json", "w"))
PY

"$h" gnss solve "$work/epoch.json" > "$work/out.json" || fail "solve"
python3 - "$work/out.json" "$work/truth.json" <<'PY' || fail "solution"
import json, math, sys
out = json.load(open(sys.argv[1]))
t = json.load(open(sys.argv[2]))["truth"]
assert math.dist(out["position_m"], t["position_m"]) < 1e-3, out["position_m"]
assert abs(out["clock_bias_m"] - t["bias"]) < 1e-3, out["clock_bias_m"]
assert math.dist(out["velocity_mps"], t["velocity_mps"]) < 1e-6, out["velocity_mps"]
assert abs(out["clock_drift_mps"] - t["drift"]) < 1e-6
assert abs(out["lat_deg"] - 50.4) < 1e-9 and abs(out["lon_deg"] - 30.45) < 1e-9 and abs(out["height_m"] - 300) < 1e-3
assert len(out["residuals_m"]) == 8 and max(abs(r) for r in out["residuals_m"]) < 1e-3
assert out["gdop"] > out["pdop"] > 0 and out["iterations"] >= 2
for k in ("position_m", "lat_deg", "lon_deg", "height_m", "clock_bias_m", "gdop", "pdop", "residuals_m", "iterations"):
    assert k in out, k
PY

# Without rates: no velocity keys. From stdin too.
out=$("$h" gnss solve - < "$work/norate.json")
case "$out" in *velocity_mps*) fail "velocity without rates: $out" ;; *'"clock_bias_m"'*) ;; *) fail "norate: $out" ;; esac

# Fewer than 4, singular geometry, rates for some satellites only, not JSON: exit 2 with a message.
for bad in three singular mixed; do
    set +e
    msg=$("$h" gnss solve "$work/$bad.json" 2>&1)
    rc=$?
    set -e
    [ $rc -eq 2 ] || fail "$bad: exit $rc ($msg)"
    [ -n "$msg" ] || fail "$bad: no message"
done
echo "not json" > "$work/junk.json"
set +e
"$h" gnss solve "$work/junk.json" 2>/dev/null
rc=$?
set -e
[ $rc -eq 2 ] || fail "junk: exit $rc"
echo "gnss solve: all checks passed"
