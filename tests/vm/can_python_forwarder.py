"""The plain python-can reference forwarder: one thread per bus pair, recv -> CANaerospace decode -> send."""
import signal
import struct
import sys
import threading

import can

stop = threading.Event()
opened = threading.Semaphore(0)


def forward(pair):
    src, dst = pair.split(":")
    rx = can.Bus(interface="socketcan", channel=src)
    tx = can.Bus(interface="socketcan", channel=dst)
    codes = {}
    opened.release()
    while not stop.is_set():
        m = rx.recv(timeout=0.2)
        if m is None or len(m.data) < 8:
            continue
        _node, dtype, service, _code = m.data[:4]
        (value,) = struct.unpack(">f", bytes(m.data[4:8]))
        code = codes.get(m.arbitration_id, 0)
        codes[m.arbitration_id] = (code + 1) & 0xFF
        data = bytes([77, dtype, service, code]) + struct.pack(">f", value)
        tx.send(can.Message(arbitration_id=m.arbitration_id, is_extended_id=False, data=data))
    rx.shutdown()
    tx.shutdown()


signal.signal(signal.SIGINT, lambda *_: stop.set())
threads = [threading.Thread(target=forward, args=(p,)) for p in sys.argv[1:]]
for t in threads:
    t.start()
for _ in threads:
    opened.acquire()
print("ready", file=sys.stderr, flush=True)
while any(t.is_alive() for t in threads):
    for t in threads:
        t.join(timeout=0.2)
