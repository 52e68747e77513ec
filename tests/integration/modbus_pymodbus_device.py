#!/usr/bin/python3
"""A third-party Modbus TCP device played by pymodbus 3.0 (Debian's python3-pymodbus), for hilgate's client.

It is a pressure controller whose values the test knows independently of hilgate: registers are filled with
struct.pack (big-endian bytes), word-swapped by hand where the map says CDAB.
usage: modbus_pymodbus_device.py PORT [--bench]   (--bench: 10 holding registers only, logging off)
"""
import logging
import struct
import sys

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import StartTcpServer


def words(fmt, value, swap=False):
    raw = struct.pack(">" + fmt, value)
    regs = [int.from_bytes(raw[i:i + 2], "big") for i in range(0, len(raw), 2)]
    return regs[::-1] if swap else regs


def registers():
    hr = [0] * 32
    hr[0:2] = words("f", 1013.25)             # static_pressure_hpa, f32 ABCD
    hr[2:4] = words("f", -12.5, swap=True)     # temperature_degc, f32 CDAB
    hr[4:6] = words("i", -123456)              # counter, i32 ABCD
    hr[6] = 4200                               # pitot_hpa_x100 u16 (scale 0.01)
    hr[8:12] = words("d", 29.9212598425)       # static_inhg, f64 ABCD
    ir = [0] * 8
    ir[0] = 0x0005                             # status bits (bit 0 = ready, bit 2 = leak test done)
    return hr, ir


def main():
    port = int(sys.argv[1])
    logging.basicConfig(level=logging.ERROR)
    hr, ir = registers()
    if "--bench" in sys.argv:
        hr = list(range(10))
    slave = ModbusSlaveContext(
        hr=ModbusSequentialDataBlock(0, hr), ir=ModbusSequentialDataBlock(0, ir),
        co=ModbusSequentialDataBlock(0, [1, 0, 1, 1]), di=ModbusSequentialDataBlock(0, [0, 1]),
        zero_mode=True)
    StartTcpServer(context=ModbusServerContext(slaves=slave, single=True), address=("127.0.0.1", port))


if __name__ == "__main__":
    main()
