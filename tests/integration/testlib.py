"""What the Python integration tests share: a free TCP port on loopback, and waiting for a condition."""
import socket
import time


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def wait_for(what, predicate, timeout=60):
    """Polls predicate() until it returns a true value; the deadline only ends a hung run, it measures nothing."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise TimeoutError("timed out waiting for " + what)


# ARINC-429 words in the COBS framing of the NAV429-shield recorder (hilgate's default): an 8-byte record,
# 31 bits of microseconds + the channel bit then the word, both little-endian, COBS-stuffed, ended by a zero.
def cobs_encode(data):
    out, block = bytearray(), bytearray()
    for b in data:
        if b == 0:
            out += bytes([len(block) + 1]) + block
            block = bytearray()
        else:
            block.append(b)
    return bytes(out + bytes([len(block) + 1]) + block)


def cobs_decode(data):
    out, i = bytearray(), 0
    while i < len(data):
        code = data[i]
        if code == 0 or i + code > len(data):
            raise ValueError("bad COBS block")
        out += data[i + 1:i + code]
        i += code
        if code < 0xFF and i < len(data):
            out.append(0)
    return bytes(out)


def a429_cobs_frame(word, t_us, channel=0):
    rec = ((t_us & 0x7FFFFFFF) | channel << 31).to_bytes(4, "little") + word.to_bytes(4, "little")
    return cobs_encode(rec) + b"\x00"


class A429CobsReader:
    """Bytes in, ARINC-429 words out: frames split at zeros; a frame that does not decode to 8 bytes is counted."""

    def __init__(self):
        self.pending, self.bad = b"", 0

    def feed(self, data):
        self.pending += data
        *frames, self.pending = self.pending.split(b"\x00")
        words = []
        for f in frames:
            try:
                rec = cobs_decode(f)
            except ValueError:
                rec = b""
            if len(rec) != 8:
                self.bad += bool(f)
                continue
            words.append(int.from_bytes(rec[4:], "little"))
        return words


def a429_label(word):
    """The label as ARINC-429 writes it (octal digits), from the word's bits 1-8 sent most significant first."""
    return int(f"{word & 0xFF:08b}"[::-1], 2)


def a429_word(label, data_bits_11_29=0, ssm=0, sdi=0):
    """A word with odd parity: the label's bits reversed into bits 1-8 as hilgate's words hold them."""
    w = int(f"{label:08b}"[::-1], 2) | (sdi & 3) << 8 | (data_bits_11_29 & 0x7FFFF) << 10 | (ssm & 3) << 29
    return w | (0 if bin(w).count("1") % 2 else 1 << 31)
