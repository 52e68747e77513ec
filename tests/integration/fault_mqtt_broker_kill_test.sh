#!/usr/bin/env bash
# The MQTT broker killed with SIGKILL and restarted 20 times under a running bench: every loss is said once
# on stderr, the bench reconnects each time and publishes again (a subscriber gets a fresh value after every
# restart), and the run's MQTT counters say 21 connects, 20 disconnects and nothing dropped.
set -euo pipefail
h=${HILGATE:?}
src=${HILGATE_SOURCE_DIR:?}
cycles=20
for tool in mosquitto mosquitto_sub mosquitto_pub; do
    command -v $tool >/dev/null || { echo "FAIL: $tool missing (tools/dev doctor)" >&2; exit 1; }
done
dir=$(mktemp -d "${HILGATE_BUILD_DIR:-/tmp}/mqtt-kill-test.XXXXXX")
trap 'kill -9 ${pid:-} ${broker:-} 2>/dev/null || true; rm -rf "$dir"' EXIT
fail() { tail -30 "$dir/out" "$dir/broker.log" 2>/dev/null; echo "FAIL: $*" >&2; exit 1; }
# Waits (the bound only ends a hung run) until "$@" succeeds.
until_ok() { for _ in $(seq 600); do "$@" && return 0; sleep 0.1; done; return 1; }

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
port=$(free_port)
printf 'listener %s 127.0.0.1\nallow_anonymous true\npersistence false\n' "$port" >"$dir/mosquitto.conf"
start_broker() {
    mosquitto -c "$dir/mosquitto.conf" >>"$dir/broker.log" 2>&1 &
    broker=$!
    until_ok mosquitto_pub -p "$port" -t probe -m x 2>/dev/null || fail "broker did not start"
}
said() { [ "$(grep -c "$1" "$dir/out" || true)" = "$2" ]; }  # said PATTERN N: N lines match
fresh_value() { mosquitto_sub -h 127.0.0.1 -p "$port" -t hilgate/demo/pressure_altitude -C 1 -W 5 >/dev/null 2>&1; }

start_broker
sed -e "s|/tmp/hilgate-demo|$dir|g" -e 's/port = 15020/port = 0/' -e "s/15021/$(free_port)/g" \
    "$src/examples/demo.toml" |
    awk '/^\[\[fault\]\]/ { skip = 1 } /^\[\[(bus|sensor|parameter)\]\]/ { skip = 0 } !skip' >"$dir/bench.toml"
printf '\n[mqtt]\nhost = "127.0.0.1"\nport = %s\nkeepalive_s = 5\nrate_hz = 5\n' "$port" >>"$dir/bench.toml"
"$h" run "$dir/bench.toml" --duration 3600 --no-status --no-record >"$dir/out" 2>&1 &
pid=$!
until_ok said 'mqtt: connected to' 1 || fail "no first connection"
until_ok fresh_value || fail "nothing published"
for i in $(seq "$cycles"); do
    kill -9 "$broker"
    wait "$broker" 2>/dev/null || true
    until_ok said 'mqtt: connection to .* lost' "$i" || fail "cycle $i: the loss was not reported"
    start_broker
    until_ok said 'mqtt: connected to' $((i + 1)) || fail "cycle $i: no reconnect"
    until_ok fresh_value || fail "cycle $i: publishing did not resume"
    kill -0 "$pid" || fail "cycle $i: the bench exited"
done
kill -INT "$pid"
wait "$pid" || fail "hilgate run exited $?"
pid=
counts=$(grep '^MQTT: ' "$dir/out") || fail "no MQTT counters at the end of the run"
echo "$counts"
case $counts in
    *" 0 dropped,"*"; $((cycles + 1)) connects, $cycles disconnects,"*) ;;
    *) fail "the counters do not match $cycles broker kills: $counts" ;;
esac
echo "mqtt broker killed $cycles times: each loss reported, reconnected and publishing every time"
