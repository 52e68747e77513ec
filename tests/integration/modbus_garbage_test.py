#!/usr/bin/env python3
"""Hostile clients against hilgate's Modbus TCP server: random bytes, a bad protocol id, an absurd length, a
frame cut in half and left hanging, unknown function codes. None may crash the server or stall a well-behaved
client, which keeps getting exact answers (hand-built MBAP frames, standard library only)."""
import os
import random
import socket
import struct
import subprocess
import sys
import time

from testlib import free_port

HILGATE = os.environ["HILGATE"]


def request(sock, tid, pdu, unit=1):
    sock.sendall(struct.pack(">HHHB", tid, 0, len(pdu) + 1, unit) + pdu)
    head = recv_exact(sock, 7)
    t, proto, length, u = struct.unpack(">HHHB", head)
    assert (t, proto, u) == (tid, 0, unit), (t, proto, u)
    return recv_exact(sock, length - 1)


def recv_exact(sock, n):
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        if not chunk:
            raise ConnectionError("closed")
        data += chunk
    return data


def main():
    port = free_port()
    server = subprocess.Popen([HILGATE, "emulate", "modbus", "--tcp", f"127.0.0.1:{port}"],
                              stderr=subprocess.PIPE, text=True)
    try:
        assert "tcp server on" in server.stderr.readline()
        good = socket.create_connection(("127.0.0.1", port), timeout=2)
        # coil 0 of the built-in air-data test set is 1; HR 10 (status) is 1.
        assert request(good, 1, bytes([1, 0, 0, 0, 1])) == bytes([1, 1, 1])
        hanging = socket.create_connection(("127.0.0.1", port))
        hanging.sendall(struct.pack(">HHHB", 7, 0, 6, 1) + b"\x03\x00")  # half a frame, then silence
        rng = random.Random(1234)
        hostile = []
        for i in range(40):
            s = socket.create_connection(("127.0.0.1", port))
            kind = i % 4
            if kind == 0:
                s.sendall(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 600))))
            elif kind == 1:
                s.sendall(struct.pack(">HHHB", 1, 0x1234, 6, 1) + b"\x03\x00\x00\x00\x01")
            elif kind == 2:
                s.sendall(struct.pack(">HHHB", 1, 0, 0xFFFF, 1) + b"\x03" * 300)
            else:
                s.sendall(struct.pack(">HHHB", 1, 0, 2, 1) + bytes([rng.choice([0x00, 0x07, 0x2B, 0x7F, 0x80])]))
            hostile.append(s)
            # the well-behaved client is answered between every attack, not after a timeout
            t0 = time.monotonic()
            assert request(good, 100 + i, bytes([3, 0, 10, 0, 1])) == bytes([3, 2, 0, 1])
            assert time.monotonic() - t0 < 1.0, "a hostile client stalled the server"
        # unknown function codes get exception 1 on a healthy connection, which stays usable
        assert request(good, 200, bytes([0x2B, 0x0E, 1, 0])) == bytes([0xAB, 1])
        assert request(good, 201, bytes([0x03, 0x00, 0x00, 0x00, 0x7E])) == bytes([0x83, 3])
        assert request(good, 202, bytes([0x03, 0xFF, 0xF0, 0x00, 0x01])) == bytes([0x83, 2])
        assert request(good, 203, bytes([0x10, 0, 0, 0, 2, 3, 1, 2, 3])) == bytes([0x90, 3])
        for s in hostile:
            s.close()
        hanging.close()
        assert server.poll() is None, "server died"
        assert request(good, 204, bytes([3, 0, 10, 0, 1])) == bytes([3, 2, 0, 1])
        good.close()
        print("ok: server answered throughout 40 hostile clients and a hanging half frame")
    finally:
        server.terminate()
        server.wait(timeout=5)


if __name__ == "__main__":
    sys.exit(main())
