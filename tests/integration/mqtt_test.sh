#!/usr/bin/env bash
# Two benches publish to one real mosquitto broker on loopback (random port): both publish values, health and
# a heartbeat; a command on one bench's topic reaches that bench only; the broker is killed and restarted
# mid-run and publishing resumes (the runs go on); a bench killed with SIGKILL is declared offline by its last
# will. Checked with mosquitto_sub, and through each bench's own control socket.
set -euo pipefail
h=${HILGATE:?}
src=${HILGATE_SOURCE_DIR:?}
for tool in mosquitto mosquitto_sub mosquitto_pub; do
    command -v $tool >/dev/null || { echo "FAIL: $tool missing (apt-get install mosquitto mosquitto-clients)" >&2; exit 1; }
done
dir=$(mktemp -d "${HILGATE_BUILD_DIR:-/tmp}/mqtt-test.XXXXXX")
pids=()
trap 'for p in "${pids[@]}" ${broker:-}; do kill -9 $p 2>/dev/null || true; done; rm -rf "$dir"' EXIT
fail() { for f in "$dir"/*.out "$dir"/broker.log; do echo "== $f"; tail -20 "$f"; done 2>/dev/null; echo "FAIL: $*" >&2; exit 1; }

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
port=$(free_port)
printf 'listener %s 127.0.0.1\nallow_anonymous true\npersistence false\n' "$port" >"$dir/mosquitto.conf"
start_broker() {
    mosquitto -c "$dir/mosquitto.conf" >>"$dir/broker.log" 2>&1 &
    broker=$!
    for _ in $(seq 50); do mosquitto_pub -p "$port" -t probe -m x 2>/dev/null && return; sleep 0.1; done
    fail "broker did not start"
}
sub() { mosquitto_sub -h 127.0.0.1 -p "$port" "$@"; }
start_broker

# The demo bench, twice: own ptys, control socket, ports, CAN interfaces (none such: the in-process loopback)
# and bench name, no scripted campaign, an [mqtt] section.
for b in a b; do
    mkdir -p "$dir/$b"
    sed -e "s|/tmp/hilgate-demo|$dir/$b|g" -e 's/port = 15020/port = 0/' -e "s/^name = \"demo\"/name = \"bench-$b\"/" \
        -e "s/15021/$(free_port)/g" -e "s/\"vcan\([01]\)\"/\"hgt$b\1\"/" \
        "$src/examples/demo.toml" |
        awk '/^\[\[fault\]\]/ { skip = 1 } /^\[\[(bus|sensor|parameter)\]\]/ { skip = 0 } !skip' >"$dir/$b.toml"
    printf '\n[mqtt]\nhost = "127.0.0.1"\nport = %s\nheartbeat_s = 0.5\nkeepalive_s = 5\nrate_hz = 5\n' "$port" >>"$dir/$b.toml"
    "$h" run "$dir/$b.toml" --duration 420 --no-status --record "$dir/$b.db" >"$dir/$b.out" 2>&1 &
    pids+=($!)
done
for b in a b; do
    for _ in $(seq 100); do [ -S "$dir/$b/control.sock" ] && break; sleep 0.1; done
    [ -S "$dir/$b/control.sock" ] || fail "bench $b did not start"
done
grep -q "mqtt: mqtt://127.0.0.1:$port, topics hilgate/bench-a/<parameter>" "$dir/a.out" || fail "no mqtt line"

# Both publish values (JSON with unit and health) and an online heartbeat.
sub -t 'hilgate/#' -v -W 3 >"$dir/all.txt" 2>/dev/null || true
for b in a b; do
    grep -q "^hilgate/bench-$b/pressure_altitude {\"value\":" "$dir/all.txt" || fail "bench-$b publishes no values"
    grep -q "^hilgate/bench-$b/status {\"state\":\"online\"" "$dir/all.txt" || fail "bench-$b has no heartbeat"
done
python3 - "$dir/all.txt" <<'PY' || fail "payloads"
import json, sys, collections
n = collections.Counter()
for line in open(sys.argv[1]):
    topic, _, payload = line.partition(" ")
    parts = topic.split("/")
    if len(parts) == 3 and parts[2] == "pressure_altitude":
        d = json.loads(payload)
        assert d["unit"] == "m" and d["health"] in ("OK", "SUSPECT", "FAILED") and d["status"], d
        n[parts[1]] += 1
# rate_hz = 5 for a 3 s window: at most 15 (+1 for a window edge, +health changes), and more than a few.
for b in ("bench-a", "bench-b"):
    assert 5 <= n[b] <= 20, n
PY
# Retained health: a new subscriber gets it at once.
sub -t hilgate/bench-b/true_airspeed/health -C 1 -W 3 | grep -q '"health":"OK"' || fail "no retained health"

# A command for bench-a: a bias on true airspeed. The reply comes on bench-a's reply topic, bench-b hears nothing.
sub -t 'hilgate/+/reply' -v -W 4 >"$dir/replies.txt" 2>/dev/null &
subpid=$!
sleep 0.5
mosquitto_pub -p "$port" -t hilgate/bench-a/cmd/inject -m "target=adc.tas_mps type=bias value=25 for_s=600"
wait $subpid || true
grep -q '^hilgate/bench-a/reply {"ok":true,"injected":1' "$dir/replies.txt" || fail "no reply from bench-a: $(cat "$dir/replies.txt")"
grep -q '^hilgate/bench-b/' "$dir/replies.txt" && fail "bench-b answered bench-a's command"
sleep 2
ctl_health() {
    "$h" ctl "$dir/$1/control.sock" status |
        python3 -c 'import json, sys; print(next(p["health"] for p in json.load(sys.stdin)["parameters"] if p["name"] == "true_airspeed"))'
}
case $(ctl_health a) in SUSPECT | FAILED) ;; *) fail "bench-a did not get the fault" ;; esac
[ "$(ctl_health b)" = OK ] || fail "bench-b got bench-a's fault"
sub -t hilgate/bench-a/true_airspeed/health -C 1 -W 3 | grep -q '"health":"FAILED"' || fail "bench-a's retained health"
# A bad command is refused with the control socket's message.
sub -t hilgate/bench-a/reply -C 1 -W 4 >"$dir/bad.txt" 2>/dev/null &
subpid=$!
sleep 0.5
mosquitto_pub -p "$port" -t hilgate/bench-a/cmd/inject -m "target=adc.tas_mps type=blas"
wait $subpid || true
grep -q "unknown fault type 'blas'" "$dir/bad.txt" || fail "bad command not refused: $(cat "$dir/bad.txt")"

# The broker goes away and comes back (no persistence: it forgets every retained message).
kill $broker
wait $broker 2>/dev/null || true
sleep 2
start_broker
for b in a b; do
    sub -t "hilgate/bench-$b/pressure_altitude" -C 1 -W 10 >/dev/null || fail "bench-$b did not resume publishing"
    sub -t "hilgate/bench-$b/status" -C 1 -W 3 | grep -q '"state":"online"' || fail "bench-$b status not republished"
done
sub -t hilgate/bench-a/true_airspeed/health -C 1 -W 3 | grep -q '"health":"FAILED"' || fail "health not republished"

# SIGKILL: no goodbye, the broker publishes bench-b's last will after 1.5 x keepalive.
kill -9 "${pids[1]}"
will=
for _ in $(seq 15); do
    sleep 1
    will=$(sub -t hilgate/bench-b/status -C 1 -W 2 2>/dev/null || true)
    case $will in *'"state":"offline"'*) break ;; esac
done
case $will in *'"state":"offline"'*) ;; *) fail "no last will for bench-b: $will" ;; esac

# bench-a ran through all of it: its summary has the fault injected over MQTT, detected.
wait "${pids[0]}" || fail "bench-a exited $?"
grep -q "DETECTED  bias adc.tas_mps" "$dir/a.out" || fail "the MQTT-injected fault is not in bench-a's summary"
sub -t hilgate/bench-a/status -C 1 -W 3 | grep -q '"state":"offline"' || fail "bench-a did not say offline at the end"
echo "mqtt test passed"
