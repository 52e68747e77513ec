"""pyvisa-py (Debian's python3-pyvisa-py) as a third-party VISA client of `hilgate emulate testset`: *IDN?,
set and read back, the error queue, the at-set-point status bit, go to ground, over a TCPIP SOCKET resource."""
import os
import socket
import subprocess
import sys
import time

import pyvisa

from testlib import free_port

HILGATE = os.environ["HILGATE"]


def main():
    port = free_port()
    # --speed 20: the instrument's controller runs 20 times faster, so a 1000 ft step settles in about a second
    emu = subprocess.Popen([HILGATE, "emulate", "testset", "--tcp", f"127.0.0.1:{port}", "--profile", "druck-adts405",
                            "--speed", "20", "--quiet"], stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(100):
            try:
                socket.create_connection(("127.0.0.1", port), 0.2).close()
                break
            except OSError:
                time.sleep(0.05)
        rm = pyvisa.ResourceManager("@py")
        inst = rm.open_resource(f"TCPIP::127.0.0.1::{port}::SOCKET", read_termination="\n", write_termination="\n",
                                timeout=2000)
        idn = inst.query("*IDN?")
        assert "druck-adts405" in idn, idn
        assert inst.query("SYST:ERR?").startswith("0,"), "queue not empty at start"
        inst.write("SOUR:RATE ALT,6000")
        assert abs(float(inst.query("SOUR:RATE? ALT")) - 6000) < 1e-6
        inst.write("SOUR:STAT ON")
        inst.write("SOUR:PRES ALT,1000")
        assert abs(float(inst.query("SOUR:PRES? ALT")) - 1000) < 1e-6
        inst.write("FOO:BAR 1")
        err = inst.query("SYST:ERR?")
        assert err.startswith("-113,"), err
        inst.write("SOUR:PRES ALT,99999")
        err = inst.query("SYST:ERR?")
        assert err.startswith("-222,"), err
        assert abs(float(inst.query("SOUR:PRES? ALT")) - 1000) < 1e-6, "an out-of-range set-point was applied"
        deadline = time.time() + 10
        bits = 0
        while time.time() < deadline:
            bits = int(inst.query("STAT:OPER:COND?"))
            if bits & 2:
                break
            time.sleep(0.05)
        assert bits & 2, f"altitude never at set-point (bits {bits})"
        alt = float(inst.query("MEAS:PRES? ALT"))
        assert abs(alt - 1000) < 10, alt
        inst.write("SOUR:GTGR")
        deadline = time.time() + 10
        while time.time() < deadline and inst.query("SOUR:GTGR?") != "1":
            time.sleep(0.05)
        assert inst.query("SOUR:GTGR?") == "1", "never at ground"
        inst.close()
        print("scpi_pyvisa_test: passed,", idn)
    finally:
        emu.terminate()
        emu.wait(5)


if __name__ == "__main__":
    sys.exit(main())
