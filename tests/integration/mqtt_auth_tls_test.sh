#!/usr/bin/env bash
# MQTT credentials and TLS against a real mosquitto 2.0 broker on loopback (random ports), certificates made
# here with openssl: a listener with allow_anonymous false and a mosquitto_passwd file, a TLS listener (CA-signed
# server certificate for 127.0.0.1 / localhost) with the same password file, and a TLS listener that requires a
# client certificate. Benches with the right credentials publish (checked with mosquitto_sub using the same
# credentials); a wrong password or a broker certificate from another CA is said in one line on stderr, the
# bench runs on and retries, and connects once the broker is fixed; a TLS file that does not exist is a
# configuration error (file:line, exit 2). A broker restart is survived over TLS.
set -euo pipefail
h=${HILGATE:?}
for tool in mosquitto mosquitto_sub mosquitto_pub mosquitto_passwd openssl python3; do
    command -v $tool >/dev/null || { echo "FAIL: $tool missing (apt-get install mosquitto mosquitto-clients openssl)" >&2; exit 1; }
done
dir=$(mktemp -d "${HILGATE_BUILD_DIR:-/tmp}/mqtt-tls-test.XXXXXX")
# Started as root, mosquitto drops to the user 'mosquitto': it must be able to read the test's files.
chmod 755 "$dir"
pids=()
# KEEP=1 leaves the directory (certificates, broker log, bench outputs) for a look after a failure.
trap 'for p in "${pids[@]}" ${broker:-}; do kill -9 $p 2>/dev/null || true; done; [ -n "${KEEP:-}" ] || rm -rf "$dir"' EXIT
fail() { for f in "$dir"/*.out "$dir"/broker.log; do echo "== $f"; tail -15 "$f"; done 2>/dev/null; echo "FAIL: $*" >&2; exit 1; }
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# A CA, a server certificate for 127.0.0.1 and localhost, a client certificate, and a second CA nobody trusts.
(
    cd "$dir"
    key="-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes"
    openssl req -x509 $key -days 2 -subj "/CN=hilgate test CA" -keyout ca.key -out ca.crt
    openssl req $key -subj "/CN=localhost" -keyout server.key -out server.csr
    printf 'subjectAltName=DNS:localhost,IP:127.0.0.1\n' >server.ext
    openssl x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 -extfile server.ext -out server.crt
    openssl req $key -subj "/CN=bench-cert" -keyout client.key -out client.csr
    openssl x509 -req -in client.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 -out client.crt
    openssl req -x509 $key -days 2 -subj "/CN=another CA" -keyout rogue.key -out rogue.crt
    chmod 644 ./*.key
) >"$dir/openssl.out" 2>&1 || fail "openssl: $(cat "$dir/openssl.out")"
mosquitto_passwd -b -c "$dir/passwd" bench-user 'correct horse' >/dev/null
mosquitto_passwd -b "$dir/passwd" bench-late 'the right one' >/dev/null
chmod 644 "$dir/passwd"

plain=$(free_port) tls=$(free_port) cert=$(free_port)
cat >"$dir/mosquitto.conf" <<EOF
per_listener_settings true
persistence false
listener $plain 127.0.0.1
allow_anonymous false
password_file $dir/passwd
listener $tls 127.0.0.1
allow_anonymous false
password_file $dir/passwd
cafile $dir/ca.crt
certfile $dir/server.crt
keyfile $dir/server.key
listener $cert 127.0.0.1
allow_anonymous true
require_certificate true
cafile $dir/ca.crt
certfile $dir/server.crt
keyfile $dir/server.key
EOF
mosquitto -c "$dir/mosquitto.conf" >"$dir/broker.log" 2>&1 &
broker=$!
user=(-u bench-user -P 'correct horse')
for _ in $(seq 50); do mosquitto_pub -p "$plain" "${user[@]}" -t probe -m x 2>/dev/null && break; sleep 0.1; done
mosquitto_pub -p "$plain" "${user[@]}" -t probe -m x || fail "broker did not start"
mosquitto_pub -p "$plain" -t probe -m x 2>/dev/null && fail "the broker lets anonymous clients in"

# A one-parameter emulated bench with an [mqtt] section ($2: its extra lines).
bench() {
    local name=$1
    mkdir -p "$dir/$name"
    cat >"$dir/$name.toml" <<EOF
[bench]
name = "$name"
control_socket = "$dir/$name/control.sock"

[[bus]]
name = "adc-429"
kind = "a429"
pty = "$dir/$name/a429-adc"
framing = "cobs"
emulate = true

[[sensor]]
name = "adc"
type = "air_data"
seed = 11

[[parameter]]
name = "pressure_altitude"
model = "adc.pressure_altitude_m"
source = { bus = "adc-429", label = "203", equipment = "adc" }

[mqtt]
host = "127.0.0.1"
heartbeat_s = 0.5
keepalive_s = 5
rate_hz = 5
$2
EOF
}
start() {
    "$h" run "$dir/$1.toml" --duration 120 --no-status --no-record >"$dir/$1.out" 2>&1 &
    pids+=($!)
    eval "pid_${1//-/_}=$!"
}
running() { kill -0 "$1" 2>/dev/null && "$h" ctl "$dir/$2/control.sock" status >/dev/null; }
# $1: a pattern; waits up to 10 s for it in bench $2's output.
wait_line() { for _ in $(seq 100); do grep -q "$1" "$dir/$2.out" && return; sleep 0.1; done; fail "$2 never said '$1'"; }

bench bench-user "port = $plain
username = \"bench-user\"
password = \"correct horse\""
bench bench-late "port = $plain
username = \"bench-late\"
password = \"a typo\""
bench bench-env "port = $tls
username = \"bench-user\"
password_env = \"HILGATE_TEST_MQTT_PASSWORD\"
tls_ca_file = \"$dir/ca.crt\""
bench bench-cert "port = $cert
tls_ca_file = \"$dir/ca.crt\"
tls_cert_file = \"$dir/client.crt\"
tls_key_file = \"$dir/client.key\""
bench bench-rogue "port = $tls
username = \"bench-user\"
password = \"correct horse\"
tls_ca_file = \"$dir/rogue.crt\""
export HILGATE_TEST_MQTT_PASSWORD='correct horse'
for b in bench-user bench-late bench-env bench-cert bench-rogue; do start $b; done
unset HILGATE_TEST_MQTT_PASSWORD

# The right credentials, in the file or from the environment, over plain TCP, TLS and TLS with a client
# certificate: each bench publishes its values and an online heartbeat, read back with the same credentials.
status_online() { grep -q '^hilgate/'"$1"'/status {"state":"online"' "$dir/$1.sub" || fail "$1 is not online over MQTT"; }
mosquitto_sub -p "$plain" "${user[@]}" -t 'hilgate/bench-user/#' -v -W 3 >"$dir/bench-user.sub" 2>/dev/null || true
mosquitto_sub -h 127.0.0.1 -p "$tls" --cafile "$dir/ca.crt" "${user[@]}" -t 'hilgate/bench-env/#' -v -W 3 \
    >"$dir/bench-env.sub" 2>/dev/null || true
mosquitto_sub -h 127.0.0.1 -p "$cert" --cafile "$dir/ca.crt" --cert "$dir/client.crt" --key "$dir/client.key" \
    -t 'hilgate/bench-cert/#' -v -W 3 >"$dir/bench-cert.sub" 2>/dev/null || true
for b in bench-user bench-env bench-cert; do
    status_online $b
    grep -q "^hilgate/$b/pressure_altitude {\"value\":" "$dir/$b.sub" || fail "$b publishes no values"
    wait_line "mqtt: connected to 127.0.0.1:" $b
done
grep -q "mqtts://127.0.0.1:$tls" "$dir/bench-env.out" || fail "bench-env does not say it uses TLS"

# A wrong password: refused by the broker, said once with what to check, the bench runs on and retries.
wait_line "mqtt: .*refused.*not authorised" bench-late
grep "mqtt: .*refused" "$dir/bench-late.out" | grep -q "username" || fail "the refusal does not point at the credentials"
grep -q "correct horse\|a typo" "$dir/bench-late.out" && fail "a password is printed"
# A broker certificate signed by a CA the bench does not trust: a TLS error naming the check that failed.
wait_line "mqtt: .*certificate verify failed" bench-rogue
grep "mqtt: .*certificate verify failed" "$dir/bench-rogue.out" | grep -q "tls_ca_file" || fail "the TLS error does not point at tls_ca_file"
mosquitto_sub -p "$plain" "${user[@]}" -t 'hilgate/bench-late/#' -t 'hilgate/bench-rogue/#' -v -W 2 >"$dir/none.sub" 2>/dev/null || true
[ -s "$dir/none.sub" ] && fail "a refused bench published: $(head -3 "$dir/none.sub")"
sleep 3  # a few retries later
running "$pid_bench_late" bench-late || fail "bench-late stopped after the refusal"
running "$pid_bench_rogue" bench-rogue || fail "bench-rogue stopped after the TLS error"
[ "$(grep -c "mqtt: .*refused" "$dir/bench-late.out")" = 1 ] || fail "the refusal is repeated on every retry"
[ "$(grep -c "mqtt: .*certificate verify failed" "$dir/bench-rogue.out")" = 1 ] || fail "the TLS error is repeated"

# The lab fixes the broker's password file (the password the bench has) and reloads it: the bench gets in.
mosquitto_passwd -b "$dir/passwd" bench-late 'a typo' >/dev/null
kill -HUP $broker
wait_line "mqtt: connected to 127.0.0.1:$plain" bench-late
mosquitto_sub -p "$plain" "${user[@]}" -t hilgate/bench-late/status -C 1 -W 10 | grep -q '"state":"online"' ||
    fail "bench-late does not publish once its password is accepted"

# The broker restarts (new certificates, say): the TLS benches say the connection was lost, once, and
# reconnect over TLS (no persistence: the broker forgot the retained status, so "online" is new).
kill $broker
wait $broker 2>/dev/null || true
sleep 1
mosquitto -c "$dir/mosquitto.conf" >>"$dir/broker.log" 2>&1 &
broker=$!
for b in bench-env bench-cert; do wait_line "mqtt: connection to 127.0.0.1:.* lost" $b; done
mosquitto_sub -h 127.0.0.1 -p "$tls" --cafile "$dir/ca.crt" "${user[@]}" -t hilgate/bench-env/status -C 1 -W 10 |
    grep -q '"state":"online"' || fail "bench-env did not reconnect over TLS"
mosquitto_sub -h 127.0.0.1 -p "$cert" --cafile "$dir/ca.crt" --cert "$dir/client.crt" --key "$dir/client.key" \
    -t hilgate/bench-cert/status -C 1 -W 10 | grep -q '"state":"online"' || fail "bench-cert did not reconnect"
[ "$(grep -c "mqtt: connected to" "$dir/bench-env.out")" = 2 ] || fail "bench-env: not one 'connected' per connection"

# A TLS file that does not exist: a configuration error at the [mqtt] section, before anything runs.
bench bench-missing "port = $tls
tls_ca_file = \"$dir/no-such-ca.crt\""
set +e
"$h" run "$dir/bench-missing.toml" --duration 5 --no-status --no-record >"$dir/bench-missing.out" 2>&1
rc=$?
set -e
[ $rc = 2 ] || fail "a missing tls_ca_file exited $rc, expected 2"
grep -q "^$dir/bench-missing.toml:[0-9]*: .*tls_ca_file.*no-such-ca.crt" "$dir/bench-missing.out" || fail "no file:line error for the missing CA file"
set +e
"$h" check "$dir/bench-missing.toml" >"$dir/check-missing.out" 2>&1
rc=$?
set -e
[ $rc = 2 ] && grep -q "tls_ca_file.*no such file" "$dir/check-missing.out" || fail "check did not find the missing CA file ($rc)"

# SIGTERM: each bench ends its run cleanly and says goodbye on its TLS connection (retained "offline").
for p in "${pids[@]}"; do kill -TERM "$p"; done
for p in "${pids[@]}"; do wait "$p" || fail "a bench exited $? on SIGTERM"; done
pids=()
mosquitto_sub -h 127.0.0.1 -p "$tls" --cafile "$dir/ca.crt" "${user[@]}" -t hilgate/bench-env/status -C 1 -W 3 |
    grep -q '"state":"offline"' || fail "bench-env did not say offline at the end"
echo "mqtt auth/tls test passed"
