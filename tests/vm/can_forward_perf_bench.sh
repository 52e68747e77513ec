#!/bin/bash
# A BENCHMARK, not a CTest test (a performance target is not a pass/fail test on a shared TCG VM). Run:
#   HILGATE_BUILD_DIR=$PWD/build HILGATE_SOURCE_DIR=$PWD HILGATE_CAN_FORWARD=$PWD/build/bench/bench_can_forward \
#     tests/vm/run-in-vm.sh --vcan 8 -- bash tests/vm/can_forward_perf_bench.sh
# vm-options: --vcan 8
# Forwarding at 100 % load of a 1 Mbit/s bus (8,000 frames/s) on 4 buses at once, vcanN -> vcanN+4, measured
# side by side in one VM run for the kernel's cangw, hilgate's SocketCanBus forwarder (CANaerospace decode ->
# republish) and a plain python-can forwarding script. Loss and latency come from candump -L's kernel receive
# timestamps on both interfaces. (A SCHED_FIFO forwarder was tried: on vcan it starves ksoftirqd and the
# kernel drops frames at the input backlog, which backlog_drops below shows.) Fails when hilgate's forwarder
# loses a frame; latency is reported, with the target (p99 within 3x cangw) judged in the report, since a VM
# on a shared host is no place for a timing gate.
set -euo pipefail
: "${HILGATE_CAN_FORWARD:?bench_can_forward not built}" "${HILGATE_SOURCE_DIR:?}"
RATE="${HILGATE_PERF_RATE:-8000}"
SECONDS_PER_RUN="${HILGATE_PERF_SECONDS:-3}"
T="$(mktemp -d)"
PY=/usr/bin/python3
ANALYSE="$HILGATE_SOURCE_DIR/tests/vm/can_forward_analyse.py"

$PY "$ANALYSE" generate "$T/load.log" --rate "$RATE" --seconds "$SECONDS_PER_RUN"
echo "load: 4 buses x $RATE frames/s x ${SECONDS_PER_RUN}s = $(wc -l < "$T/load.log") CANaerospace FLOAT frames"

# Frames the kernel dropped between a sender and the sockets (per-CPU input backlog full, net.core.
# netdev_max_backlog): no socket counts these, so each run reports the change of softnet_stat's column 2.
backlog_drops() {
    local n=0 _processed dropped _rest
    while read -r _processed dropped _rest; do n=$((n + 16#$dropped)); done < /proc/net/softnet_stat
    echo "$n"
}

run_one() {  # name, command to start the forwarder (empty for cangw)
    local name="$1"
    shift
    local fwd="" drops0
    drops0=$(backlog_drops)
    if [[ "$name" == cangw ]]; then
        # -e: vcan has no wire, so a frame cangw sends is only seen on vcanN+4 when the gateway echoes it
        # (can_send(skb, loop)); without -e nothing reaches candump and cangw looks like it forwarded 0.
        for i in 0 1 2 3; do cangw -A -s "vcan$i" -d "vcan$((i + 4))" -e; done
    else
        "$@" > "$T/$name.stats" 2> "$T/$name.err" &
        fwd=$!
        for _ in $(seq 300); do grep -qs ready "$T/$name.err" && break; sleep 0.1; done
    fi
    candump -L -d -r 33554432 vcan0 vcan1 vcan2 vcan3 vcan4 vcan5 vcan6 vcan7 > "$T/$name.log" 2> "$T/$name.candump.err" &
    local cd_pid=$!
    sleep 1.5
    canplayer -I "$T/load.log" vcan0=can0 vcan1=can1 vcan2=can2 vcan3=can3
    # candump lags when the VM is short of CPU; killing it early would count frames still in its socket
    # queue as lost. Wait until it has logged every frame twice (in and out) or its log stops growing.
    local want=$((2 * $(wc -l < "$T/load.log"))) n last=-1
    sleep 1
    for _ in $(seq 30); do
        n=$(wc -l < "$T/$name.log")
        [[ "$n" -ge "$want" || "$n" == "$last" ]] && break
        last=$n
        sleep 2
    done
    kill -INT "$cd_pid"; wait "$cd_pid" || true
    if [[ -n "$fwd" ]]; then kill -INT "$fwd"; wait "$fwd" || true; else cangw -F; fi
    $PY "$ANALYSE" analyse "$T/$name.log" --name "$name" --candump-stderr "$T/$name.candump.err" | tee -a "$T/results.txt"
    echo "  kernel backlog drops during the run: $(($(backlog_drops) - drops0))"
    [[ -s "$T/$name.stats" ]] && echo "  forwarder counters: $(cat "$T/$name.stats")"
    return 0
}

run_one cangw
run_one hilgate "$HILGATE_CAN_FORWARD" --forward vcan0:vcan4 --forward vcan1:vcan5 --forward vcan2:vcan6 \
    --forward vcan3:vcan7 --node-id 77
run_one python-can $PY "$HILGATE_SOURCE_DIR/tests/vm/can_python_forwarder.py" vcan0:vcan4 vcan1:vcan5 vcan2:vcan6 vcan3:vcan7
$PY "$ANALYSE" verdict "$T/results.txt"
