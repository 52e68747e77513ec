#!/usr/bin/env python3
"""Garbage at full rate on every ARINC-429 framing: `hilgate run` reads five converters (COBS, sync7, raw
little- and big-endian, ASCII) on ptys while this test writes 2 MB of seeded random bytes into each as fast as
the ptys take them. The bridge stays up, answers status, stops cleanly, and every bus counts what it could not
use (framing and parity errors, garbage bytes, unknown labels) in the record's counters."""
import json, os, random, signal, sqlite3, subprocess, sys, tempfile, threading, time

h = os.environ["HILGATE"]
FRAMINGS = ["cobs", "sync7", "raw-le", "raw-be", "ascii"]
BYTES = 2 * 1024 * 1024


def fail(msg, out=""):
    print(out[-3000:])
    sys.exit("FAIL: " + msg)


with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    sock, db, bench = os.path.join(d, "control.sock"), os.path.join(d, "run.db"), os.path.join(d, "bench.toml")
    text = f'[bench]\nname = "a429-garbage"\nduration_s = 3600\ncontrol_socket = "{sock}"\n'
    for f in FRAMINGS:
        text += f'\n[[bus]]\nname = "in-{f}"\nkind = "a429"\npty = "{d}/in-{f}"\nframing = "{f}"\n'
        text += f'\n[[parameter]]\nname = "altitude_{f}"\nsource = {{ bus = "in-{f}", label = "203", equipment = "adc" }}\n'
    with open(bench, "w") as out:
        out.write(text)
    p = subprocess.Popen([h, "run", bench, "--no-status", "--record", db],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 60  # ends a hung start only
    while not (os.path.exists(sock) and all(os.path.exists(f"{d}/in-{f}") for f in FRAMINGS)):
        if p.poll() is not None or time.monotonic() > deadline:
            fail(f"hilgate run did not start (exit {p.poll()})", p.stdout.read() if p.poll() is not None else "")
        time.sleep(0.1)

    errors = []

    def flood(framing, seed):
        try:
            data = random.Random(seed).randbytes(BYTES)
            fd = os.open(f"{d}/in-{framing}", os.O_WRONLY | os.O_NOCTTY)
            os.set_blocking(fd, True)
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view[:65536]):]
            os.close(fd)
        except OSError as e:
            errors.append(f"{framing}: {e}")

    writers = [threading.Thread(target=flood, args=(f, i)) for i, f in enumerate(FRAMINGS)]
    for w in writers:
        w.start()
    for w in writers:
        w.join()
    if errors:
        fail(f"writing the garbage: {errors}")
    status = subprocess.run([h, "ctl", sock, "status"], capture_output=True, text=True)
    if p.poll() is not None or status.returncode != 0 or not json.loads(status.stdout)["ok"]:
        fail(f"the bridge did not survive the garbage (exit {p.poll()}, ctl {status.returncode})", status.stderr)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=120)
    if p.returncode != 0 or "stopped by signal" not in out:
        fail(f"hilgate run exit {p.returncode}, no clean stop", out)
    c = sqlite3.connect(db)
    for f in FRAMINGS:
        n = dict(c.execute("SELECT name, value FROM counters WHERE scope = ?", (f"bus:in-{f}",)))
        bad = {k: n.get(k, 0) for k in ("framing_errors", "parity_errors", "garbage_bytes", "unknown_labels",
                                         "bad_values", "overruns")}
        print(f"in-{f}: words_in {n.get('words_in')}, read_errors {n.get('read_errors')}, {bad}")
        if not n or sum(bad.values()) == 0:
            fail(f"in-{f}: 2 MB of garbage and nothing counted: {n}")
        if f.startswith("raw") and n.get("words_in") != BYTES // 4:
            fail(f"in-{f}: every 4 bytes are a raw word: {n.get('words_in')} words from {BYTES} bytes")
        if n.get("read_errors", 0) != 0:
            fail(f"in-{f}: read errors on the pty: {n}")
    print("ARINC-429 garbage at full rate on every framing: counted, no crash, clean stop")
