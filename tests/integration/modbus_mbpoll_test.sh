#!/bin/bash
# mbpoll (an independent libmodbus master) reads hilgate's Modbus TCP server and RTU slave (over a socat pty
# pair): 123456.0 in all four word orders, integers, coils; then the injected faults (exception code, bad CRC).
set -euo pipefail
: "${HILGATE:?}"
command -v mbpoll >/dev/null || { echo "FAIL: mbpoll not installed (tools/dev doctor)" >&2; exit 1; }
command -v socat >/dev/null || { echo "FAIL: socat not installed (tools/dev doctor)" >&2; exit 1; }
dir=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$dir"' EXIT
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
fail() { echo "FAIL: $*"; exit 1; }

# 123456.0f = 0x47F12000: ABCD 47F1 2000, CDAB 2000 47F1, BADC F147 0020, DCBA 0020 F147.
cat >"$dir/dev.toml" <<'CFG'
[[register]]
name = "abcd"
table = "holding"
address = 0
type = "f32"
order = "ABCD"
schedule = 123456.0
[[register]]
name = "cdab"
table = "holding"
address = 2
type = "f32"
order = "CDAB"
schedule = 123456.0
[[register]]
name = "badc"
table = "holding"
address = 4
type = "f32"
order = "BADC"
schedule = 123456.0
[[register]]
name = "dcba"
table = "holding"
address = 6
type = "f32"
order = "DCBA"
schedule = 123456.0
[[register]]
name = "temperature_cdegc"
table = "holding"
address = 8
type = "i16"
scale = 0.01
schedule = -12.34
[[register]]
name = "counter"
table = "holding"
address = 9
type = "u32"
schedule = 305419896
[[register]]
name = "ready"
table = "coil"
address = 0
schedule = 1
[[register]]
name = "fault"
table = "coil"
address = 1
schedule = 0
[[register]]
name = "powered"
table = "coil"
address = 2
schedule = 1
[[register]]
name = "airspeed_kt"
table = "input"
address = 0
type = "f32"
schedule = 250.5
CFG

# mbpoll prints "[ref]: <tab>value"; refs are 1-based (-r 1 = address 0).
value_of() { grep -E "^\[$1\]:" | head -1 | awk '{print $2}'; }
check_reads() {  # $1 = mbpoll link options
    local m="$1" out
    out=$(mbpoll $m -o 5 -a 1 -r 1 -c 1 -t 4:float -B -1 -q) || fail "ABCD read: $out"
    [[ $(value_of 1 <<<"$out") == 123456 ]] || fail "ABCD float via -B: $out"
    out=$(mbpoll $m -o 5 -a 1 -r 3 -c 1 -t 4:float -1 -q) || fail "CDAB read: $out"
    [[ $(value_of 3 <<<"$out") == 123456 ]] || fail "CDAB float (mbpoll's default word order): $out"
    out=$(mbpoll $m -o 5 -a 1 -r 1 -c 8 -t 4:hex -1 -q) || fail "hex read: $out"
    local regs
    regs=$(grep -oE '0x[0-9A-F]{4}' <<<"$out" | tr '\n' ' ')
    [[ $regs == "0x47F1 0x2000 0x2000 0x47F1 0xF147 0x0020 0x0020 0xF147 " ]] || fail "raw word orders: $regs"
    out=$(mbpoll $m -o 5 -a 1 -r 9 -c 1 -t 4 -1 -q) || fail "i16 read: $out"
    grep -qE '^\[9\]:\s+64302 \(-1234\)' <<<"$out" || fail "i16 -12.34 / 0.01 = -1234 = 0xFB2E: $out"
    out=$(mbpoll $m -o 5 -a 1 -r 10 -c 1 -t 4:int -B -1 -q) || fail "u32 read: $out"
    [[ $(value_of 10 <<<"$out") == 305419896 ]] || fail "u32 ABCD: $out"
    out=$(mbpoll $m -o 5 -a 1 -r 1 -c 3 -t 0 -1 -q) || fail "coil read: $out"
    [[ "$(value_of 1 <<<"$out") $(value_of 2 <<<"$out") $(value_of 3 <<<"$out")" == "1 0 1" ]] || fail "coils: $out"
    out=$(mbpoll $m -o 5 -a 1 -r 1 -c 1 -t 3:float -B -1 -q) || fail "input register read: $out"
    [[ $(value_of 1 <<<"$out") == 250.5 ]] || fail "input f32: $out"
    if out=$(mbpoll $m -o 5 -a 1 -r 200 -c 1 -t 4 -1 -q 2>&1); then fail "read outside the map succeeded: $out"; fi
    grep -qi "illegal data address" <<<"$out" || fail "want exception 2 outside the map: $out"
    out=$(mbpoll $m -a 1 -r 11 -t 4 -1 -q 4321 2>&1) || fail "write FC6: $out"
}

"$HILGATE" emulate modbus "$dir/dev.toml" --tcp "127.0.0.1:$port" 2>"$dir/tcp.log" & pids+=($!)
for _ in $(seq 50); do grep -q "tcp server on" "$dir/tcp.log" && break; sleep 0.1; done
check_reads "-m tcp -p $port 127.0.0.1"
echo "tcp: ok"

socat pty,raw,echo=0,link="$dir/bus0" pty,raw,echo=0,link="$dir/bus1" 2>"$dir/socat.log" & pids+=($!)
for _ in $(seq 50); do [[ -e $dir/bus1 ]] && break; sleep 0.1; done
"$HILGATE" emulate modbus "$dir/dev.toml" --rtu "$dir/bus0" --baud 38400 --parity N --slave 1 2>"$dir/rtu.log" &
pids+=($!)
for _ in $(seq 50); do grep -q "rtu slave" "$dir/rtu.log" && break; sleep 0.1; done
check_reads "-m rtu -b 38400 -P none -o 1 $dir/bus1"
echo "rtu: ok"
head -c 700 /dev/urandom >"$dir/bus1"  # garbage on the line; the slave must resynchronise
sleep 0.5
out=$(mbpoll -m rtu -b 38400 -P none -o 1 -a 1 -r 1 -c 1 -t 4:float -B -1 -q "$dir/bus1") || fail "after garbage: $out"
[[ $(value_of 1 <<<"$out") == 123456 ]] || fail "after garbage: $out"
echo "rtu after garbage: ok"

kill "${pids[-1]}"; wait "${pids[-1]}" 2>/dev/null || true
"$HILGATE" emulate modbus "$dir/dev.toml" --rtu "$dir/bus0" --baud 38400 --parity N --bad-crc 2>"$dir/crc.log" &
pids+=($!)
for _ in $(seq 50); do grep -q "rtu slave" "$dir/crc.log" && break; sleep 0.1; done
if out=$(mbpoll -m rtu -b 38400 -P none -o 0.5 -a 1 -r 1 -c 1 -t 4 -1 -q "$dir/bus1" 2>&1); then
    fail "a corrupted CRC was accepted: $out"
fi
grep -qi "crc" <<<"$out" || fail "want a CRC error from mbpoll: $out"
echo "rtu bad crc: ok"

# The first TCP server still holds the port: this one must fail to bind and exit (timeout: it bound it).
busy_rc=0
timeout 60 "$HILGATE" emulate modbus "$dir/dev.toml" --tcp "127.0.0.1:$((port))" --exception 4 2>"$dir/exc.log" ||
    busy_rc=$?
[ "$busy_rc" != 0 ] && [ "$busy_rc" != 124 ] || fail "second server bound a busy port (exit $busy_rc)"
kill "${pids[0]}"; wait "${pids[0]}" 2>/dev/null || true
"$HILGATE" emulate modbus "$dir/dev.toml" --tcp "127.0.0.1:$port" --exception 4 2>"$dir/exc.log" & pids+=($!)
for _ in $(seq 50); do grep -q "tcp server on" "$dir/exc.log" && break; sleep 0.1; done
if out=$(mbpoll -m tcp -p "$port" -a 1 -r 1 -c 1 -t 4 -1 -q 127.0.0.1 2>&1); then fail "exception fault ignored: $out"; fi
grep -qi "failure" <<<"$out" || fail "want exception 4 (slave device failure): $out"
echo "tcp exception fault: ok"
