#!/usr/bin/env python3
"""Thread placement of `hilgate run` ([bench] frame_path_cpus, worker_cpus, frame_path_priority), read back from
/proc while the demo bench runs: the event loop on its CPU at SCHED_FIFO, every worker thread (recorder,
Modbus server and the poller the emulated device starts late, from the event loop) named hg-* on the worker
CPU at normal scheduling (the recorder's writer at SCHED_IDLE). A CPU this machine does not have and a
malformed list are refused with exit 2, before anything is opened."""
import os, signal, subprocess, sys, tempfile, time

from demo_bench import write_demo_bench

h = os.environ["HILGATE"]
cpus = sorted(os.sched_getaffinity(0))
frame_cpu, worker_cpu = cpus[0], cpus[-1]  # one CPU each (the same one on a single-CPU machine)
SCHED_OTHER, SCHED_FIFO, SCHED_IDLE = 0, 1, 5
EXPECTED = {"hg-record", "hg-modbus-tcp", "hg-modbus-poll"}  # worker threads the demo bench starts


def task(pid, tid):
    base = f"/proc/{pid}/task/{tid}"
    name = open(f"{base}/comm").read().strip()
    allowed = next(l.split(":")[1].strip() for l in open(f"{base}/status") if l.startswith("Cpus_allowed_list"))
    stat = open(f"{base}/stat").read()
    policy = int(stat[stat.rfind(")") + 2:].split()[38])  # field 41 of proc(5)
    return name, allowed, policy


def fail(message, out=""):
    print(out[-3000:])
    sys.exit("FAIL: " + message)


def run_placed(d, keys):
    """Runs the demo bench with `keys` until its workers are up, reads its threads back, stops it (SIGINT)."""
    p = subprocess.Popen([h, "run", write_demo_bench(d, keys), "--no-status", "--record", os.path.join(d, "run.db")],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    threads = {}
    for _ in range(60):  # the emulated Modbus device's poller starts once the first model values are in
        time.sleep(0.5)
        if p.poll() is not None:
            break
        threads = {tid: task(p.pid, tid) for tid in os.listdir(f"/proc/{p.pid}/task")}
        if EXPECTED <= {name for name, _, _ in threads.values()}:
            break
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    return p, out, threads


with tempfile.TemporaryDirectory(dir=os.environ.get("HILGATE_BUILD_DIR")) as d:
    # 1. placed: read every thread back while it runs
    placement = f'frame_path_cpus = "{frame_cpu}"\nworker_cpus = "{worker_cpu}"\n'
    fifo = True
    p, out, threads = run_placed(d, placement + "frame_path_priority = 10\n")
    if p.returncode == 2 and "not permitted" in out:  # SCHED_FIFO needs CAP_SYS_NICE: refused and said so
        if "frame_path_priority: SCHED_FIFO 10 is not permitted" not in out:
            fail("a refused SCHED_FIFO is not a clear error", out)
        print("no CAP_SYS_NICE: SCHED_FIFO refused with a clear error; placement checked without it")
        fifo = False
        p, out, threads = run_placed(d, placement)
    if p.returncode != 0 or not threads:
        fail(f"exit {p.returncode}", out)
    said = f"threads: frame path on CPU {frame_cpu}" + (" at SCHED_FIFO 10" if fifo else "") + f", workers on CPU {worker_cpu}"
    if said not in out:
        fail(f"the start-up lines do not say '{said}'", out)
    for tid, (name, allowed, policy) in sorted(threads.items()):
        print(f"  {tid} {name:16} CPUs {allowed:6} policy {policy}")
    main = threads[str(p.pid)]
    if main[1] != str(frame_cpu) or main[2] != (SCHED_FIFO if fifo else SCHED_OTHER):
        fail(f"the event loop runs on CPUs {main[1]} at policy {main[2]}, not CPU {frame_cpu} (FIFO: {fifo})", out)
    others = [t for tid, t in threads.items() if tid != str(p.pid)]
    names = sorted(name for name, _, _ in others)
    for name in sorted(EXPECTED):
        if name not in names:
            fail(f"no {name} thread among {names}", out)
    unnamed = [name for name in names if not name.startswith("hg-")]
    if unnamed:
        fail(f"threads without an hg- name: {unnamed}", out)
    for name, allowed, policy in others:
        if allowed != str(worker_cpu):
            fail(f"{name} runs on CPUs {allowed}, not the worker CPU {worker_cpu}", out)
        want = SCHED_IDLE if name == "hg-record" else SCHED_OTHER
        if policy not in (want, SCHED_OTHER):  # the writer leaves SCHED_IDLE while its queues fill
            fail(f"{name} runs at policy {policy}: the frame path's SCHED_FIFO leaked into it", out)
    print(f"placed: event loop on CPU {frame_cpu} (SCHED_FIFO: {fifo}), {len(others)} worker threads on CPU {worker_cpu}")

    # 2. refused before anything opens: a CPU not here, a malformed list (at its line)
    for keys, want in ((f'worker_cpus = "{os.cpu_count() + 7}"\n', "[bench] worker_cpus: CPU"),
                       ('frame_path_cpus = "3-1"\n', "frame_path_cpus': '3-1' is not a CPU"),
                       ("frame_path_cpus = 0\n", "'frame_path_cpus' is a CPU list in quotes"),
                       ("frame_path_priority = 100\n", "frame_path_priority must be 0..99")):
        r = subprocess.run([h, "run", write_demo_bench(d, keys), "--no-status", "--no-record", "--duration", "1"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
        if r.returncode != 2 or want not in r.stdout:
            fail(f"{keys.strip()}: exit {r.returncode}, wanted exit 2 and '{want}'", r.stdout)
        print(f"refused: {r.stdout.strip().splitlines()[-1]}")
