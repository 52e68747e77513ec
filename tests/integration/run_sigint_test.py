#!/usr/bin/env python3
"""Ctrl-C (SIGINT) and SIGTERM end `hilgate run` cleanly while it records: exit 0, the summary says it was
stopped by a signal, and the record is finished (meta complete = 1, interrupted = 1) with its report beside
it, and its verdict is INCOMPLETE (faults not reached). The recorder, Modbus and poller threads must not take
the signal and kill the process."""
import os, signal, sqlite3, subprocess, sys, tempfile, time

from demo_bench import write_demo_bench

h = os.environ["HILGATE"]

with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    bench = write_demo_bench(d)
    for sig in (signal.SIGINT, signal.SIGTERM):
        db = os.path.join(d, f"run-{sig.name}.db")
        p = subprocess.Popen([h, "run", bench, "--no-status", "--record", db],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # Signalled once samples are committed (a fixed 4 s was too short for a sanitizer build under load).
        for _ in range(1200):
            try:
                with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as c:
                    if c.execute("SELECT COUNT(*) FROM samples").fetchone()[0] > 0:
                        break
            except sqlite3.OperationalError:
                pass  # not created yet
            time.sleep(0.1)
        time.sleep(1)
        p.send_signal(sig)
        out, _ = p.communicate(timeout=60)
        if p.returncode != 0 or "stopped by signal" not in out:
            print(out[-3000:])
            sys.exit(f"FAIL: {sig.name}: exit {p.returncode}, no clean stop")
        meta = dict(sqlite3.connect(db).execute("SELECT key, value FROM meta"))
        if meta.get("complete") != "1" or meta.get("interrupted") != "1":
            sys.exit(f"FAIL: {sig.name}: record not finished: {meta}")
        # 4 s of a 680 s campaign: nothing failed, but the faults were never reached - not a PASS
        if "VERDICT: INCOMPLETE" not in out or "NOT RUN" not in out or meta.get("verdict") != "INCOMPLETE":
            print(out[-3000:])
            sys.exit(f"FAIL: {sig.name}: a run stopped before its campaign is not INCOMPLETE ({meta.get('verdict')})")
        if not os.path.getsize(db[:-3] + ".html"):
            sys.exit(f"FAIL: {sig.name}: no report")
        samples = sqlite3.connect(db).execute("SELECT COUNT(*) FROM samples").fetchone()[0]
        if samples == 0:
            sys.exit(f"FAIL: {sig.name}: no samples recorded")
        print(f"{sig.name}: clean stop, record complete with {samples} samples")
