"""An independent writer: pyserial (python3-serial) writes converter frames built here by hand from the framing
documents (no hilgate code), into one end of a socat pty pair; hilgate monitor a429 decodes the other end."""
import json
import os
import subprocess
import sys
import tempfile
import time

from testlib import a429_cobs_frame

import serial  # Debian's python3-serial (CTest runs the Python tests under /usr/bin/python3)

HILGATE = os.environ["HILGATE"]


def parity(w):  # set bit 32 so the word has an odd number of ones
    w &= 0x7FFFFFFF
    return w if bin(w).count("1") % 2 else w | 0x80000000


def rev8(b):
    return int(f"{b:08b}"[::-1], 2)


def bnr(label_octal, value, lsb_res, lsb_bit, ssm=3, sdi=0):
    raw = round(value / lsb_res) & ((1 << (30 - lsb_bit)) - 1)  # two's complement up to bit 29
    return parity(rev8(int(label_octal, 8)) | sdi << 8 | raw << (lsb_bit - 1) | ssm << 29)


def frame(framing, word, t_us, channel=0):
    if framing == "cobs":
        return a429_cobs_frame(word, t_us, channel)
    if framing == "sync7":  # a1 = word bit 0 is the first payload bit, MSB-first per byte
        bits = int(f"{word:032b}"[::-1], 2) << 3
        out = [(bits >> (7 * (4 - i))) & 0x7F for i in range(5)]
        out[0] |= 0x80
        return bytes(out)
    if framing == "ascii":
        return f"{'AB'[channel]}{word:08X} {t_us}\r\n".encode()
    if framing == "raw-be":
        return word.to_bytes(4, "big")
    raise ValueError(framing)


# 203 pressure altitude: 1 ft LSB at bit 12; 324 pitch: 180/2^14 deg at bit 15; 310 latitude: 180/2^20 at bit 9
WORDS = [
    ("203", bnr("203", 35000, 1.0, 12), 35000.0),
    ("324", bnr("324", -2.5, 180 / 2**14, 15), round(-2.5 / (180 / 2**14)) * 180 / 2**14),
    ("310", bnr("310", 48.8566, 180 / 2**20, 9), round(48.8566 / (180 / 2**20)) * 180 / 2**20),
]


def run(framing, workdir):
    tx, rx = os.path.join(workdir, f"{framing}.tx"), os.path.join(workdir, f"{framing}.rx")
    socat = subprocess.Popen(["socat", f"pty,raw,echo=0,link={tx}", f"pty,raw,echo=0,link={rx}"])
    try:
        for _ in range(50):
            if os.path.exists(tx) and os.path.exists(rx):
                break
            time.sleep(0.1)
        mon = subprocess.Popen([HILGATE, "monitor", "a429", rx, "--framing", framing, "--json", "--duration", "4",
                                "--interval", "4", "--gap-ms", "5"], stdout=subprocess.PIPE, text=True)
        # Written once the monitor holds the port (a slow start, e.g. a sanitizer build, missed a fixed 0.4 s).
        pty = os.path.realpath(rx)
        for _ in range(300):
            fds = os.listdir(f"/proc/{mon.pid}/fd") if os.path.exists(f"/proc/{mon.pid}/fd") else []
            if any(os.path.realpath(f"/proc/{mon.pid}/fd/{fd}") == pty for fd in fds):
                break
            time.sleep(0.05)
        port = serial.Serial(tx, 115200, timeout=1)
        port.write(b"\x13\x37garbage\x00" if framing == "cobs" else b"")  # junk before the first frame
        time.sleep(0.05)
        n = 40
        for i in range(n):
            for k, (_, word, _) in enumerate(WORDS):
                port.write(frame(framing, word, i * 25000 + k))
                port.flush()
                if framing.startswith("raw"):
                    time.sleep(0.015)  # the raw framing's only sync is silence
            time.sleep(0.005)
        port.close()
        out, _ = mon.communicate(timeout=10)
        assert mon.returncode == 0, mon.returncode
    finally:
        socat.terminate()
        socat.wait()
    rows = {}
    status = None
    for line in out.splitlines():
        j = json.loads(line)
        if "framer" in j:
            status = j
        else:
            rows[j["label"]] = j
    for label, _, value in WORDS:
        r = rows.get(label)
        assert r is not None, f"{framing}: label {label} missing: {out}"
        assert r["count"] == n, f"{framing}: {label} count {r['count']} != {n}"
        assert abs(r["value"] - value) < 1e-9, f"{framing}: {label} value {r['value']} != {value}"
        assert r["parity_errors"] == 0
    assert rows["310"]["sdi"] is None and rows["203"]["sdi"] == 0
    assert status["framer"]["framing_errors"] == 0, status
    if framing in ("cobs", "ascii"):
        assert abs(rows["203"]["min_interval_ms"] - 25.0) < 1e-6, rows["203"]
    print(f"{framing}: {n} x {len(WORDS)} words decoded, garbage bytes {status['framer']['garbage_bytes']}")


with tempfile.TemporaryDirectory(prefix="hilgate-pyserial-") as d:
    for f in ("cobs", "sync7", "ascii", "raw-be"):
        run(f, d)
print("all ok")
