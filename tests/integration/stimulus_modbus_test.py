#!/usr/bin/env python3
"""hilgate's stimulus driver over Modbus TCP against an independent pressure controller played by pymodbus
(tests/integration/modbus_pressure_controller.py, no code shared with hilgate), on the shipped profile
modbus-pressure-controller: the start-up writes (alarm word cleared, rate, control on), set-points that follow
the truth's static pressure written and read back, readbacks as truth, the status bit as the settle flag, the
safe state (control off, vent) at the end; a controller that refuses set-points (exception responses: counted,
the device stays up); and a controller killed with SIGKILL and restarted (FAILED, reconnected, running again)."""
import json, os, re, signal, struct, subprocess, sys, tempfile, time

from testlib import wait_for

h, src = os.environ["HILGATE"], os.environ["HILGATE_SOURCE_DIR"]
controller_py = os.path.join(src, "tests/integration/modbus_pressure_controller.py")


def fail(msg, *files):
    for f in files:
        if os.path.exists(f):
            print(f"== {f}\n" + open(f, errors="replace").read()[-3000:])
    sys.exit("FAIL: " + msg)


def start_controller(d, name, port=0, *extra):
    ready, log = os.path.join(d, name + ".ready"), os.path.join(d, name + ".log")
    if os.path.exists(ready):
        os.remove(ready)
    p = subprocess.Popen(["/usr/bin/python3", controller_py, "--port", str(port), "--log", log, "--ready-file", ready,
                          *extra], stderr=subprocess.DEVNULL)
    port = wait_for(name + " to listen", lambda: os.path.exists(ready) and open(ready).read().strip())
    return p, int(port), log


def bench(d, name, port, duration):
    """The closed-loop example with its test set replaced by the Modbus controller, at speed 1."""
    text = open(os.path.join(src, "examples/closed-loop.toml")).read()
    stimulus = f"""[[stimulus]]
name = "ppc"
profile = "modbus-pressure-controller"
tcp = "127.0.0.1:{port}"
rate_hz = 10
reconnect_max_s = 0.5
[stimulus.quantity.static_pressure]  # follows truth.static_pressure_pa
rate = 20                            # mbar/s
tolerance = 0.5                      # hPa
dwell_s = 0.5
max_wait_s = 20
feeds = ["pressure_altitude"]

"""
    text = re.sub(r"\[\[stimulus\]\].*?(?=\n\[\[bus\]\])", stimulus, text, flags=re.S)
    text = text.replace("/tmp/hilgate-demo/cl-adc", os.path.join(d, name + "-adc"))
    text = text.replace("/tmp/hilgate-demo/closed-loop.sock", os.path.join(d, name + ".sock"))
    text = re.sub(r"(?m)^speed = .*$", "speed = 1", text)
    text = re.sub(r"(?m)^duration_s = 240", f"duration_s = {duration}", text)
    path = os.path.join(d, name + ".toml")
    open(path, "w").write(text)
    return path


def run_with_status(d, name, toml, after):
    """The run in the background and its control socket's status `after` seconds in; returns (status, output)."""
    out = os.path.join(d, name + ".out")
    with open(out, "w") as o:
        p = subprocess.Popen([h, "run", toml, "--no-status", "--no-record"], stdout=o, stderr=subprocess.STDOUT)
        time.sleep(after)
        status = subprocess.run([h, "ctl", os.path.join(d, name + ".sock"), "status"], capture_output=True, text=True)
        if status.returncode != 0:
            p.kill()
            fail(f"{name}: ctl status: {status.stderr}", out)
        p.wait(timeout=120)
    return json.loads(status.stdout)["stimuli"][0], open(out).read(), out


def writes(log, table, address):
    return [eval(m.group(1)) for m in re.finditer(rf"(?m)^WRITE {table} {address} (\[.*\])$", open(log).read())]


def f32(words):
    return struct.unpack(">f", struct.pack(">HH", *words))[0]


with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    # 1. A clean run.
    ctl, port, log = start_controller(d, "clean")
    toml = bench(d, "clean", port, 10)
    check = subprocess.run([h, "check", toml], capture_output=True, text=True)
    if check.returncode != 0:
        fail("check: " + check.stdout + check.stderr)
    s, out, out_file = run_with_status(d, "clean", toml, 6)
    ctl.kill()
    if s["name"] != "ppc" or s["state"] != "running" or s["cycles"] < 20:
        fail(f"clean: status {s}", out_file, log)
    if s["no_answer"] or s["garbage"] or s["device_errors"] or s["mismatches"] or s["failures"]:
        fail(f"clean: errors counted {s}", out_file, log)
    q = s["quantities"][0]
    if q["name"] != "static_pressure" or q["readbacks"] < 20:
        fail(f"clean: quantity {q}", out_file)
    # On the ground, taxiing: the controller holds the field's static pressure, and its reading is the truth.
    field_hpa = q["commanded_si"] / 100
    if not 900 < field_hpa < 1050 or abs(q["actual_si"] - q["commanded_si"]) > 50:
        fail(f"clean: commanded {q['commanded_si']} Pa, actual {q['actual_si']} Pa", out_file)
    setpoints = [f32(w) for w in writes(log, "holding", 0)]
    if len(setpoints) < 20 or any(abs(v - field_hpa) > 2 for v in setpoints):
        fail(f"clean: {len(setpoints)} set-points written: {setpoints[:5]}", log)
    if [f32(w) for w in writes(log, "holding", 2)] != [20.0]:
        fail("clean: the rate was not written once as 20 mbar/s", log)
    if writes(log, "holding", 10) != [[0]]:
        fail("clean: the alarm word was not cleared once (init)", log)
    coils = re.findall(r"(?m)^WRITE coil (\d) \[(\w+)\]$", open(log).read())
    if coils[0] != ("0", "True") or coils[-2:] != [("0", "False"), ("1", "True")]:
        fail(f"clean: control on first, then control off and vent last: {coils}", log)
    if "stimulus ppc: safe state sent (coil:0 = 0; coil:1 = 1)" not in out:
        fail("clean: the safe state was not reported", out_file)
    print(f"clean: {s['cycles']} cycles, {len(setpoints)} set-points written and read back, safe state last")

    # 2. Set-points refused with exception responses: counted, the device stays up and is read.
    ctl, port, log = start_controller(d, "refuse", 0, "--refuse-after", "10")
    s, out, out_file = run_with_status(d, "refuse", bench(d, "refuse", port, 8), 6)
    ctl.kill()
    if s["device_errors"] < 10 or s["state"] != "running" or s["failures"] != 0:
        fail(f"refuse: {s}", out_file, log)
    if s["quantities"][0]["readbacks"] < 20:
        fail(f"refuse: the device was no longer read {s}", out_file)
    print(f"refuse: {s['device_errors']} set-points refused and counted, still running")

    # 3. The controller killed mid-run and restarted on its port: FAILED, reconnected, running again.
    ctl, port, log = start_controller(d, "drop")
    toml = bench(d, "drop", port, 14)
    out = os.path.join(d, "drop.out")
    with open(out, "w") as o:
        run = subprocess.Popen([h, "run", toml, "--no-status", "--no-record"], stdout=o, stderr=subprocess.STDOUT)
        time.sleep(3)
        ctl.send_signal(signal.SIGKILL)
        ctl.wait()
        wait_for("the run to see the controller gone", lambda: "stimulus ppc: FAILED" in open(out).read(), 30)
        ctl, _, _ = start_controller(d, "drop", port)

        def running_again():
            r = subprocess.run([h, "ctl", os.path.join(d, "drop.sock"), "status"], capture_output=True, text=True)
            st = json.loads(r.stdout)["stimuli"][0] if r.returncode == 0 else {}
            return st if st.get("state") == "running" and st.get("reconnects", 0) >= 1 else None

        s = wait_for("the device running again after a reconnect", running_again, 30)
        run.wait(timeout=120)
    ctl.kill()
    if s["failures"] < 1 or s["link_errors"] + s["no_answer"] < 1:
        fail(f"drop: {s}", out, log)
    if len(re.findall(r"(?m)^WRITE coil 0 \[True\]$", open(log).read())) < 2:
        fail("drop: control was not switched on again after the reconnect", log)
    print(f"drop: FAILED once, {s['reconnects']} reconnects, running again")
print("stimulus_modbus_test: all cases passed")
