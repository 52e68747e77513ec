"""python-can peer: sends frames on IN, checks what hilgate's CANaerospace forwarder republishes on OUT, and
writes its own candump rendering of what it sent (for comparison with hilgate's --log)."""
import struct
import sys

import can

bus_in, bus_out, expected_path = sys.argv[1:4]
tx = can.Bus(interface="socketcan", channel=bus_in, fd=True)
rx = can.Bus(interface="socketcan", channel=bus_out, fd=True)

# CANaerospace FLOAT frames from node 10 for ids 315/321/322, message codes 0..19, values i * 1.5.
sent = []
for code in range(20):
    for pid in (315, 321, 322):
        value = code * 1.5 + pid
        data = bytes([10, 2, 0, code]) + struct.pack(">f", value)
        sent.append(can.Message(arbitration_id=pid, is_extended_id=False, data=data))
# and frames the CANaerospace path must not republish: extended, remote, FD
sent.append(can.Message(arbitration_id=0x18FF1234, is_extended_id=True, data=b"\x01\x02"))
sent.append(can.Message(arbitration_id=0x123, is_extended_id=False, is_remote_frame=True, dlc=3))
sent.append(can.Message(arbitration_id=0x124, is_extended_id=False, is_fd=True, bitrate_switch=True,
                        data=bytes(range(12))))

def render(m):
    ident = f"{m.arbitration_id:08X}" if m.is_extended_id else f"{m.arbitration_id:03X}"
    if m.is_fd:
        # flags nibble: BRS 1, ESI 2, and FDF 4, which Linux >= 6.0 sets on every received FD frame
        flags = (1 if m.bitrate_switch else 0) | (2 if m.error_state_indicator else 0) | 4
        return f"{ident}##{flags:X}{m.data.hex().upper()}"
    if m.is_remote_frame:
        return f"{ident}#R{m.dlc if m.dlc else ''}"
    return f"{ident}#{m.data.hex().upper()}"

with open(expected_path, "w") as out:
    for m in sent:
        tx.send(m)
        out.write(render(m) + "\n")

codes = {}
received = 0
while received < 60:
    m = rx.recv(timeout=3)
    assert m is not None, f"only {received} of 60 republished frames arrived"
    node, dtype, service, code = m.data[:4]
    (value,) = struct.unpack(">f", bytes(m.data[4:8]))
    assert node == 77 and dtype == 2 and service == 0, m
    expected_code = codes.get(m.arbitration_id, 0)
    assert code == expected_code, (m, expected_code)  # the forwarder's own rolling counter per id
    codes[m.arbitration_id] = code + 1
    assert value == code * 1.5 + m.arbitration_id, (m, value)
    received += 1
assert rx.recv(timeout=0.5) is None, "the non-CANaerospace frames must not be republished"
print("python-can peer: 63 frames sent, 60 republished frames checked")
tx.shutdown()
rx.shutdown()
