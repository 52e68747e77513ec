#!/usr/bin/env python3
"""`hilgate run` killed with SIGKILL while it records the demo bench: the SQLite file still opens, passes
PRAGMA integrity_check, and holds everything committed before the kill: every sample and frame block a
reader saw committed just before the kill is still there, in time order, and `hilgate export` reads it. The
record is not marked complete (the run never finished it)."""
import os, signal, sqlite3, subprocess, sys, tempfile, time

from demo_bench import write_demo_bench

h = os.environ["HILGATE"]


def fail(msg, out=""):
    print(out[-3000:])
    sys.exit("FAIL: " + msg)


def committed(db):
    """What a second connection sees committed now (the writer's batches are transactions)."""
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=10)
    try:
        samples = c.execute("SELECT COUNT(*), MAX(rowid) FROM samples").fetchone()
        blocks = c.execute("SELECT COUNT(*), COALESCE(SUM(count), 0) FROM frame_blocks").fetchone()
        return samples[0], samples[1], blocks[0], blocks[1]
    finally:
        c.close()


with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    bench = write_demo_bench(d)
    db = os.path.join(d, "run.db")
    p = subprocess.Popen([h, "run", bench, "--no-status", "--record", db],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen = (0, None, 0, 0)
    deadline = time.monotonic() + 120  # ends a hung run only
    while time.monotonic() < deadline and (seen[0] < 5000 or seen[2] < 5):
        time.sleep(0.2)
        if p.poll() is not None:
            fail(f"hilgate run exited {p.returncode} before the kill", p.stdout.read())
        if os.path.exists(db):
            try:
                seen = committed(db)
            except sqlite3.OperationalError:
                pass  # the schema is not committed yet
    if seen[0] < 5000:
        fail(f"only {seen[0]} samples committed while running")
    p.send_signal(signal.SIGKILL)
    out, _ = p.communicate(timeout=30)
    if p.returncode != -signal.SIGKILL:
        fail(f"exit {p.returncode}, not killed", out)

    c = sqlite3.connect(db)
    check = c.execute("PRAGMA integrity_check").fetchone()[0]
    if check != "ok":
        fail(f"integrity_check: {check}")
    after = committed(db)
    print(f"committed before the kill: {seen[0]} samples, {seen[3]} frames in {seen[2]} blocks; "
          f"in the file after it: {after[0]} samples, {after[3]} frames in {after[2]} blocks")
    if after[0] < seen[0] or after[2] < seen[2] or after[3] < seen[3]:
        fail("rows committed before the kill are missing")
    if c.execute("SELECT COUNT(*) FROM samples WHERE rowid <= ?", (seen[1],)).fetchone()[0] != seen[0]:
        fail("the committed samples are not all there")
    meta = dict(c.execute("SELECT key, value FROM meta"))
    if meta.get("complete") == "1":
        fail(f"a killed run's record says it is complete: {meta}")
    names = c.execute("SELECT COUNT(*) FROM parameters").fetchone()[0]
    if names != 18:
        fail(f"{names} parameters in the record, not the demo's 18")
    c.close()
    out_dir = os.path.join(d, "csv")
    export = subprocess.run([h, "export", db, "--csv", out_dir], capture_output=True, text=True)
    rows = 0
    if export.returncode == 0 and os.path.exists(os.path.join(out_dir, "samples.csv")):
        rows = sum(1 for _ in open(os.path.join(out_dir, "samples.csv"))) - 1
    if rows < seen[0]:
        fail(f"export of the killed run's record: exit {export.returncode}, {rows} sample rows", export.stderr)
    print(f"SIGKILL mid-record: the file is intact and holds all {seen[0]} samples committed before the kill")
