#!/usr/bin/python3
"""A static-pressure controller behind Modbus TCP, played by pymodbus 3.0 (Debian's python3-pymodbus), in the
register layout of hilgate's shipped profile modbus-pressure-controller. No code is shared with hilgate: the
floats are struct-packed big-endian words.

  holding 0-1 f32 set-point (hPa)   holding 2-3 f32 slew rate (mbar/s)   holding 10 u16 alarm word
  input 0-1 f32 measured (hPa)      input 10 u16 status (bit 0 at set-point, bit 1 vented)
  coil 0 control on                 coil 1 vent                          discrete 1 vented

The measured pressure slews toward the set-point at the rate while control is on; venting brings it to
ambient. Every client write is logged (one line: "WRITE holding 0 [..]"), the ready file gets the port.
usage: modbus_pressure_controller.py --port P --log FILE --ready-file FILE [--refuse-after N]
  --refuse-after N: after N set-point writes, refuse each one with exception 2 (illegal data address)
"""
import argparse
import logging
import socket
import struct
import threading
import time

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import StartTcpServer

AMBIENT_HPA = 1013.25


def f32_words(value):
    raw = struct.pack(">f", value)
    return [int.from_bytes(raw[0:2], "big"), int.from_bytes(raw[2:4], "big")]


def words_f32(words):
    return struct.unpack(">f", words[0].to_bytes(2, "big") + words[1].to_bytes(2, "big"))[0]


class LoggedBlock(ModbusSequentialDataBlock):
    """Client writes are logged; the set-point register refuses writes once the refusal starts."""

    def __init__(self, name, values, log, controller):
        super().__init__(0, values)
        self.name, self.log, self.controller = name, log, controller

    def validate(self, address, count=1):
        if self.name == "holding" and address == 0 and self.controller.refusing():
            return False
        return super().validate(address, count)

    def setValues(self, address, values, internal=False):  # noqa: N802 (pymodbus's name)
        super().setValues(address, values)
        if not internal:
            with self.controller.lock:
                self.log.write(f"WRITE {self.name} {address} {list(values)}\n")
                self.log.flush()
                if self.name == "holding" and address == 0:
                    self.controller.setpoint_writes += 1


class Controller:
    def __init__(self, log, refuse_after):
        self.lock = threading.Lock()
        self.setpoint_writes = 0
        self.refuse_after = refuse_after
        self.hr = LoggedBlock("holding", [0] * 16, log, self)
        self.co = LoggedBlock("coil", [0] * 4, log, self)
        self.ir = ModbusSequentialDataBlock(0, [0] * 16)
        self.di = ModbusSequentialDataBlock(0, [0] * 4)
        self.ir.setValues(0, f32_words(AMBIENT_HPA))
        self.hr.setValues(0, f32_words(AMBIENT_HPA), internal=True)
        self.hr.setValues(10, [5], internal=True)  # latched alarms until cleared

    def refusing(self):
        return self.refuse_after is not None and self.setpoint_writes >= self.refuse_after

    def run(self, dt=0.02):
        while True:
            time.sleep(dt)
            measured = words_f32(self.ir.getValues(0, 2))
            setpoint = words_f32(self.hr.getValues(0, 2))
            rate = max(words_f32(self.hr.getValues(2, 2)), 0.0) or 5.0
            control, vent = self.co.getValues(0, 2)
            target = AMBIENT_HPA if vent else setpoint if control else measured
            step = rate * dt if not vent else 50.0 * dt
            measured += max(-step, min(step, target - measured))
            self.ir.setValues(0, f32_words(measured))
            vented = 1 if vent and abs(measured - AMBIENT_HPA) < 0.05 else 0
            at = 1 if control and abs(measured - setpoint) < 0.05 else 0
            self.ir.setValues(10, [at | vented << 1])
            self.di.setValues(1, [vented])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, default=0)
    ap.add_argument("--log", required=True)
    ap.add_argument("--ready-file", required=True)
    ap.add_argument("--refuse-after", type=int)
    a = ap.parse_args()
    logging.basicConfig(level=logging.CRITICAL)
    port = a.port
    if port == 0:
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()
    log = open(a.log, "a", encoding="utf-8")
    c = Controller(log, a.refuse_after)
    threading.Thread(target=c.run, daemon=True).start()
    slave = ModbusSlaveContext(hr=c.hr, ir=c.ir, co=c.co, di=c.di, zero_mode=True)

    def ready():
        for _ in range(200):
            try:
                socket.create_connection(("127.0.0.1", port), 0.1).close()
                break
            except OSError:
                time.sleep(0.05)
        with open(a.ready_file, "w", encoding="utf-8") as f:
            f.write(f"{port}\n")

    threading.Thread(target=ready, daemon=True).start()
    StartTcpServer(context=ModbusServerContext(slaves=slave, single=True), address=("127.0.0.1", port))


if __name__ == "__main__":
    main()
