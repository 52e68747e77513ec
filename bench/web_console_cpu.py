"""The web console's own CPU on the demo bench at 20 Hz: the CPU time of hilgate's hg-web threads (the
server's pool and the stream producer) over a window, from /proc, with N stream clients reading. Reported,
never asserted. Usage: web_console_cpu.py HILGATE [CLIENTS...] (default 1 5); the demo bench runs on private
paths and free ports (tests/integration/demo_bench.py) at the demo's speed."""
import os, re, socket, subprocess, sys, tempfile, threading, time

src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
os.environ.setdefault("HILGATE_SOURCE_DIR", src)
sys.path.insert(0, os.path.join(src, "tests", "integration"))
from demo_bench import write_demo_bench

hilgate = sys.argv[1]
counts = [int(a) for a in sys.argv[2:]] or [1, 5]
tick = os.sysconf("SC_CLK_TCK")


def thread_cpu(pid, name):
    total = 0
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            with open(f"/proc/{pid}/task/{tid}/stat") as f:
                stat = f.read()
        except FileNotFoundError:
            continue
        comm = stat[stat.index("(") + 1:stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2:].split()
        if comm == name:
            total += int(fields[11]) + int(fields[12])
    return total / tick


def reader(port, stop, got):
    s = socket.create_connection(("127.0.0.1", port))
    s.sendall(f"GET /api/stream HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
    s.settimeout(0.2)
    while not stop.is_set():
        try:
            n = len(s.recv(65536))
        except socket.timeout:
            continue
        if not n:
            break
        got[0] += n
    s.close()


for n in counts:
    d = tempfile.mkdtemp(prefix="web-cpu-")
    bench = write_demo_bench(d)
    err = open(os.path.join(d, "err"), "w+")
    p = subprocess.Popen([hilgate, "run", bench, "--web", "127.0.0.1:0", "--no-status", "--no-record",
                          "--duration", "600"], stdout=subprocess.DEVNULL, stderr=err)
    port = None
    for _ in range(100):
        err.seek(0)
        m = re.search(r"web console: http://127\.0\.0\.1:(\d+)/", err.read())
        if m:
            port = int(m[1])
            break
        time.sleep(0.1)
    stop, got = threading.Event(), [0]
    readers = [threading.Thread(target=reader, args=(port, stop, got)) for _ in range(n)]
    for r in readers:
        r.start()
    time.sleep(5)  # the late joiners' history sent, the steady state
    c0, w0, a0, g0 = thread_cpu(p.pid, "hg-web"), time.monotonic(), thread_cpu(p.pid, "hilgate"), got[0]
    time.sleep(20)
    c1, w1, a1, g1 = thread_cpu(p.pid, "hg-web"), time.monotonic(), thread_cpu(p.pid, "hilgate"), got[0]
    stop.set()
    for r in readers:
        r.join()
    p.terminate()
    p.wait()
    print(f"{n} stream clients: hg-web threads {100 * (c1 - c0) / (w1 - w0):.2f} % of one core, "
          f"the frame path (hilgate thread) {100 * (a1 - a0) / (w1 - w0):.1f} %, "
          f"{(g1 - g0) / (w1 - w0) / 1024:.1f} KiB/s to the clients, over {w1 - w0:.0f} s")
