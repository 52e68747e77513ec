#!/usr/bin/env bash
# The bridge's latency / CPU / loss figures as quoted in the README: 3 runs of hilgate under the full ARINC-429
# load, then 3 runs of the bare byte forwarder on the same machine (what the ptys and the machine's load cost
# without hilgate). Usage: bench/bridge_latency.sh [BUILD_DIR] [extra harness options, e.g. --no-record]
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build}
shift || true
harness=$build/bench/bench_bridge_latency
[ -x "$harness" ] || { echo "no $harness: configure with -DHILGATE_BENCH=ON and build bench_bridge_latency" >&2; exit 2; }
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
status=0
"$harness" --harness --hilgate "$build/hilgate" --schedule "$src/bench/bridge_latency_schedule.toml" --runs 3 "$@" ||
    status=$?
"$harness" --harness --baseline --schedule "$src/bench/bridge_latency_schedule.toml" --runs 3 "$@" | grep -v '^targets' || true
exit $status
