#!/bin/sh
# Cell speed and -j scaling of `hilgate campaign`: one in-process cell of the demo's 680-s flight on one
# thread (real-time factor = 680 s / the cell's wall time), then the 45-cell example at -j 1 and -j N.
# Usage: bench/campaign_speed.sh [BUILD_DIR] [N]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
jobs=${2:-$(nproc)}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cat > "$out/one.toml" <<TOML
include = ["$here/../examples/demo.toml"]
[campaign]
seeds = [1]
[[matrix]]
target = "baro.altitude_m"
type = "drift"
magnitudes = [3.0]
start_s = [160]
TOML
"$build/hilgate" campaign "$out/one.toml" --out "$out/one" -j 1 --no-progress > /dev/null || true
python3 -c "import json,sys; c=json.load(open('$out/one/campaign.json'))['cells'][0]; print(f\"one cell: {c['end_s']:.0f} s simulated in {c['wall_s']:.2f} s wall = {c['end_s']/c['wall_s']:.0f}x real time\")"
for j in 1 "$jobs"; do
    start=$(date +%s.%N)
    "$build/hilgate" campaign "$here/../examples/campaign.toml" --out "$out/j$j" -j "$j" --no-progress > /dev/null || true
    end=$(date +%s.%N)
    python3 -c "print(f'example campaign -j $j: {($end - $start):.1f} s wall')"
done
echo "machine: $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg)"
