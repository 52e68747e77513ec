#!/usr/bin/env bash
# The bridge latency / CPU / loss figures as quoted in the README, in about three minutes. hilgate runs
# under the full-bench load: 8 ARINC-429 channels at the high-speed rate (measured: word in -> republished word
# out over ptys), with 2 CAN buses at 8,000 frames/s each (emulated sensors on the in-process loopback,
# republished onto 2 readback buses) and 4 Modbus TCP devices (`hilgate emulate modbus` peers) polled at 100 Hz
# beside them. Then: 3 runs recording to SQLite and 3 not, interleaved (issue 8: recording raises p99 by <= 10 %);
# 3 runs with hilgate and the harness at SCHED_FIFO 50 (as chrt -f 50), not recording, to show what part of p99
# is scheduling; 3 runs of a bare byte forwarder instead of hilgate (what the ptys and the machine cost alone),
# at normal scheduling and at SCHED_FIFO 50.
# hilgate is stopped with SIGINT each time; its exit code and summary are checked.
# Usage: bench/bridge_latency.sh [BUILD_DIR] [extra harness options, e.g. --seconds 20 or --no-load]
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build}
shift || true
harness=$build/bench/bench_bridge_latency
[ -x "$harness" ] || { echo "no $harness: configure with -DHILGATE_BENCH=ON and build bench_bridge_latency" >&2; exit 2; }
common=(--harness --schedule "$src/bench/bridge_latency_schedule.toml" --runs 3)
echo "machine: $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), $(uptime)"
status=0
"$harness" "${common[@]}" --hilgate "$build/hilgate" "$@" || status=$?
echo
"$harness" "${common[@]}" --hilgate "$build/hilgate" --fifo 50 --record off "$@" | grep -v '^targets' || true
for fifo in 0 50; do
    echo
    "$harness" "${common[@]}" --baseline --warmup 1 --fifo $fifo "$@" | grep -v '^targets' || true
done
echo "done: $(uptime)"
exit $status
