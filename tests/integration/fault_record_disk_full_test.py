#!/usr/bin/env python3
"""The record's disk fills up: `hilgate run` records the demo bench onto a 1 MiB tmpfs, once per [record]
on_write_failure setting.
- "continue" (the default): when SQLite refuses a batch the run says so once on stderr and goes on; `ctl status`
  shows "record": state failed, the error, where the record ends and the unwritten counts (growing while the
  run goes on); stopped with SIGINT it prints its summary, says the record could not be finished and exits 1.
- "stop": the run stops by itself at the failure, cleanly (summary printed, exit 1).
Either way the record stays readable (integrity_check ok), holds the samples up to the failure, is not marked
complete, and ends where the run said it ends. A bad on_write_failure value is a file:line error (exit 2).
Mounting the tmpfs needs root (or sudo -n): without it the test fails, it does not skip."""
import json, os, re, signal, sqlite3, subprocess, sys, tempfile, time

from demo_bench import write_demo_bench

h = os.environ["HILGATE"]
sudo = [] if os.geteuid() == 0 else ["sudo", "-n"]


def fail(msg, out=""):
    print(out[-3000:])
    sys.exit("FAIL: " + msg)


def status(sock):
    r = subprocess.run([h, "ctl", sock, "status"], capture_output=True, text=True)
    return json.loads(r.stdout) if r.returncode == 0 else None


def read_record(db):
    c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    check = c.execute("PRAGMA integrity_check").fetchone()[0]
    samples, last = c.execute("SELECT COUNT(*), MAX(t_capture_s) FROM samples").fetchone()
    complete = dict(c.execute("SELECT key, value FROM meta")).get("complete")
    c.close()
    if check != "ok" or not samples or complete == "1":
        fail(f"the record after the full disk: integrity {check}, {samples} samples, complete {complete}")
    return samples, last


def same(a, b):  # stderr prints 6 significant digits
    return abs(a - b) <= 1e-5 * max(1.0, abs(a))


def wait_for(err_path, p, text):
    deadline = time.monotonic() + 240  # ends a hung run only
    while text not in open(err_path).read():
        if p.poll() is not None or time.monotonic() > deadline:
            fail(f"'{text}' was not said (exit {p.poll()})", open(err_path).read())
        time.sleep(0.2)


def run_on_full_disk(d, policy):
    disk = os.path.join(d, "disk-" + policy)
    os.mkdir(disk)
    if subprocess.run(sudo + ["mount", "-t", "tmpfs", "-o", "size=1m,mode=1777", "tmpfs", disk]).returncode:
        fail("cannot mount a tmpfs (needs root or sudo -n)")
    try:
        bench = write_demo_bench(d)
        if policy == "stop":
            with open(bench, "a") as f:
                f.write('\n[record]\non_write_failure = "stop"\n')
        db, sock, err_path = os.path.join(disk, "run.db"), os.path.join(d, "control.sock"), os.path.join(d, "err")
        with open(err_path, "w") as err:
            p = subprocess.Popen([h, "run", bench, "--no-status", "--record", db],
                                 stdout=subprocess.PIPE, stderr=err, text=True)
        wait_for(err_path, p, "the record ends here")
        said = re.search(r"the record ends here \(t = ([0-9.e+-]+) s\)", open(err_path).read())
        if not said:
            fail("stderr does not say where the record ends", open(err_path).read())
        if policy == "continue":
            first = status(sock)
            if p.poll() is not None or not first or not first["ok"]:
                fail(f"the run did not go on after the disk filled (exit {p.poll()})", open(err_path).read())
            time.sleep(2)
            later = status(sock)
            for s in (first, later):
                r = s["record"]
                if (r["state"] != "failed" or "full" not in r.get("error", "") or r["write_errors"] < 1 or
                        r["on_write_failure"] != "continue" or not same(r["committed_until_s"], float(said.group(1)))):
                    fail(f"status does not say the record failed: {r}")
            unwritten = [s["record"]["samples_unwritten"] + s["record"]["frames_unwritten"] for s in (first, later)]
            if not unwritten[1] > unwritten[0]:
                fail(f"the unwritten counts did not grow while the run went on: {unwritten}")
            p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=240)  # "stop" ends by itself
        err = open(err_path).read()
        unfinished = "could not be finished" in err or "the record is incomplete" in err
        if p.returncode != 1 or "VERDICT" not in out or not unfinished:
            fail(f"{policy}: exit {p.returncode}: no clean stop with the record unfinished", out[-1500:] + err)
        if err.count("the record ends here") != 1:
            fail("the full disk was reported more than once", err)
        if policy == "stop" and ('the run stops ([record] on_write_failure = "stop")' not in err or
                                 'on_write_failure = "stop")' not in out or "stopped by signal" in out):
            fail("stop: the run did not say it stopped on the write failure", out[-1500:] + err)
        samples, last = read_record(db)
        if not same(last, float(said.group(1))):
            fail(f"the record ends at t = {last}, the run said {said.group(1)}")
        unwritten = ""
        if policy == "continue":
            r = later["record"]
            unwritten = f"; status: {r['samples_unwritten']} samples and {r['frames_unwritten']} frames unwritten"
        print(f"disk full, on_write_failure = {policy}: reported once{unwritten}; "
              f"{'went on, stopped by SIGINT' if policy == 'continue' else 'stopped by itself'}, exit 1; "
              f"the record holds {samples} samples up to t = {last:.2f} s, where the run said it ends")
    finally:
        subprocess.run(sudo + ["umount", "-l", disk])


with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    for bad, expect in (('[record]\non_write_failure = "maybe"\n', "on_write_failure is"),
                        ('[record]\non_failure = "stop"\n', "on_failure")):
        bench = write_demo_bench(d)
        with open(bench, "a") as f:
            f.write("\n" + bad)
        r = subprocess.run([h, "check", bench], capture_output=True, text=True)
        if r.returncode != 2 or not re.search(r"bench\.toml:\d+:.*" + expect, r.stderr):
            fail(f"check of {bad!r}: exit {r.returncode}", r.stdout + r.stderr)
    print("[record] on_write_failure: a bad value and an unknown key are file:line errors (exit 2)")
    run_on_full_disk(d, "continue")
    run_on_full_disk(d, "stop")
