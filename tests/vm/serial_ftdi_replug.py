#!/usr/bin/env python3
"""The emulated FTDI adapter unplugged and replugged through the qemu monitor while `hilgate run` reads it.

Two halves meet through files in $HILGATE_VM_RUN:
- host (run-in-vm.sh --host, outside the VM): feeds COBS frames into the adapter's socket chardev at 100 words/s
  and, per cycle, pauses the feed, `device_del` (waits for DEVICE_DELETED and the guest's "down N"), then
  `device_add` (waits for the guest's "open N", resumes the feed, waits for "up N"), over QMP;
- guest (serial_ftdi_replug_vmtest.sh, inside the VM): runs `hilgate run` on /dev/ttyUSB0 with recording and
  answers "down N" once the bus counts N disconnects, "open N" at N reopens, "up N" once 20 words came in
  after the reopen with no framing error among them. At the end the run is stopped (SIGINT), must exit 0, and every recorded word is checked.

Each word carries a 13-bit sequence number and an 8-bit check of it, so a word made of bytes from before an
unplug and after the reopen shows (the framer must restart at a reopen); sequence numbers only ever go
forward; every word fed arrived (the feed pauses over the unplug); disconnects = reopens = cycles; at most two
frames per unplug are cut short (framing errors), none while plugged in.
"""
import json, os, signal, socket, subprocess, sys, threading, time

from vmlib import RunWatch, a429_cobs_frame, ctl_status

RUN = os.environ["HILGATE_VM_RUN"]
CYCLES = int(os.environ.get("HILGATE_REPLUG_CYCLES", "100"))
RATE_HZ = 100
LABEL_203 = 0xC1  # wire order


def check_of(seq):
    return (seq * 167 + 91) % 251


def word_of(seq):
    w = LABEL_203 | (seq & 0x1FFF) << 8 | check_of(seq & 0x1FFF) << 21 | 3 << 29
    return w | (0 if bin(w).count("1") % 2 else 1 << 31)  # odd parity


def frame_of(seq):
    return a429_cobs_frame(word_of(seq), seq * 10000)


def put(name, text):  # atomic: the other half never reads a half-written file
    tmp = os.path.join(RUN, name + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.rename(tmp, os.path.join(RUN, name))


def get(name):
    try:
        with open(os.path.join(RUN, name)) as f:
            return f.read()
    except FileNotFoundError:
        return ""


def fail(msg):
    put("failed", msg)
    sys.exit("FAIL: " + msg)


# ---- host half -------------------------------------------------------------------------------------------
class Qmp:
    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX)
        self.sock.connect(path)
        self.file = self.sock.makefile("rw")
        self.events = []
        json.loads(self.file.readline())  # the greeting
        self.cmd("qmp_capabilities")

    def read(self):
        line = self.file.readline()
        if not line:
            fail("qemu closed the QMP socket")
        return json.loads(line)

    def cmd(self, name, **args):
        self.file.write(json.dumps({"execute": name, "arguments": args}) + "\n")
        self.file.flush()
        while True:
            r = self.read()
            if "event" in r:
                self.events.append(r)
                continue
            if "error" in r:
                fail(f"{name}: {r['error']}")
            return r["return"]

    def wait_event(self, name, device):
        while True:
            for e in self.events:
                if e["event"] == name and e.get("data", {}).get("device") == device:
                    self.events.remove(e)
                    return
            self.events.append(self.read())


def wait_ack(text, timeout_s):
    deadline = time.monotonic() + timeout_s
    while get("ack") != text:
        if get("failed") or os.path.exists(os.path.join(RUN, "rc")):
            sys.exit(f"host: the guest stopped before '{text}': {get('failed')}")
        if time.monotonic() > deadline:  # a hung guest only; the counts are what the test judges
            fail(f"host: no '{text}' from the guest within {timeout_s} s (last: '{get('ack')}')")
        time.sleep(0.02)


def host():
    sent = [0]
    stop, paused = threading.Event(), threading.Event()

    def feed():  # RATE_HZ words a second while not paused
        s = socket.socket(socket.AF_UNIX)
        s.connect(os.path.join(RUN, "ftdi.sock"))
        while not stop.is_set():
            if not paused.is_set():
                s.sendall(frame_of(sent[0]))
                sent[0] += 1
            time.sleep(1 / RATE_HZ)
        s.close()

    qmp = Qmp(os.environ["HILGATE_VM_QMP"])
    # Fed from when the port is open: words queued in the socket during the boot would arrive as one burst.
    wait_ack("open", 300)  # boot, python and hilgate start-up
    feeder = threading.Thread(target=feed, daemon=True)
    feeder.start()
    wait_ack("up 0", 60)
    t0 = time.monotonic()
    for i in range(1, CYCLES + 1):
        # The feed pauses from just before the unplug until the port is open again. qemu 7.2 crashed (SIGSEGV)
        # in device_del of a usb-serial whose chardev was receiving (about 1 cycle in 50); and words queued
        # while unplugged reach the guest as one burst, which its emulated FTDI corrupts (framing errors
        # without any unplug). A frame cut by the unplug is the framer's restart test (tests/protocol).
        paused.set()
        time.sleep(0.1)
        qmp.cmd("device_del", id="ftdi0")
        qmp.wait_event("DEVICE_DELETED", "ftdi0")
        wait_ack(f"down {i}", 60)
        qmp.cmd("device_add", driver="usb-serial", id="ftdi0", bus="xhci.0", chardev="ftdi", serial="HG0001",
                **{"always-plugged": True})
        wait_ack(f"open {i}", 60)
        paused.clear()
        wait_ack(f"up {i}", 60)
    seconds = time.monotonic() - t0
    time.sleep(0.5)  # words after the last replug
    stop.set()
    feeder.join()
    put("host.done", json.dumps({"sent": sent[0], "cycles": CYCLES, "seconds": seconds}))
    print(f"host: {CYCLES} device_del/device_add cycles in {seconds:.1f} s ({seconds / CYCLES:.2f} s each), "
          f"{sent[0]} words fed")


# ---- guest half ------------------------------------------------------------------------------------------
BENCH = """
[bench]
name = "replug"
control_socket = "{d}/control.sock"
status_rate_hz = 1

[[bus]]
name = "ftdi-429"
kind = "a429"
port = "/dev/ttyUSB0"
framing = "cobs"
reopen_max_ms = 100
"""


def status(sock):
    return next(b for b in ctl_status(sock)["buses"] if b["name"] == "ftdi-429")


def guest():
    hilgate = os.environ["HILGATE"]
    d = "/tmp/replug"
    os.makedirs(d)
    for _ in range(100):
        if os.path.exists("/dev/ttyUSB0"):
            break
        time.sleep(0.1)
    with open(f"{d}/bench.toml", "w") as f:
        f.write(BENCH.format(d=d))
    err = open(f"{d}/err", "w")
    run = subprocess.Popen([hilgate, "run", f"{d}/bench.toml", "--no-status", "--record", f"{d}/run.db"],
                           stdout=subprocess.PIPE, stderr=err, text=True)
    sock = f"{d}/control.sock"

    until = RunWatch(run, f"{d}/err", lambda: status(sock), fail).until

    until("the port open", lambda b: b["connected"] == 1, 120)
    put("ack", "open")
    b = until("words", lambda b: b["words_in"] > 0)
    put("ack", "up 0")
    resumed = []  # words counted between each reopen and its "up"
    first_after = set()  # the index of the first word after each reopen (words_in while it was away)
    cut, up_errors = [], b["framing_errors"]  # frames cut short per unplug
    for i in range(1, CYCLES + 1):
        b = until(f"disconnect {i}", lambda b: b["disconnects"] >= i)
        if b["disconnects"] != i or b["connected"] != 0:
            fail(f"cycle {i}: {b['disconnects']} disconnects, connected {b['connected']}")
        down_words = b["words_in"]
        first_after.add(down_words)
        put("ack", f"down {i}")
        b = until(f"reopen {i}", lambda b: b["reopens"] >= i)
        reopened = b
        put("ack", f"open {i}")
        # 20 words (0.2 s) through the new open, with no frame lost or cut among them
        b = until(f"words after reopen {i}", lambda b: b["words_in"] >= max(down_words, reopened["words_in"]) + 20)
        if b["reopens"] != i or b["disconnects"] != i:
            fail(f"cycle {i}: {b['reopens']} reopens, {b['disconnects']} disconnects")
        if b["framing_errors"] != reopened["framing_errors"]:
            fail(f"cycle {i}: {b['framing_errors'] - reopened['framing_errors']} framing errors after the reopen")
        cut.append(reopened["framing_errors"] - up_errors)
        up_errors = b["framing_errors"]
        resumed.append(b["words_in"] - down_words)
        put("ack", f"up {i}")
    deadline = time.monotonic() + 60
    while not get("host.done"):
        if time.monotonic() > deadline:
            fail("the host half never finished")
        time.sleep(0.1)
    host_done = json.loads(get("host.done"))
    final, still = status(sock), 0
    while still < 10:  # the last words through qemu and the tty: until words_in stands for 1 s
        time.sleep(0.1)
        b = status(sock)
        still = still + 1 if b["words_in"] == final["words_in"] else 0
        final = b
    run.send_signal(signal.SIGINT)
    out, _ = run.communicate(timeout=120)
    if run.returncode != 0:
        fail(f"hilgate run exit {run.returncode}: {open(f'{d}/err').read()[-2000:]}")
    subprocess.run([hilgate, "export", f"{d}/run.db", "--a429", f"{d}/words.txt"], check=True)
    words = [int(line.split()[-1], 16) for line in open(f"{d}/words.txt") if not line.startswith("#")]
    bad = [w for w in words if w & 0xFF != LABEL_203 or word_of((w >> 8) & 0x1FFF) != w]
    seqs = [(w >> 8) & 0x1FFF for w in words]
    steps = [(b - a) % 8192 for a, b in zip(seqs, seqs[1:])]
    backwards = [s for s in steps if s == 0 or s >= 4096]
    gaps = [s - 1 for s in steps if 1 < s < 4096]
    # a gap between words k and k + 1 is an unplug's when k + 1 is the first word after a reopen
    inside = [(k, seqs[k], seqs[k + 1]) for k, s in enumerate(steps) if 1 < s < 4096 and k + 1 not in first_after]
    c = final
    print(f"replug: {CYCLES} unplug/replug cycles; {c['disconnects']} disconnects, {c['reopens']} reopens, "
          f"{c['failed_opens']} failed opens while away; {len(words)} words recorded of {host_done['sent']} fed "
          f"({host_done['sent'] - len(words)} lost, in {len(gaps)} gaps, {len(inside)} of them while plugged in); words after each "
          f"reopen before its ack: min {min(resumed)}; framing errors {c['framing_errors']} (frames cut per unplug: "
          f"{ {n: cut.count(n) for n in sorted(set(cut))} }), garbage bytes "
          f"{c['garbage_bytes']}, parity errors {c['parity_errors']}; words mixed across a reopen: {len(bad)}; "
          f"host {host_done['seconds']:.1f} s ({host_done['seconds'] / CYCLES:.2f} s per cycle)")
    if bad:
        fail(f"{len(bad)} words that are not words the host sent (mixed across a reopen?): "
             + " ".join(f"{w:08X}" for w in bad[:10]))
    if backwards:
        fail(f"{len(backwards)} words out of order or repeated")
    if inside:
        fail(f"{len(inside)} words lost while plugged in: (index, sequence from, to) {inside[:20]}")
    if c["words_in"] != len(words):
        fail(f"words_in {c['words_in']} but {len(words)} recorded")
    if c["disconnects"] != CYCLES or c["reopens"] != CYCLES or c["parity_errors"] or c["read_errors"]:
        fail(f"counters: {c}")
    # The frame the unplug cut (the framer's restart) and, at most, one more the kernel delivered in part
    # before the hang-up; never one while plugged in (checked per cycle above).
    if max(cut) > 2:
        fail(f"{max(cut)} frames cut short by one unplug")
    if not words or seqs[-1] != (host_done["sent"] - 1) % 8192:
        fail(f"the stream did not end with the host's last word {host_done['sent'] - 1}")
    if len(words) != host_done["sent"]:  # the feed paused over each unplug: nothing was in flight
        fail(f"{host_done['sent'] - len(words)} of {host_done['sent']} words lost")


if __name__ == "__main__":
    guest() if os.environ.get("HILGATE_IN_VM") == "1" else host()
