#!/bin/bash
# Modbus TCP server throughput on loopback, side by side in one run: libmodbus clients (1 and 4, each reading
# 10 holding registers in a loop) against (a) a pymodbus 3.0 server, (b) a bare libmodbus select() server that
# only answers (the ceiling), (c) hilgate's server serving live values (a schedule rewriting all ten registers
# at 100 Hz). Rounds alternate the servers and the median round is reported, so a machine whose load changes
# during the run penalises all three alike. usage: bench/modbus_throughput.sh [HILGATE] [SECONDS] [ROUNDS]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
hilgate=${1:-$here/../build/hilgate}
seconds=${2:-3}
rounds=${3:-3}
dir=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$dir"' EXIT
gcc -O2 -o "$dir/bare" "$here/modbus_bare_server.c" $(pkg-config --cflags --libs libmodbus)
gcc -O2 -pthread -o "$dir/load" "$here/modbus_load_client.c" $(pkg-config --cflags --libs libmodbus)
{
    for i in $(seq 0 9); do
        printf '[[register]]\nname = "r%d"\ntable = "holding"\naddress = %d\ntype = "u16"\n' "$i" "$i"
        printf 'schedule = {kind = "ramp", from = 0, to = 60000, period_s = %d}\n' $((i + 1))
    done
    printf '[server]\nrate_hz = 100\n'
} >"$dir/live.toml"
port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
wait_port() { for _ in $(seq 100); do /usr/bin/python3 -c "import socket; socket.create_connection(('127.0.0.1',$1),0.2)" 2>/dev/null && return; sleep 0.1; done; }
p_py=$(port); p_bare=$(port); p_hg=$(port)
/usr/bin/python3 "$here/../tests/integration/modbus_pymodbus_device.py" "$p_py" --bench 2>/dev/null & pids+=($!)
"$dir/bare" "$p_bare" & pids+=($!)
"$hilgate" emulate modbus "$dir/live.toml" --tcp "127.0.0.1:$p_hg" 2>"$dir/hg.log" & pids+=($!)
wait_port "$p_py"; wait_port "$p_bare"; wait_port "$p_hg"
echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "libmodbus $(pkg-config --modversion libmodbus), pymodbus $(/usr/bin/python3 -c 'import pymodbus; print(pymodbus.__version__)'), ${seconds} s per run, median of $rounds rounds"
median() { tr ' ' '\n' | sort -n | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}'; }
printf '%-28s %8s %12s %8s\n' server clients reads/s errors
for clients in 1 4; do
    declare -A rate=()
    declare -A runs=() errs=()
    for _ in $(seq "$rounds"); do
        for name in pymodbus bare hilgate; do
            case $name in pymodbus) p=$p_py ;; bare) p=$p_bare ;; hilgate) p=$p_hg ;; esac
            read -r n reads errors per_s < <("$dir/load" "$p" "$clients" "$seconds")
            runs[$name]="${runs[$name]:-} $per_s"
            errs[$name]=$(( ${errs[$name]:-0} + errors ))
        done
    done
    for name in pymodbus bare hilgate; do
        rate[$name]=$(median <<<"${runs[$name]# }")
        printf '%-28s %8s %12s %8s   (rounds:%s)\n' "$name" "$clients" "${rate[$name]}" "${errs[$name]}" "${runs[$name]}"
    done
    awk -v h="${rate[hilgate]}" -v b="${rate[bare]}" -v y="${rate[pymodbus]}" -v c="$clients" \
        'BEGIN { printf "  %d client(s): hilgate = %.0f %% of bare libmodbus, %.2fx pymodbus\n", c, 100*h/b, h/y }'
done
