"""hilgate campaign end to end: the example campaign on the demo bench (5 fault types x 3 magnitudes x 3
seeds + one minimum-detectable search), its JUnit read by a real consumer (Debian's python3-junitparser):
counts, names, no failures; JSON and SQLite with every cell; a cell whose acceptance cannot be met fails with
its message (exit 1); a bad campaign file is exit 2 at file:line; Ctrl-C writes what is done, --resume
continues, and a terminal shows a progress bar with an ETA."""
import json
import os
import select
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time

from junitparser import JUnitXml, Failure, Skipped, Error

HILGATE = os.environ["HILGATE"]
SOURCE = os.environ["HILGATE_SOURCE_DIR"]
EXAMPLE = os.path.join(SOURCE, "examples", "campaign.toml")


def run(*args):
    p = subprocess.run([HILGATE, *args], capture_output=True, text=True, timeout=280)
    return p.returncode, p.stdout + p.stderr


def cases(path):
    xml = JUnitXml.fromfile(path)
    return xml, [(suite.name, case) for suite in xml for case in suite]


def example(tmp):
    code, out = run("check", EXAMPLE)
    assert code == 0 and "OK: campaign" in out, out
    code, out = run("campaign", EXAMPLE, "--out", tmp, "-j", "2", "--no-progress")
    assert code == 0, out
    xml, all_cases = cases(os.path.join(tmp, "junit.xml"))
    assert len(all_cases) == 46, len(all_cases)  # 45 cells and the search
    keys = {(c.classname, c.name) for _, c in all_cases}
    assert len(keys) == 46, "classname + name are unique"
    assert ("baro_altitude.drift", "rate=8.0 start=160.0 seed=2") in keys, sorted(keys)[:5]
    assert ("heading.ssm", "ssm=0 start=440.0 seed=1") in keys
    suites = {s for s, _ in all_cases}
    assert suites == {"baro_altitude", "doppler_ground_speed", "heading", "true_airspeed", "radio_height"}, suites
    for _, c in all_cases:
        assert not c.result, (c.classname, c.name, [r.message for r in c.result])
        assert c.system_out and "detected" in c.system_out
    assert xml.failures == 0 and xml.errors == 0
    data = json.load(open(os.path.join(tmp, "campaign.json")))
    assert len(data["cells"]) == 45 and len(data["rows"]) == 15
    assert data["searches"][0]["min_detectable"] is not None
    db = sqlite3.connect(os.path.join(tmp, "campaign.db"))
    assert db.execute("SELECT count(*) FROM cells").fetchone()[0] == 45
    assert db.execute("SELECT count(*) FROM rows WHERE p_detect = 1.0").fetchone()[0] == 15
    html = open(os.path.join(tmp, "coverage.html")).read()
    assert "P_D" in html and "Minimum detectable" in html
    print(out)


def unmet(tmp):
    path = os.path.join(tmp, "unmet.toml")
    with open(path, "w") as f:
        f.write(f'include = ["{os.path.join(SOURCE, "examples", "demo.toml")}"]\n'
                '[campaign]\nseeds = [1]\nduration_s = 260\n'
                '[[matrix]]\ntarget = "baro.altitude_m"\ntype = "drift"\nmagnitudes = [5.0]\n'
                'start_s = [160]\nacceptance = { max_ttd_s = 0.5 }\n')
    code, out = run("campaign", path, "--out", os.path.join(tmp, "unmet"), "--no-progress")
    assert code == 1, out
    _, all_cases = cases(os.path.join(tmp, "unmet", "junit.xml"))
    assert len(all_cases) == 1
    (result,) = all_cases[0][1].result
    assert isinstance(result, Failure), result
    assert result.message.startswith("late: detected ") and result.message.endswith("allowed 0.5 s"), result.message

    bad = os.path.join(tmp, "bad.toml")
    with open(bad, "w") as f:
        f.write(f'include = ["{os.path.join(SOURCE, "examples", "demo.toml")}"]\n'
                '[campaign]\n[[matrix]]\ntarget = "baro.altitude_m"\ntype = "drift"\nstart_s = 10\n')
    code, out = run("campaign", bad)
    assert code == 2 and f"{bad}:3: a drift row needs magnitudes" in out, out
    code, out = run("check", bad)
    assert code == 2 and f"{bad}:3:" in out, out


def interrupted_and_resumed(tmp):
    """Ctrl-C (SIGINT) after a few cells writes what is done and exits 1 saying so; --resume judges only the
    cells the journal does not hold and ends with the whole campaign. On a terminal the progress bar has an
    ETA."""
    out = os.path.join(tmp, "interrupted")
    journal = os.path.join(out, "cells.jsonl")
    master, slave = os.openpty()  # stderr on a terminal: the progress bar is drawn
    p = subprocess.Popen([HILGATE, "campaign", EXAMPLE, "--out", out, "-j", "1"], stdout=subprocess.PIPE,
                         stderr=slave, text=True)
    os.close(slave)
    bar = b""
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            bar += os.read(master, 4096)
        if os.path.exists(journal) and sum(1 for _ in open(journal)) >= 3:
            break
    p.send_signal(signal.SIGINT)
    stdout, _ = p.communicate(timeout=120)
    while select.select([master], [], [], 0.1)[0]:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        bar += chunk
    os.close(master)
    done = sum(1 for _ in open(journal))
    assert p.returncode == 1 and "interrupted: --resume continues" in stdout, (p.returncode, stdout)
    assert 3 <= done < 45, done
    assert b"ETA" in bar and b"cells" in bar, bar[-300:]
    _, partial = cases(os.path.join(out, "junit.xml"))
    assert len(partial) >= done, (len(partial), done)
    code, text = run("campaign", EXAMPLE, "--out", out, "-j", "2", "--resume", "--no-progress")
    assert code == 0, text
    ids = [json.loads(line)["id"] for line in open(journal)]
    judged_again = len(ids) - done
    _, all_cases = cases(os.path.join(out, "junit.xml"))
    assert len(all_cases) == 46 and not any(c.result for _, c in all_cases), len(all_cases)
    # The resumed run judged the rest only: together the two journals hold each cell (and search probe) of an
    # uninterrupted run once.
    full = sorted(json.loads(line)["id"] for line in open(os.path.join(tmp, "cells.jsonl")))
    assert sorted(ids) == full, (len(ids), len(full))
    print(f"interrupted after {done} cells, resumed: {judged_again} more judged, 46 test cases passed")


with tempfile.TemporaryDirectory() as tmp:
    unmet(tmp)
    example(tmp)
    interrupted_and_resumed(tmp)
print("campaign: OK")
