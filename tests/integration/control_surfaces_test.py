#!/usr/bin/env python3
"""The control surfaces of a running bench. The control socket is mode 0660 and owned by the user that runs
hilgate: a process of another user outside its group is refused (EACCES), one in its group gets a status.
The Modbus TCP servers (the republishing server and the emulated device's) listen on loopback unless the
configuration says otherwise, and on the configured address when it does. Switching users needs root (or
sudo -n): without it the test fails, it does not skip."""
import grp, json, os, pwd, re, shutil, signal, subprocess, sys, tempfile, time

from demo_bench import write_demo_bench

h = os.environ["HILGATE"]
OTHER = pwd.getpwnam("nobody").pw_uid


def fail(msg, out=""):
    print(out[-3000:])
    sys.exit("FAIL: " + msg)


def as_user(uid, gid, argv):
    """argv run as uid:gid with no supplementary groups."""
    prefix = [] if os.geteuid() == 0 else ["sudo", "-n"]
    if prefix and shutil.which("sudo") is None:
        fail("switching users needs root or sudo -n")
    return subprocess.run(prefix + ["setpriv", f"--reuid={uid}", f"--regid={gid}", "--clear-groups"] + argv,
                          capture_output=True, text=True)


CONNECT = "import socket, sys\ns = socket.socket(socket.AF_UNIX)\ntry:\n    s.connect(sys.argv[1])\n" \
          "except PermissionError:\n    sys.exit(13)\ns.sendall(b'status\\n')\nprint(s.makefile().readline())"


def listeners(pid):
    """The TCP addresses `pid` listens on."""
    out = subprocess.run(["ss", "-H", "-l", "-t", "-n", "-p"], capture_output=True, text=True, check=True).stdout
    return [line.split()[3] for line in out.splitlines() if f"pid={pid}," in line]


def start(d, bench_text):
    path = os.path.join(d, "bench.toml")
    with open(path, "w") as f:
        f.write(bench_text)
    p = subprocess.Popen([h, "run", path, "--no-status", "--no-record", "--duration", "600"],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    sock = os.path.join(d, "control.sock")
    deadline = time.monotonic() + 60  # ends a hung start only
    while time.monotonic() < deadline and not (os.path.exists(sock) and len(listeners(p.pid)) >= 2):
        if p.poll() is not None:
            fail(f"hilgate run exited {p.returncode}", p.stdout.read())
        time.sleep(0.1)
    return p, sock


def stop(p):
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=120)
    if p.returncode != 0:
        fail(f"hilgate run exited {p.returncode}", out)


# Under /tmp, not the build tree: the other user must reach the socket (a clone under a 0700 home would
# refuse it by the directory's mode), so that only the socket's own mode can refuse it.
with tempfile.TemporaryDirectory(prefix="hilgate-control-") as d:
    os.chmod(d, 0o755)
    text = open(write_demo_bench(d)).read()
    default_bind = re.sub(r'(?m)^bind = "127\.0\.0\.1"\n', "", text)  # the server's address left to the default
    if default_bind == text:
        fail("the demo bench no longer sets the Modbus server's bind address")
    p, sock = start(d, default_bind)
    try:
        st = os.stat(sock)
        if st.st_mode & 0o777 != 0o660:
            fail(f"control socket mode {oct(st.st_mode & 0o777)}, not 0660")
        if st.st_uid != os.geteuid():
            fail(f"control socket owned by uid {st.st_uid}, not {os.geteuid()}")
        other = as_user(OTHER, grp.getgrnam("nogroup").gr_gid, ["/usr/bin/python3", "-c", CONNECT, sock])
        if other.returncode != 13:
            fail(f"another user was not refused (exit {other.returncode}): {other.stdout} {other.stderr}")
        member = as_user(OTHER, st.st_gid, ["/usr/bin/python3", "-c", CONNECT, sock])
        if member.returncode != 0 or not json.loads(member.stdout).get("ok"):
            fail(f"a member of the socket's group got no status (exit {member.returncode}): {member.stderr}")
        addresses = listeners(p.pid)
        if len(addresses) < 2 or not all(a.startswith("127.0.0.1:") for a in addresses):
            fail(f"Modbus servers listen on {addresses}, not only on loopback")
        print(f"control socket 0660, other user refused, group member served; default listeners {addresses}")
    finally:
        stop(p)

    os.unlink(os.path.join(d, "bench.toml"))
    p, sock = start(d, text.replace('bind = "127.0.0.1"', 'bind = "0.0.0.0"', 1))
    try:
        addresses = listeners(p.pid)
        if not any(a.startswith("0.0.0.0:") for a in addresses):
            fail(f"bind = \"0.0.0.0\" configured, but the listeners are {addresses}")
        print(f"configured bind 0.0.0.0: listeners {addresses}")
    finally:
        stop(p)
