"""hilgate campaign with the system under test as the judge ([sut]): the bench runs live in real time on
virtual ARINC-429 buses, a small SUT process (sut_monitor.py) reads the stream hilgate republishes and sets
the SSM of its status label 270 to failure warning 0.3 s after the altitude goes NCD. The campaign measures
that reaction per cell. A SUT that never reacts fails the cells ("the SUT did not react"), one that always
flags fails them with a false alarm, a silent one is a rig error; Ctrl-C inside a live cell stops the
campaign and --resume runs what is left. A SUT on MQTT (sut_mqtt.py) follows the health the cells publish to
a real mosquitto broker and raises its alarm topic; with the broker down the cells are rig errors. The bench and the campaign are the shipped examples
(examples/sut-bench.toml, campaign-sut.toml). JUnit read by Debian's python3-junitparser."""
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

from junitparser import JUnitXml, Error, Failure
from testlib import free_port, wait_for

HILGATE = os.environ["HILGATE"]
SUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sut_monitor.py")
DELAY_S = 0.3

EXAMPLES = os.path.join(os.environ["HILGATE_SOURCE_DIR"], "examples")


def example(name, d, **replace):
    """A shipped example with its ptys in the test's own directory."""
    text = open(os.path.join(EXAMPLES, name)).read().replace("/tmp/hilgate-sut", d)
    for old, new in replace.items():
        text = text.replace(old, new)
    return text


class Sut:
    """A SUT process in a session of its own: killed with whatever it started (sut_mqtt.py's mosquitto_sub)."""

    def __init__(self, *args):
        self.p = subprocess.Popen([sys.executable, *args], start_new_session=True)

    def __enter__(self):
        return self

    def __exit__(self, *_):
        os.killpg(self.p.pid, signal.SIGKILL)
        self.p.wait()


def pty_sut(d, mode):
    return Sut(SUT, f"{d}/sut-in", f"{d}/sut-out", mode, str(DELAY_S))


def campaign(d, name, *args):
    out = os.path.join(d, name)
    p = subprocess.run([HILGATE, "campaign", os.path.join(d, name + ".toml"), "--out", out, "--no-progress", *args],
                       capture_output=True, text=True, timeout=240)
    return p.returncode, p.stdout + p.stderr, out


def junit(out):
    xml = JUnitXml.fromfile(os.path.join(out, "junit.xml"))
    return xml, [case for suite in xml for case in suite]


with tempfile.TemporaryDirectory(prefix="hilgate-sut-") as d:
    for name in ("sut-icd.toml", "sut-bench.toml"):
        open(os.path.join(d, name), "w").write(example(name, d))
    open(os.path.join(d, "two.toml"), "w").write(example("campaign-sut.toml", d))
    open(os.path.join(d, "one.toml"), "w").write(example("campaign-sut.toml", d, **{"seeds = [1, 2]": "seeds = [1]"}))
    p = subprocess.run([HILGATE, "check", os.path.join(d, "two.toml")], capture_output=True, text=True)
    assert p.returncode == 0 and "OK: campaign" in p.stdout, p.stdout + p.stderr

    # A SUT that reacts: every cell passes, and its reaction comes after hilgate's own NCD, by the SUT's delay.
    with pty_sut(d, "react"):
        code, log, out = campaign(d, "two")
    assert code == 0, log
    assert "the system under test judges" in log, log
    xml, cases = junit(out)
    assert len(cases) == 2 and xml.failures == 0 and xml.errors == 0, log
    for case in cases:
        assert case.classname == "pressure_altitude.bias" and case.system_out, case
    cells = json.load(open(os.path.join(out, "campaign.json")))["cells"]
    for c in cells:
        assert c["verdict"] == "pass" and c["parameter"] == "sut_monitor", c
        own = float(re.search(r"hilgate FAILED pressure_altitude at ([0-9.]+) s", c["reasons"]).group(1))
        assert c["inject_s"] <= own < c["detected_s"], c  # hilgate marked it NCD; then the SUT reacted
        assert c["end_s"] < c["inject_s"] + 5, c           # the cell ended at the reaction, not the window
        print(f"seed {c['seed']}: hilgate FAILED {own - c['inject_s']:.2f} s after the injection, the SUT "
              f"reacted {c['ttd_s']:.2f} s after it ({c['detected_s'] - own:.2f} s after hilgate; its delay "
              f"{DELAY_S} s + its 50 ms send period)")

    # A SUT that never reacts fails the cell; one that always flags fails it with a false alarm.
    for mode, expect in (("never", "missed: the SUT did not react"), ("always", "false alarm")):
        with pty_sut(d, mode):
            code, log, out = campaign(d, "one")
        assert code == 1, log
        xml, cases = junit(out)
        assert xml.failures == 1, log
        results = [r for case in cases for r in case.result]
        assert len(results) == 1 and isinstance(results[0], Failure) and expect in results[0].message, results
        print(f"{mode}: {results[0].message}")

    # No SUT at all: a rig problem (<error>), not a failure of the SUT.
    code, log, out = campaign(d, "one")
    assert code == 1, log
    xml, cases = junit(out)
    results = [r for case in cases for r in case.result]
    assert xml.errors == 1 and isinstance(results[0], Error) and "the SUT said nothing" in results[0].message, log

    # Ctrl-C inside the first live cell: nothing judged, exit 1; --resume runs both cells.
    with pty_sut(d, "react"):
        out = os.path.join(d, "two")
        p = subprocess.Popen([HILGATE, "campaign", os.path.join(d, "two.toml"), "--out", out, "--no-progress"],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        time.sleep(2)
        p.send_signal(signal.SIGINT)
        log, _ = p.communicate(timeout=60)
        assert p.returncode == 1 and "interrupted" in log, log
        assert open(os.path.join(out, "cells.jsonl")).read() == "", "a cell stopped while it ran is not journaled"
        code, log, out = campaign(d, "two", "--resume")
    assert code == 0, log
    xml, cases = junit(out)
    assert len(cases) == 2 and xml.failures == 0 and xml.errors == 0, log

    # A SUT on MQTT: it reads the health the cell publishes to a real mosquitto broker and says so on its alarm
    # topic; the campaign reads that topic ([sut] topic). With the broker down, the cells are rig errors.
    port = free_port()
    open(os.path.join(d, "mosquitto.conf"), "w").write(f"listener {port} 127.0.0.1\nallow_anonymous true\n"
                                                      "persistence false\n")
    open(os.path.join(d, "mqtt-bench.toml"), "w").write(
        f'include = ["sut-bench.toml"]\n[mqtt]\nhost = "127.0.0.1"\nport = {port}\n')
    open(os.path.join(d, "mqtt.toml"), "w").write(example("campaign-sut.toml", d, **{
        "sut-bench.toml": "mqtt-bench.toml", "seeds = [1, 2]": "seeds = [1]",
        'parameter = "sut_monitor"': 'topic = "sut/alarm"', 'condition = "ssm == failure_warning"':
        'condition = "value > 0"'}))
    code, log, out = campaign(d, "mqtt")
    assert code == 1, log
    xml, cases = junit(out)
    results = [r for case in cases for r in case.result]
    assert xml.errors == 1 and f"the bench's broker 127.0.0.1:{port} was not reached" in results[0].message, log
    broker = subprocess.Popen(["mosquitto", "-c", os.path.join(d, "mosquitto.conf")], stderr=subprocess.DEVNULL)
    try:
        wait_for("the broker", lambda: subprocess.run(["mosquitto_pub", "-p", str(port), "-t", "probe", "-m", "x"],
                                                      stderr=subprocess.DEVNULL).returncode == 0)
        with Sut(os.path.join(os.path.dirname(SUT), "sut_mqtt.py"), str(port),
                 "hilgate/sut-bench/pressure_altitude/health", "sut/alarm", str(DELAY_S)):
            code, log, out = campaign(d, "mqtt")
    finally:
        broker.kill()
        broker.wait()
    assert code == 0, log
    assert "on MQTT topic sut/alarm" in log, log
    c = json.load(open(os.path.join(out, "campaign.json")))["cells"][0]
    own = float(re.search(r"hilgate FAILED pressure_altitude at ([0-9.]+) s", c["reasons"]).group(1))
    assert c["verdict"] == "pass" and c["parameter"] == "sut/alarm" and own < c["detected_s"], c
    print(f"MQTT: the SUT reacted {c['ttd_s']:.2f} s after the injection ({c['detected_s'] - own:.2f} s after "
          f"hilgate's FAILED; its delay {DELAY_S} s and two broker hops)")
print("campaign with the SUT as the judge: ok")
