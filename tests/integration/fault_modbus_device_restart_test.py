#!/usr/bin/env python3
"""A Modbus TCP device killed (SIGKILL) and restarted 50 times while `hilgate run` polls it: every time the
device goes stale for the bridge (stale_after = 1: its stale result counts in failed_polls), then gives values
again through a reconnect, and the run goes on. At the end
the record's counters account for every poll: polls = ok + exceptions + timeouts + CRC errors + other errors +
connect failures, 50 reconnects, and every value polled reached the bridge or was counted unread at the stop
(values_in + unread_at_stop = ok, nothing dropped)."""
import json, os, signal, sqlite3, subprocess, sys, tempfile, time

from testlib import free_port, wait_for

h = os.environ["HILGATE"]
CYCLES = 50


def fail(msg, out=None):
    if out:
        print(out[-3000:])
    sys.exit("FAIL: " + msg)


with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    port, sock, db = free_port(), os.path.join(d, "control.sock"), os.path.join(d, "run.db")
    bench = os.path.join(d, "bench.toml")
    with open(bench, "w") as f:
        f.write(f"""[bench]
name = "modbus-restart"
duration_s = 3600
control_socket = "{sock}"

[[bus]]
name = "device"
kind = "modbus-client"
host = "127.0.0.1"
port = {port}
period_ms = 20
response_timeout_ms = 200
stale_after = 1

[[parameter]]
name = "test_set_altitude"
source = {{ bus = "device", address = 0, type = "f32", unit = "ft" }}
""")

    def start_device():
        return subprocess.Popen([h, "emulate", "modbus", "--tcp", f"127.0.0.1:{port}"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def device_status():
        r = subprocess.run([h, "ctl", sock, "status"], capture_output=True, text=True)
        if r.returncode != 0:
            return None
        return next(b for b in json.loads(r.stdout)["buses"] if b["name"] == "device")

    device = start_device()
    run = subprocess.Popen([h, "run", bench, "--no-status", "--record", db],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        wait_for("the control socket", lambda: os.path.exists(sock))
        last = wait_for("the first values", lambda: (s := device_status()) and s["values_in"] > 0 and s)
        for cycle in range(CYCLES):
            device.kill()
            device.wait()
            # Restarted at once: the poller's backoff would stretch a wait for the stale flag to seconds.
            # The stale result reaching the bridge shows as failed_polls, the way back as a reconnect.
            device = start_device()
            before = last
            last = wait_for(f"cycle {cycle}: stale, then values again",
                            lambda: (s := device_status()) and s["stale"] == 0 and
                            s["failed_polls"] > before["failed_polls"] and s["reconnects"] > before["reconnects"] and
                            s["values_in"] > before["values_in"] and s)
            if run.poll() is not None:
                fail(f"cycle {cycle}: hilgate run exited {run.returncode}", run.stdout.read())
        run.send_signal(signal.SIGINT)
        out, _ = run.communicate(timeout=120)
    finally:
        device.kill()
        if run.poll() is None:
            run.kill()
    if run.returncode != 0 or "stopped by signal" not in out:
        fail(f"hilgate run exit {run.returncode}, no clean stop", out)
    c = dict(sqlite3.connect(db).execute("SELECT name, value FROM counters WHERE scope = 'bus:device'"))
    outcomes = ["ok", "exceptions", "timeouts", "crc_errors", "other_errors", "connect_failures"]
    missing = [k for k in ["polls", "values_in", "unread_at_stop", "failed_polls", "reconnects", "queue_dropped"] + outcomes
               if k not in c]
    if missing:
        fail(f"counters missing from the record: {missing} (have {c})")
    accounted = sum(c[k] for k in outcomes)
    print("device counters:", {k: c[k] for k in ["polls", "values_in", "unread_at_stop", "failed_polls", "reconnects"] + outcomes})
    if c["polls"] != accounted:
        fail(f"polls {c['polls']} != the outcomes' sum {accounted}")
    if c["reconnects"] < CYCLES:
        fail(f"{c['reconnects']} reconnects for {CYCLES} restarts")
    if c["connect_failures"] + c["timeouts"] + c["other_errors"] == 0:
        fail("the restarts left no failure in the counters")
    # a poll that completed after the loop's last read is counted unread at the stop, not lost
    if c["queue_dropped"] != 0 or c["values_in"] + c["unread_at_stop"] != c["ok"]:
        fail(f"values lost between the poller and the bridge: values_in {c['values_in']}, unread at the stop "
             f"{c['unread_at_stop']}, ok {c['ok']}, queue_dropped {c['queue_dropped']}")
    print(f"modbus device restarted {CYCLES}x: stale and back each time, {c['polls']} polls accounted")
