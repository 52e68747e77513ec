#!/usr/bin/env python3
"""Modbus RTU replies that are wrong in every way, as fast as hilgate polls: a device on one end of a socat
pty pair answers hilgate's read requests in turn with a good reply, a bad CRC, a byte count that disagrees
with the registers sent, a truncated frame, another slave's address, another function code, random bytes,
and an overlong frame. hilgate stays up, stops cleanly, and its counters account for every poll (polls = ok +
exceptions + timeouts + CRC errors + other errors + connect failures); only good replies became values
(values_in = ok <= the good replies sent) and at least every bad CRC was counted as one."""
import os, random, select, signal, sqlite3, struct, subprocess, sys, tempfile, termios, threading, time, tty

h = os.environ["HILGATE"]
REQUESTS = 800
KINDS = ["good", "bad_crc", "wrong_count", "truncated", "other_slave", "other_function", "random", "overlong"]


def crc16(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
    return struct.pack("<H", crc)


def fail(msg, out=""):
    print(out[-3000:])
    sys.exit("FAIL: " + msg)


def reply(kind, slave, function, count, rng):
    regs = b"".join(struct.pack(">H", rng.randrange(65536)) for _ in range(count))
    body = bytes([slave, function, 2 * count]) + regs
    if kind == "good":
        return body + crc16(body)
    if kind == "bad_crc":
        c = bytearray(crc16(body))
        c[0] ^= 0x5A
        return body + bytes(c)
    if kind == "wrong_count":
        b = bytes([slave, function, 2 * count + 2]) + regs
        return b + crc16(b)
    if kind == "truncated":
        return (body + crc16(body))[: 3 + count]
    if kind == "other_slave":
        b = bytes([(slave % 247) + 1, function, 2 * count]) + regs
        return b + crc16(b)
    if kind == "other_function":
        b = bytes([slave, 4 if function == 3 else 3, 2 * count]) + regs
        return b + crc16(b)
    if kind == "random":
        return rng.randbytes(rng.randrange(1, 40))
    b = bytes([slave, function, 2 * count + 64]) + regs + rng.randbytes(64)
    return b + crc16(b)


with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    dev, ours = os.path.join(d, "bus0"), os.path.join(d, "bus1")
    socat = subprocess.Popen(["socat", f"pty,raw,echo=0,link={dev}", f"pty,raw,echo=0,link={ours}"],
                             stderr=subprocess.DEVNULL)
    run = None
    try:
        deadline = time.monotonic() + 30  # ends a hung start only
        while not (os.path.exists(dev) and os.path.exists(ours)):
            if time.monotonic() > deadline:
                fail("socat made no pty pair")
            time.sleep(0.05)
        fd = os.open(dev, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(fd)
        sent = {k: 0 for k in KINDS}
        errors = []

        def device():
            rng = random.Random(429)
            buf = b""
            try:
                while sum(sent.values()) < REQUESTS:
                    if not select.select([fd], [], [], 30)[0]:
                        errors.append("no request for 30 s")
                        return
                    buf += os.read(fd, 256)
                    while len(buf) >= 8:
                        req, buf = buf[:8], buf[8:]
                        if crc16(req[:6]) != req[6:]:
                            errors.append(f"hilgate sent a bad request {req.hex()}")
                            buf = b""
                            break
                        slave, function, _, count = struct.unpack(">BBHH", req[:6])
                        kind = KINDS[sum(sent.values()) % len(KINDS)]
                        os.write(fd, reply(kind, slave, function, count, rng))
                        sent[kind] += 1
            except OSError as e:
                errors.append(str(e))

        bench, sock, db = os.path.join(d, "bench.toml"), os.path.join(d, "control.sock"), os.path.join(d, "run.db")
        with open(bench, "w") as f:
            f.write(f"""[bench]
name = "modbus-rtu-garbage"
duration_s = 3600
control_socket = "{sock}"

[[bus]]
name = "device"
kind = "modbus-client"
device = "{ours}"
baud = 115200
parity = "N"
period_ms = 2
response_timeout_ms = 50
retries = 0
stale_after = 1000000

[[parameter]]
name = "pressure"
source = {{ bus = "device", address = 0, type = "u16", unit = "hPa" }}
""")
        worker = threading.Thread(target=device)
        worker.start()
        run = subprocess.Popen([h, "run", bench, "--no-status", "--record", db],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        worker.join()
        if errors:
            fail(f"the device: {errors}")
        if run.poll() is not None:
            fail(f"hilgate run exited {run.returncode} under the garbage", run.stdout.read())
        run.send_signal(signal.SIGINT)
        out, _ = run.communicate(timeout=120)
        os.close(fd)
    finally:
        if run and run.poll() is None:
            run.kill()
        socat.kill()
    if run.returncode != 0 or "stopped by signal" not in out:
        fail(f"hilgate run exit {run.returncode}, no clean stop", out)
    c = dict(sqlite3.connect(db).execute("SELECT name, value FROM counters WHERE scope = 'bus:device'"))
    outcomes = ["ok", "exceptions", "timeouts", "crc_errors", "other_errors", "connect_failures"]
    print("replies sent:", sent)
    print("hilgate:", {k: c.get(k) for k in ["polls", "values_in", "failed_polls"] + outcomes})
    if any(k not in c for k in ["polls", "values_in"] + outcomes):
        fail(f"counters missing from the record: {c}")
    if c["polls"] != sum(c[k] for k in outcomes):
        fail(f"polls {c['polls']} != the outcomes' sum {sum(c[k] for k in outcomes)}")
    # No bad reply became a value. A good reply right after garbage can meet the garbage's tail on the line
    # (as on a real bus): then it is counted as an error, not as a value. Requests after the device stopped
    # answering add timeouts, never values.
    if not 0 < c["ok"] <= sent["good"] or c["values_in"] != c["ok"]:
        fail(f"{sent['good']} good replies sent, ok {c['ok']}, values_in {c['values_in']}")
    if c["crc_errors"] < sent["bad_crc"]:
        fail(f"{sent['bad_crc']} bad CRCs sent, {c['crc_errors']} counted")
    print(f"Modbus RTU garbage: {REQUESTS} replies, every poll accounted, no crash")
