#!/usr/bin/env bash
# `hilgate ctl` against a running bench: a fault injected at run time is detected and accounted for in the
# summary (not a false alarm), bad requests are refused with the config parser's message, status is JSON.
set -euo pipefail
h=${HILGATE:?}
src=${HILGATE_SOURCE_DIR:?}
dir=$(mktemp -d "${HILGATE_BUILD_DIR:-/tmp}/ctl-test.XXXXXX")
trap 'kill $pid 2>/dev/null || true; rm -rf "$dir"' EXIT
fail() { cat "$dir/out" 2>/dev/null; echo "FAIL: $*" >&2; exit 1; }

# The demo bench on private paths and port, without its scripted campaign (only the injected fault).
device_port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
sed -e "s|/tmp/hilgate-demo|$dir|g" -e 's/port = 15020/port = 0/' -e "s/port = 15021/port = $device_port/" \
    "$src/examples/demo.toml" |
    awk '/^\[\[fault\]\]/ { skip = 1 } /^\[\[(bus|sensor|parameter)\]\]/ { skip = 0 } !skip' >"$dir/bench.toml"
sock=$dir/control.sock
"$h" run "$dir/bench.toml" --duration 120 --no-status --record "$dir/run.db" >"$dir/out" 2>&1 &
pid=$!
for _ in $(seq 100); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || fail "no control socket"
[ "$(stat -c %a "$sock")" = 660 ] || fail "socket mode is not 0660"

reply=$("$h" ctl "$sock" inject target=adc.tas_mps type=bias value=25 for_s=600) || fail "inject refused: $reply"
set +e
bad=$("$h" ctl "$sock" inject target=adc.tas_mps type=blas)
rc=$?
set -e
[ "$rc" = 1 ] || fail "a bad fault type was not refused (rc $rc)"
case "$bad" in *"unknown fault type 'blas'"*) ;; *) fail "bad inject reply: $bad" ;; esac
sleep 3
"$h" ctl "$sock" status | python3 -c '
import json, sys
d = json.load(sys.stdin)
assert d["ok"] and len(d["parameters"]) == 18, d
tas = next(p for p in d["parameters"] if p["name"] == "true_airspeed")
assert tas["health"] in ("SUSPECT", "FAILED"), tas
' || fail "status does not show the injected fault"
"$h" ctl "$sock" list | grep -q '"target":"adc.tas_mps"' || fail "list"
"$h" ctl "$sock" clear | grep -q '"cleared":1' || fail "clear"
wait $pid || fail "run exited $?"
grep -q "DETECTED  bias adc.tas_mps" "$dir/out" || fail "injected fault not in the summary"
grep -q "False alarms (FAILED with no fault): 0" "$dir/out" || fail "false alarms"
[ -s "$dir/run.html" ] && [ -s "$dir/run.json" ] || fail "no report beside the record"
set +e
"$h" ctl "$dir/nothing.sock" status 2>/dev/null
rc=$?
set -e
[ "$rc" = 2 ] || fail "ctl to a missing socket exited $rc"
echo "ctl: inject, status, list, clear behave"
