#!/usr/bin/env python3
"""The record's disk fills up: `hilgate run` records the demo bench onto a 1 MiB tmpfs. When SQLite refuses a
batch the run says so once on stderr and goes on (the bench keeps answering its control socket); stopped with
SIGINT it prints its summary, says the record could not be finished and exits 1. The record stays readable
(integrity_check ok) and holds the samples up to the failure. Mounting the tmpfs needs root (or sudo -n):
without it the test fails, it does not skip."""
import json, os, signal, sqlite3, subprocess, sys, tempfile, time

from demo_bench import write_demo_bench

h = os.environ["HILGATE"]
sudo = [] if os.geteuid() == 0 else ["sudo", "-n"]


def fail(msg, out=""):
    print(out[-3000:])
    sys.exit("FAIL: " + msg)


with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    disk = os.path.join(d, "disk")
    os.mkdir(disk)
    if subprocess.run(sudo + ["mount", "-t", "tmpfs", "-o", "size=1m,mode=1777", "tmpfs", disk]).returncode:
        fail("cannot mount a tmpfs (needs root or sudo -n)")
    try:
        bench, db, sock = write_demo_bench(d), os.path.join(disk, "run.db"), os.path.join(d, "control.sock")
        err_path = os.path.join(d, "err")
        with open(err_path, "w") as err:
            p = subprocess.Popen([h, "run", bench, "--no-status", "--record", db],
                                 stdout=subprocess.PIPE, stderr=err, text=True)
        deadline = time.monotonic() + 240  # ends a hung run only
        while "the record ends here" not in open(err_path).read():
            if p.poll() is not None or time.monotonic() > deadline:
                fail(f"the full disk was not reported (exit {p.poll()})", open(err_path).read())
            time.sleep(0.2)
        status = subprocess.run([h, "ctl", sock, "status"], capture_output=True, text=True)
        if p.poll() is not None or status.returncode != 0 or not json.loads(status.stdout)["ok"]:
            fail(f"the run did not go on after the disk filled (exit {p.poll()})", open(err_path).read())
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=120)
        err = open(err_path).read()
        print(err.strip().splitlines()[-1])
        if p.returncode != 1 or "VERDICT" not in out or "could not be finished" not in err:
            fail(f"exit {p.returncode}: no clean stop with the record unfinished", out[-1500:] + err)
        if err.count("the record ends here") != 1:
            fail("the full disk was reported more than once", err)
        c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        check = c.execute("PRAGMA integrity_check").fetchone()[0]
        samples, last = c.execute("SELECT COUNT(*), MAX(t_capture_s) FROM samples").fetchone()
        complete = dict(c.execute("SELECT key, value FROM meta")).get("complete")
        c.close()
        if check != "ok" or not samples or complete == "1":
            fail(f"the record after the full disk: integrity {check}, {samples} samples, complete {complete}")
        print(f"disk full: reported once, the run went on and stopped cleanly; the record holds {samples} "
              f"samples up to t = {last:.1f} s")
    finally:
        subprocess.run(sudo + ["umount", "-l", disk])
