#!/usr/bin/env bash
# `hilgate replay` on a real recorded run: with the recorded configuration it reproduces the run's verdict
# and health sample for sample, writes a new record and report; onto a configuration whose gates are far
# wider than the injected faults over their sigmas, the faults go undetected and the verdict is FAIL (exit 1).
set -euo pipefail
h=${HILGATE:?}
src=${HILGATE_SOURCE_DIR:?}
dir=$(mktemp -d "${HILGATE_BUILD_DIR:-/tmp}/replay-test.XXXXXX")
trap '[ -n "${KEEP:-}" ] || rm -rf "$dir"' EXIT
fail() { cat "$dir"/*.out 2>/dev/null | tail -40; echo "FAIL: $*" >&2; exit 1; }

device_port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
sed -e "s|/tmp/hilgate-demo|$dir|g" -e 's/port = 15020/port = 0/' -e "s/15021/$device_port/g" "$src/examples/demo.toml" >"$dir/bench.toml"
"$h" run "$dir/bench.toml" --duration 240 --no-status --record "$dir/run.db" >"$dir/run.out" 2>&1 || fail "run"
live_verdict=$(sqlite3 "$dir/run.db" "SELECT value FROM meta WHERE key = 'verdict'" 2>/dev/null ||
    python3 -c 'import sqlite3, sys; print(sqlite3.connect(sys.argv[1]).execute("SELECT value FROM meta WHERE key = \"verdict\"").fetchone()[0])' "$dir/run.db")

set +e
"$h" replay "$dir/run.db" --out "$dir/same.db" >"$dir/same.out" 2>&1
rc=$?
set -e
[ "$live_verdict" = PASS ] && [ $rc != 0 ] && fail "replay of a PASS run exited $rc"
grep -q "health differs from the record on 0 samples" "$dir/same.out" || fail "replay differs from the live run"
[ -s "$dir/same.html" ] && [ -s "$dir/same.json" ] || fail "no report beside the replay record"
python3 - "$dir/run.db" "$dir/same.db" <<'PY' || fail "replay record"
import sqlite3, sys
live, rep = (sqlite3.connect(p) for p in sys.argv[1:3])
q = "SELECT parameter, t_capture_s, health FROM samples ORDER BY rowid"
a, b = live.execute(q).fetchall(), rep.execute(q).fetchall()
assert len(a) == len(b) and len(a) > 10000, (len(a), len(b))
assert a == b, next((x, y) for x, y in zip(a, b) if x != y)
# Sigma for every source where the reference is the same (see below): the replay reads each bus encoding as
# the live port did (ARINC-429 resolution, SSM and parity; CAN and Modbus resolution, NODATA, intervals).
q = ("SELECT p.source_kind, s.expected, s.sigma FROM samples s JOIN parameters p ON p.idx = s.parameter "
     "ORDER BY s.rowid")
a, b = live.execute(q).fetchall(), rep.execute(q).fetchall()
same = [(x, y) for x, y in zip(a, b) if x[1] == y[1]]
assert len(same) > 0.95 * len(a) and all(x == y for x, y in same), next((x, y) for x, y in same if x != y)
assert {"a429", "can", "modbus-client"} <= {row[0] for row in a}, set(row[0] for row in a)
# Corrected values for the sources whose capture time is a model step (ARINC-429, CAN from the emulated
# sensors). A polled Modbus value is captured at a wall-clock time, which the live model tick can lag by a
# step: live compares it with the previous step's reference, replay with the one at its capture time, and
# the learnt bias then differs in the last digits.
q = ("SELECT s.published FROM samples s JOIN parameters p ON p.idx = s.parameter "
     "WHERE p.source_kind IN ('a429', 'can') ORDER BY s.rowid")
a, b = live.execute(q).fetchall(), rep.execute(q).fetchall()
assert len(a) > 10000 and a == b, next((x, y) for x, y in zip(a, b) if x != y)
assert rep.execute("SELECT value FROM meta WHERE key = 'replay_of'").fetchone()[0] == sys.argv[1]
t = lambda db: db.execute("SELECT parameter, t_s, to_health FROM health ORDER BY rowid").fetchall()
assert t(live) == t(rep), (t(live)[:5], t(rep)[:5])
PY

# Gates a million sigma wide: nothing is ever rejected, so no injected fault is detected.
awk '{ print } /^\[\[parameter\]\]/ { print "gate_sigma = 1e6" }' "$dir/bench.toml" >"$dir/wide.toml"
set +e
"$h" replay "$dir/run.db" --onto "$dir/wide.toml" --no-record --as-fast-as-possible >"$dir/wide.out" 2>&1
rc=$?
set -e
[ $rc = 1 ] || fail "replay onto wide gates exited $rc, expected 1 (FAIL)"
grep -q "MISSED" "$dir/wide.out" || fail "no missed fault with wide gates"
grep -q "Record:" "$dir/wide.out" && fail "--no-record wrote a record"

# A candump log onto a configuration without CAN buses is a usage error (exit 2).
echo "(1.000000) can0 123#11" >"$dir/x.log"
set +e
"$h" replay "$dir/x.log" --onto "$dir/bench.toml" >"$dir/log.out" 2>&1
rc=$?
set -e
[ $rc = 2 ] || fail "log onto a bench without CAN exited $rc"
echo "replay test passed"
