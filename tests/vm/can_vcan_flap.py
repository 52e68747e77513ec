#!/usr/bin/env python3
"""vcan0 taken down and up 50x (`ip link set vcan0 down|up`) while `hilgate run` reads and writes it: an
emulated INS node sends pitch on vcan0, the bridge reads it there and republishes it on vcan0 under another
id; candump -L on vcan0 is the independent witness; the final counters are the record's.
Per cycle: the run stays up, the down is counted (receive_errors +1: the kernel's ENETDOWN on the bridge's
socket; send_errors grow while down), and after the up frames come in and go out again.
At the end (the run stopped with SIGINT, exit 0): every frame the emulated node got onto the bus reached the
bridge (candump's count = frames_in, but for the last tick's frame); a frame the kernel accepted just before a
down may be flushed with it (sent and counted, never on the wire): the sender's count minus candump's, at most
one per down, and for the sensor's frames exactly the bridge's `lost` (a gap in the message codes)."""
import os, signal, sqlite3, subprocess, sys, time

from vmlib import RunWatch, ctl_status

CYCLES = int(os.environ.get("HILGATE_VCAN_CYCLES", "50"))
HILGATE = os.environ["HILGATE"]
D = "/tmp/flap"
BENCH = f"""
[bench]
name = "vcan-flap"
control_socket = "{D}/control.sock"
status_rate_hz = 1
model_rate_hz = 20    # a TCG guest on a shared machine keeps up with 20 Hz

[[bus]]
name = "ins-can"
kind = "can"
interface = "vcan0"
emulate = true

[[bus]]
name = "sut-can"
kind = "can"
interface = "vcan0"

[[sensor]]
name = "ins"
type = "ins"
seed = 17

[[parameter]]
name = "ins_pitch"
model = "ins.pitch_deg"
source = {{ bus = "ins-can", name = "body_pitch_angle", min_interval_ms = 10, max_interval_ms = 60 }}
publish = {{ bus = "sut-can", name = "body_roll_angle" }}
"""
PITCH_ID, ROLL_ID = "137", "138"  # CANaerospace 311 and 312


def fail(msg):
    sys.exit("FAIL: " + msg)


def status():
    return {b["name"]: b for b in ctl_status(f"{D}/control.sock")["buses"]}


def main():
    os.makedirs(D)
    with open(f"{D}/bench.toml", "w") as f:
        f.write(BENCH)
    # -D: candump stays when the interface goes down (it exits by default)
    candump = subprocess.Popen(["candump", "-D", "-L", "vcan0"], stdout=open(f"{D}/candump.log", "w"),
                               stderr=open(f"{D}/candump.err", "w"))
    err = open(f"{D}/err", "w")
    run = subprocess.Popen([HILGATE, "run", f"{D}/bench.toml", "--no-status", "--record", f"{D}/run.db"],
                           stdout=subprocess.PIPE, stderr=err, text=True)

    until = RunWatch(run, f"{D}/err", status, fail).until

    def ip(state):
        subprocess.run(["ip", "link", "set", "vcan0", state], check=True)

    b = until("traffic", lambda b: b["ins-can"]["frames_in"] > 0 and b["sut-can"]["frames_out"] > 0, 120)
    per_cycle_send_errors = []
    for i in range(1, CYCLES + 1):
        ip("down")
        before = b
        b = until(f"down {i} counted", lambda b: b["ins-can"]["receive_errors"] >= i and
                  b["ins-can"]["send_errors"] > before["ins-can"]["send_errors"])
        if b["ins-can"]["receive_errors"] != i:
            fail(f"cycle {i}: receive_errors {b['ins-can']['receive_errors']}")
        per_cycle_send_errors.append(b["ins-can"]["send_errors"] - before["ins-can"]["send_errors"])
        down = b
        ip("up")
        b = until(f"traffic after up {i}", lambda b: b["ins-can"]["frames_in"] > down["ins-can"]["frames_in"] and
                  b["sut-can"]["frames_out"] > down["sut-can"]["frames_out"])
    run.send_signal(signal.SIGINT)
    run.communicate(timeout=120)
    if run.returncode != 0:
        fail(f"hilgate run exit {run.returncode}: {open(f'{D}/err').read()[-2000:]}")
    time.sleep(0.5)
    candump.send_signal(signal.SIGINT)
    candump.wait(timeout=30)
    seen = {PITCH_ID: 0, ROLL_ID: 0}
    for line in open(f"{D}/candump.log"):
        fields = line.split()
        if len(fields) == 3 and fields[1] == "vcan0" and fields[2].split("#")[0] in seen:
            seen[fields[2].split("#")[0]] += 1
    db = sqlite3.connect(f"file:{D}/run.db?mode=ro", uri=True)
    c = {}
    for scope, name, value in db.execute("SELECT scope, name, value FROM counters WHERE scope LIKE 'bus:%'"):
        c.setdefault(scope[4:], {})[name] = value
    db.close()
    ins, sut = c["ins-can"], c["sut-can"]
    print(f"vcan0 down/up {CYCLES}x: the run stayed up and exited 0; id {PITCH_ID}: emulated_out "
          f"{ins['emulated_out']}, candump {seen[PITCH_ID]}, bridge frames_in {ins['frames_in']}; id {ROLL_ID}: "
          f"bridge frames_out {sut['frames_out']}, candump {seen[ROLL_ID]}; receive_errors ins {ins['receive_errors']} "
          f"sut {sut['receive_errors']} (one ENETDOWN per down); send_errors ins {ins['send_errors']} sut "
          f"{sut['send_errors']} (per down: min {min(per_cycle_send_errors)}); kernel_rx_dropped "
          f"{ins['kernel_rx_dropped']}; candump: {open(f'{D}/candump.err').read().count('down')} 'interface down'")
    # Every frame on the wire reached the bridge (the last tick's may still sit in its socket when the loop
    # stops). A frame the kernel took just before a down can be flushed with it: sent, counted, never on the
    # wire; at most one per down and sender.
    flushed_in, flushed_out = ins["emulated_out"] - seen[PITCH_ID], sut["frames_out"] - seen[ROLL_ID]
    print(f"frames sent but flushed by a down: emulated {flushed_in} (the bridge counted lost {ins['lost']}), "
          f"republished {flushed_out}")
    if not 0 <= seen[PITCH_ID] - ins["frames_in"] <= 1:
        fail(f"candump saw {seen[PITCH_ID]} frames of id {PITCH_ID}, the bridge read {ins['frames_in']}")
    if not (0 <= flushed_in <= CYCLES and 0 <= flushed_out <= CYCLES):
        fail("the senders' counts and what candump saw do not add up")
    # the bridge sees each flushed frame as a gap in the CANaerospace message codes (a failed send takes none)
    if ins["lost"] != flushed_in:
        fail(f"the bridge counted {ins['lost']} lost frames, {flushed_in} were flushed")
    if ins["receive_errors"] != CYCLES or sut["receive_errors"] != CYCLES:
        fail(f"receive_errors {ins['receive_errors']} / {sut['receive_errors']} for {CYCLES} downs")
    if ins["kernel_rx_dropped"] or sut["kernel_rx_dropped"] or ins["decode_errors"] or ins["repeated"]:
        fail(f"frames dropped or lost: {ins}")


if __name__ == "__main__":
    main()
