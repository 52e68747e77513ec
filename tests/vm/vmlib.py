"""What the VM tests' Python halves share: a live run's status read off its control socket and polled until a
condition holds, and the integration tests' helpers (testlib: the COBS frames of ARINC-429 words) from beside
them. The guest sees the source tree at the host's path, so the import works in both halves."""
import json
import os
import socket
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
from testlib import a429_cobs_frame  # noqa: E402,F401  (re-exported for the VM tests)


def ctl_status(sock):
    """`hilgate ctl SOCK status`, parsed: the command, then the JSON until the run closes the connection."""
    s = socket.socket(socket.AF_UNIX)
    s.settimeout(10)
    s.connect(sock)
    s.sendall(b"status\n")
    data = b""
    while chunk := s.recv(65536):
        data += chunk
    s.close()
    return json.loads(data)


class RunWatch:
    """Polls read() of a live `hilgate run` until cond(value) holds and returns the value. The run exiting, or
    the deadline (it ends a hung run only, it measures nothing), is fail() with the end of the run's stderr; a
    status that cannot be read yet (the socket not up: OSError, ValueError) is read again."""

    def __init__(self, run, err_path, read, fail):
        self.run, self.err_path, self.read, self.fail = run, err_path, read, fail

    def until(self, what, cond, timeout_s=60):
        deadline = time.monotonic() + timeout_s
        while True:
            if self.run.poll() is not None:
                self.fail(f"hilgate run exited ({self.run.returncode}) waiting for {what}: "
                          f"{open(self.err_path).read()[-2000:]}")
            try:
                value = self.read()
                if cond(value):
                    return value
            except (OSError, ValueError):
                pass
            if time.monotonic() > deadline:
                self.fail(f"no {what} within {timeout_s} s")
            time.sleep(0.05)
