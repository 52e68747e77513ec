#!/usr/bin/python3
"""An independent SCPI peer for hilgate's stimulus driver tests: a Druck ADTS 405-style pitot-static test set.

Python 3.11 standard library only, no hilgate code. usage:
  scpi_instrument.py (--tcp PORT | --serial PATH [--baud 9600]) [--ready-file FILE] [--log FILE]
      [--terminator cr|lf|crlf] [--echo-header] [--ground-ft 0] [--noise-ft 0.5] [--noise-kt 0.05] [--seed N]
      [--mute-after N] [--garbage-after N] [--drop-after N [--drop-every]] [--leak FT_PER_S] [--stuck]
      [--error-on PREFIX]...
--tcp listens on 127.0.0.1 (0 = a free port), one client at a time, the next accepted once it disconnects.
--serial opens an existing tty/pty in raw mode (e.g. one end of `socat -d -d pty,raw,echo=0,link=/tmp/sa
pty,raw,echo=0,link=/tmp/sb`) and reopens the path after EOF/EIO. --ready-file gets the port (serial: "ok") once up,
via FILE.tmp + rename. SIGTERM/SIGINT exit 0.
Input ends with CR, LF or CRLF; `;` separates commands, whose replies are joined by `;` on one line. Headers are
case-insensitive, a leading `:` and long forms (SOURce:PRESsure...) are accepted. Log (stderr and --log, appended):
  <local ISO time> RX #<n> <command as received>     one per ';'-command, n counts from 1 since start
  <local ISO time> TX <reply line>                    MUTED #<n> <reply> for a reply --mute-after suppressed
  <local ISO time> -- <event>                         listening, client connected/disconnected, drop, signal
Commands (ALT ft, CAS kt, rates per minute, values printed %.2f): *IDN? *RST *CLS *OPC? SYST:ERR?
  SOUR:STAT ON|OFF|HOLD (also 1|0)  SOUR:STAT?  SOUR:PRES ALT|CAS,<v>  SOUR:PRES? ALT|CAS  SOUR:RATE ALT|CAS,<v>
  SOUR:RATE? ALT|CAS  MEAS:PRES? ALT|CAS  STAT:OPER:COND?  SOUR:GTGR  SOUR:GTGR?
--echo-header prefixes value queries (SOUR:*?, MEAS:PRES?, STAT:OPER:COND?) as `MEAS:PRES ALT,12.34`, `SOUR:STAT ON`.
STAT:OPER:COND? = 2 (ALT at set-point) + 4 (at ground) + 16 (CAS at set-point). At set-point: control mode and
|actual - target| <= 10 ft / 1 kt for 0.5 s without a break (a changed target restarts it). At ground (also
SOUR:GTGR?): actual ALT within 10 ft of --ground-ft and CAS within 1 kt of 0, in any mode.
Fault switches count every ';'-command received since start (sets, queries and bad ones alike):
  --mute-after N: commands after the Nth are still executed and logged but never answered.
  --garbage-after N: a reply line holding a reply to a command after the Nth is `#@!garbage`.
  --drop-after N: the connection is closed right after answering the line in which the Nth command (counted since
  the last drop) arrived; once only, or every N commands with --drop-every. No effect on --serial.
  --error-on PREFIX: a known command (query too) whose short header starts with PREFIX is executed and then pushes
  -200,"Execution error". --leak: ALT actual climbs FT_PER_S on top of the controller in control mode. --stuck:
  actual values never move.
"""
import argparse
import collections
import datetime
import math
import os
import random
import select
import signal
import socket
import sys
import termios
import threading
import time
import tty

IDN = "PYTEST,ADTS405-SIM,0001,1.0"
AXES = ("ALT", "CAS")
LIMITS = {"ALT": (-3000.0, 60000.0), "CAS": (0.0, 650.0)}
RATE_DEFAULT = {"ALT": 6000.0, "CAS": 300.0}
RATE_MAX = {"ALT": 100000.0, "CAS": 2000.0}
TOL = {"ALT": 10.0, "CAS": 1.0}
TAU, DWELL, QUEUE_MAX = 0.2, 0.5, 10
LONG = {"SOURCE": "SOUR", "PRESSURE": "PRES", "MEASURE": "MEAS", "SYSTEM": "SYST", "ERROR": "ERR",
        "STATUS": "STAT", "STATE": "STAT", "OPERATION": "OPER", "CONDITION": "COND"}
VALUE_QUERIES = {"SOUR:STAT?", "SOUR:PRES?", "SOUR:RATE?", "MEAS:PRES?", "STAT:OPER:COND?", "SOUR:GTGR?"}


class ScpiError(Exception):
    """args: (code, text) to push on the error queue."""


BAD_DATA = (-104, "Data type error")


def fmt(v):
    s = f"{v:.2f}"
    return "0.00" if s == "-0.00" else s


def make_log(path):
    """A log(msg) writing `<local ISO time> msg` to stderr and (appending) to path, flushed per line."""
    files, lock = [sys.stderr] + ([open(path, "a", encoding="utf-8")] if path else []), threading.Lock()

    def log(msg):
        with lock:
            for f in files:
                f.write(f"{datetime.datetime.now().isoformat(timespec='milliseconds')} {msg}\n")
                f.flush()
    return log


class Instrument:
    """Instrument state and the command interpreter; every public method runs under self.lock."""

    def __init__(self, args):
        self.args, self.lock = args, threading.Lock()
        self.rng = random.Random(args.seed)
        self.errors = collections.deque()
        self.mode = "OFF"
        self.actual = {"ALT": 0.0, "CAS": 0.0}
        self.target = dict(self.actual)
        self.rate = dict(RATE_DEFAULT)
        self.since = {"ALT": None, "CAS": None}  # when the axis last entered tolerance (control mode only)
        self.last = time.monotonic()

    def push(self, code, text):
        if len(self.errors) < QUEUE_MAX:
            self.errors.append(f'{code},"{text}"')
        else:
            self.errors[-1] = '-350,"Queue overflow"'

    def update(self):
        now = time.monotonic()
        dt, self.last = now - self.last, now
        if self.mode == "ON" and not self.args.stuck:
            for ax in AXES:
                err = self.target[ax] - self.actual[ax]
                # slew-limited far away, first-order lag (tau) within rate*tau of the target: monotonic, no overshoot
                step = min(self.rate[ax] / 60.0 * dt, abs(err) * (1.0 - math.exp(-dt / TAU)))
                self.actual[ax] += math.copysign(step, err)
            self.actual["ALT"] += self.args.leak * dt
        for ax in AXES:
            inside = self.mode == "ON" and abs(self.actual[ax] - self.target[ax]) <= TOL[ax]
            self.since[ax] = (self.since[ax] or now) if inside else None

    def at_setpoint(self, ax):
        return self.since[ax] is not None and time.monotonic() - self.since[ax] >= DWELL

    def at_ground(self):
        return (abs(self.actual["ALT"] - self.args.ground_ft) <= TOL["ALT"]
                and abs(self.actual["CAS"]) <= TOL["CAS"])

    def set_target(self, ax, v):
        if v != self.target[ax]:
            self.since[ax] = None  # a new set-point restarts the 0.5 s dwell
        self.target[ax] = v

    def reset(self):
        self.mode, self.target, self.rate = "OFF", dict(self.actual), dict(RATE_DEFAULT)
        self.since = {"ALT": None, "CAS": None}
        self.errors.clear()

    @staticmethod
    def axis(params, n):
        if len(params) != n or params[0].strip().upper() not in AXES:
            raise ScpiError(*BAD_DATA)
        return params[0].strip().upper()

    @staticmethod
    def number(text):
        try:
            v = float(text)
        except ValueError:
            raise ScpiError(*BAD_DATA) from None
        if not math.isfinite(v):
            raise ScpiError(*BAD_DATA)
        return v

    def execute(self, raw):
        """Runs one command; returns its reply text (queries) or None."""
        head, rest = (raw.lstrip(":").split(None, 1) + [""])[:2]
        query = head.endswith("?")
        words = [w.upper() for w in head.rstrip("?").split(":")]
        header = ":".join(LONG.get(w, w) for w in words) + ("?" if query else "")
        params = rest.split(",") if rest.strip() else []
        self.update()
        fn = COMMANDS.get(header)
        if fn is None:
            self.push(-113, "Undefined header")
            return None
        reply = None
        try:
            reply = fn(self, params)
        except ScpiError as e:
            self.push(*e.args)
        if any(header.startswith(p) for p in self.args.error_on):
            self.push(-200, "Execution error")
        if reply is not None and self.args.echo_header and header in VALUE_QUERIES:
            echo_arg = params[0].strip().upper() + "," if params else ""
            reply = f"{header.rstrip('?')} {echo_arg}{reply}"
        return reply

    def cmd_stat(self, p):
        modes = {"ON": "ON", "1": "ON", "OFF": "OFF", "0": "OFF", "HOLD": "HOLD"}
        if len(p) != 1 or p[0].strip().upper() not in modes:
            raise ScpiError(*BAD_DATA)
        self.mode = modes[p[0].strip().upper()]
        self.update()

    def cmd_pres(self, p):
        ax, v = self.axis(p, 2), self.number(p[1])
        if not LIMITS[ax][0] <= v <= LIMITS[ax][1]:
            raise ScpiError(-222, "Data out of range")
        self.set_target(ax, v)

    def cmd_rate(self, p):
        ax, v = self.axis(p, 2), self.number(p[1])
        if not 0.0 < v <= RATE_MAX[ax]:
            raise ScpiError(-222, "Data out of range")
        self.rate[ax] = v

    def cmd_meas(self, p):
        ax = self.axis(p, 1)
        sigma = self.args.noise_ft if ax == "ALT" else self.args.noise_kt
        return fmt(self.actual[ax] + (self.rng.gauss(0.0, sigma) if sigma > 0 else 0.0))

    def cmd_gtgr(self, p):
        self.set_target("ALT", self.args.ground_ft)
        self.set_target("CAS", 0.0)
        self.rate, self.mode = dict(RATE_DEFAULT), "ON"


COMMANDS = {  # canonical short header -> handler(instrument, params) returning the reply text or None
    "*IDN?": lambda s, p: IDN,
    "*RST": lambda s, p: s.reset(),
    "*CLS": lambda s, p: s.errors.clear(),
    "*OPC?": lambda s, p: "1",
    "SYST:ERR?": lambda s, p: s.errors.popleft() if s.errors else '0,"No error"',
    "SOUR:STAT": Instrument.cmd_stat,
    "SOUR:STAT?": lambda s, p: s.mode,
    "SOUR:PRES": Instrument.cmd_pres,
    "SOUR:PRES?": lambda s, p: fmt(s.target[s.axis(p, 1)]),
    "SOUR:RATE": Instrument.cmd_rate,
    "SOUR:RATE?": lambda s, p: fmt(s.rate[s.axis(p, 1)]),
    "MEAS:PRES?": Instrument.cmd_meas,
    "STAT:OPER:COND?": lambda s, p: str(2 * s.at_setpoint("ALT") + 4 * s.at_ground() + 16 * s.at_setpoint("CAS")),
    "SOUR:GTGR": Instrument.cmd_gtgr,
    "SOUR:GTGR?": lambda s, p: "1" if s.at_ground() else "0",
}


class Session:
    """Line framing, fault switches and logging around an Instrument; shared by all connections."""

    def __init__(self, inst, args, log):
        self.inst, self.args, self.log = inst, args, log
        self.count, self.since_drop, self.drop_armed = 0, 0, args.drop_after is not None
        self.buf = b""
        self.eol = {"cr": "\r", "lf": "\n", "crlf": "\r\n"}[args.terminator]

    def feed(self, data):
        """Returns (bytes to send, drop the connection after sending)."""
        self.buf += data
        *lines, self.buf = self.buf.replace(b"\r\n", b"\n").replace(b"\r", b"\n").split(b"\n")
        if len(self.buf) > 65536:
            self.log("-- over-long line without terminator discarded")
            self.buf = b""
        out, drop = b"", False
        for line in lines:
            text, d = self.line(line.decode("latin-1"))
            out += text.encode("latin-1")
            drop = drop or d
        return out, drop

    def line(self, line):
        a, replies, garbage = self.args, [], False
        for raw in (c.strip() for c in line.split(";")):
            if not raw:
                continue
            self.count += 1
            self.since_drop += 1
            n = self.count
            self.log(f"RX #{n} {raw}")
            with self.inst.lock:
                reply = self.inst.execute(raw)
            if reply is None:
                continue
            if a.mute_after is not None and n > a.mute_after:
                self.log(f"MUTED #{n} {reply}")
                continue
            garbage = garbage or (a.garbage_after is not None and n > a.garbage_after)
            replies.append(reply)
        drop = self.drop_armed and self.since_drop >= a.drop_after
        if drop:
            self.since_drop, self.drop_armed = 0, a.drop_every
        if not replies:
            return "", drop
        text = "#@!garbage" if garbage else ";".join(replies)
        self.log(f"TX {text}")
        return text + self.eol, drop


def ready(path, text):
    if path:
        with open(path + ".tmp", "w") as f:
            f.write(text + "\n")
        os.replace(path + ".tmp", path)


def serve_tcp(session, args, log):
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind(("127.0.0.1", args.tcp))
    srv.listen(4)
    port = srv.getsockname()[1]
    log(f"-- listening on 127.0.0.1:{port}")
    ready(args.ready_file, str(port))
    while True:
        conn, peer = srv.accept()
        log(f"-- client connected from {peer[0]}:{peer[1]}")
        session.buf = b""
        with conn:
            while True:
                try:
                    data = conn.recv(4096)
                    if not data:
                        log("-- client disconnected")
                        break
                    out, drop = session.feed(data)
                    conn.sendall(out)
                except OSError as e:
                    log(f"-- client gone: {e}")
                    break
                if drop:
                    log("-- dropping the connection (--drop-after)")
                    break


def open_tty(args):
    fd = os.open(args.serial, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)  # no wait for carrier on a real tty
    os.set_blocking(fd, True)
    tty.setraw(fd)
    attrs = termios.tcgetattr(fd)
    attrs[4] = attrs[5] = getattr(termios, f"B{args.baud}")
    attrs[2] |= termios.CLOCAL | termios.CREAD
    termios.tcsetattr(fd, termios.TCSANOW, attrs)
    return fd


def serve_serial(session, args, log):
    fd = open_tty(args)
    log(f"-- opened {args.serial} raw at {args.baud} Bd")
    ready(args.ready_file, "ok")
    while True:
        try:
            if not select.select([fd], [], [], 1.0)[0]:
                continue
            data = os.read(fd, 4096)
        except OSError:
            data = b""
        if not data:  # the other end of a pty pair went away: reopen the path until it is back
            os.close(fd)
            log(f"-- {args.serial}: EOF, reopening")
            fd = None
            while fd is None:
                time.sleep(0.2)
                try:
                    fd = open_tty(args)
                except OSError:
                    pass
            session.buf = b""
            continue
        out, drop = session.feed(data)
        if drop:
            log("-- --drop-after has no effect on a serial line")
        while out:
            out = out[os.write(fd, out):]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--tcp", type=int, metavar="PORT")
    where.add_argument("--serial", metavar="PATH")
    p.add_argument("--baud", type=int, default=9600)
    p.add_argument("--ready-file")
    p.add_argument("--log")
    p.add_argument("--terminator", choices=("cr", "lf", "crlf"), default="lf")
    p.add_argument("--echo-header", action="store_true")
    for name, default in (("--ground-ft", 0.0), ("--noise-ft", 0.5), ("--noise-kt", 0.05), ("--leak", 0.0)):
        p.add_argument(name, type=float, default=default)
    for name in ("--seed", "--mute-after", "--garbage-after", "--drop-after"):
        p.add_argument(name, type=int, metavar="N")
    p.add_argument("--drop-every", action="store_true")
    p.add_argument("--stuck", action="store_true")
    p.add_argument("--error-on", action="append", default=[], metavar="PREFIX")
    args = p.parse_args()
    args.error_on = [e.lstrip(":").upper() for e in args.error_on]
    if args.drop_after is not None and args.drop_after < 1:
        p.error("--drop-after needs N >= 1")

    log = make_log(args.log)
    inst = Instrument(args)

    def tick():
        while True:
            with inst.lock:
                inst.update()
            time.sleep(0.01)

    def stop(signum, frame):
        raise SystemExit(0)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    threading.Thread(target=tick, daemon=True).start()
    session = Session(inst, args, log)
    try:
        (serve_tcp if args.tcp is not None else serve_serial)(session, args, log)
    except SystemExit:
        log("-- stopped by signal")


if __name__ == "__main__":
    main()
