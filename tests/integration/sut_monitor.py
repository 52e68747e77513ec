"""A small system under test for the SUT-judged campaign: a monitor that reads the ARINC-429 stream hilgate
republishes (COBS on a pty) and reports on its own output bus (COBS on the pty hilgate reads it from) a
discrete status word, label 270, every 50 ms: SSM normal while label 203 is valid, SSM failure warning from
DELAY seconds after label 203 goes NCD (or failure warning). Written from the ARINC-429 documents with the
test helpers, no hilgate code. Each campaign cell makes the buses anew: a closed pty is reopened, and a new
cell starts clean.

Usage: sut_monitor.py IN_PTY OUT_PTY MODE DELAY_S     MODE: react | never (nothing ever flagged) | always"""
import os
import select
import sys
import termios
import time
import tty

from testlib import A429CobsReader, a429_cobs_frame, a429_label, a429_word

IN, OUT, MODE, DELAY = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
NORMAL_DISCRETE, FAILURE_WARNING_DISCRETE = 0, 3  # the discrete encoding's SSM codes
BNR_NORMAL = 3


def open_pair():
    while True:
        fds = []
        try:
            for path, flags in ((IN, os.O_RDONLY), (OUT, os.O_WRONLY)):
                fds.append(os.open(path, flags | os.O_NOCTTY | os.O_NONBLOCK))
                tty.setraw(fds[-1], termios.TCSANOW)
            return fds
        except OSError:  # not there yet, or the pty of the cell before
            for fd in fds:
                os.close(fd)
            time.sleep(0.05)


def serve():
    fin, fout = open_pair()
    reader, invalid_since, next_send = A429CobsReader(), None, 0.0
    t0 = time.monotonic()
    try:
        while True:
            ready, _, _ = select.select([fin], [], [], 0.01)
            if ready:
                data = os.read(fin, 4096)
                if not data:
                    return
                for w in reader.feed(data):
                    if a429_label(w) != 0o203:
                        continue
                    valid = (w >> 29) & 3 == BNR_NORMAL
                    if not valid and invalid_since is None:
                        invalid_since = time.monotonic()
            now = time.monotonic()
            if now >= next_send:
                next_send = now + 0.05
                flagged = MODE == "always" or (
                    MODE == "react" and invalid_since is not None and now - invalid_since >= DELAY)
                ssm = FAILURE_WARNING_DISCRETE if flagged else NORMAL_DISCRETE
                os.write(fout, a429_cobs_frame(a429_word(0o270, 0, ssm), int((now - t0) * 1e6)))
    except OSError:  # hilgate ended the cell: its ptys are gone
        return
    finally:
        os.close(fin)
        os.close(fout)


while True:
    serve()
    time.sleep(0.05)
