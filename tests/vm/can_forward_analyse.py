"""Load generation and loss/latency analysis for can_forward_perf_bench.sh (candump -L logs)."""
import argparse
import re
import struct
import sys


def generate(path, rate, seconds):
    # Bus k carries ids 300+8k..307+8k in turn (FLOAT, node 10, rolling code per id), all buses interleaved.
    period = 1.0 / rate
    t0 = 1700000000.0
    codes = {}
    with open(path, "w") as out:
        for n in range(int(rate * seconds)):
            for bus in range(4):
                pid = 300 + 8 * bus + n % 8
                code = codes.get(pid, 0)
                codes[pid] = (code + 1) & 0xFF
                value = struct.pack(">f", n * 0.25)
                t = t0 + n * period + bus * period / 4
                out.write(f"({t:.6f}) can{bus} {pid:03X}#0A0200{code:02X}{value.hex().upper()}\n")


def percentile(sorted_values, p):
    if not sorted_values:
        return float("nan")
    k = min(len(sorted_values) - 1, max(0, int(round(p / 100.0 * (len(sorted_values) - 1)))))
    return sorted_values[k]


def analyse(path, name, candump_stderr):
    per_iface = {f"vcan{i}": [] for i in range(8)}
    for line in open(path):
        parts = line.split()
        if len(parts) < 3:
            continue
        ts = float(parts[0].strip("()"))
        ident, data = parts[2].split("#", 1)
        per_iface[parts[1]].append((ts, ident, data))
    drops = 0
    if candump_stderr:
        for line in open(candump_stderr):
            m = re.search(r"dropped (\d+)", line)
            drops += int(m.group(1)) if m else 0
    lat, sent, received, mismatched, rates = [], 0, 0, 0, []
    for i in range(4):
        src, dst = per_iface[f"vcan{i}"], per_iface[f"vcan{i + 4}"]
        sent += len(src)
        received += len(dst)
        if len(src) > 1:
            rates.append((len(src) - 1) / (src[-1][0] - src[0][0]))
        sent_at = {(ident, data[8:]): ts for ts, ident, data in src}  # id and value are unique per frame
        for ts, ident, data in dst:
            t_in = sent_at.pop((ident, data[8:]), None)
            if t_in is None:
                mismatched += 1
            else:
                lat.append((ts - t_in) * 1e6)
    lat.sort()
    lost = sent - (received - mismatched)
    print(f"{name}: in {sent} out {received} lost {lost} ({100.0 * received / max(sent, 1):.2f} % forwarded) "
          f"mismatched {mismatched} candump-dropped {drops} input rate/bus {min(rates or [0]):.0f}-{max(rates or [0]):.0f}/s "
          f"latency p50 {percentile(lat, 50):.0f} us p99 {percentile(lat, 99):.0f} us max {lat[-1] if lat else float('nan'):.0f} us")


def verdict(path):
    results = {}
    for line in open(path):
        m = re.match(r"(\S+): in (\d+) out (\d+) lost (-?\d+).*mismatched (\d+) candump-dropped (\d+).*p99 (\S+) us", line)
        if m:
            results[m.group(1)] = dict(sent=int(m.group(2)), lost=int(m.group(4)), mismatched=int(m.group(5)),
                                       dropped=int(m.group(6)), p99=float(m.group(7)))
    hg, gw = results.get("hilgate"), results.get("cangw")
    if not hg or not gw:
        sys.exit("verdict: missing results")
    print(f"hilgate p99 / cangw p99 = {hg['p99'] / gw['p99']:.2f} (target <= 3)")
    if hg["dropped"] or gw["dropped"]:
        sys.exit("verdict: candump itself dropped frames; the measurement is void")
    if hg["lost"] != 0 or hg["mismatched"] != 0 or hg["sent"] == 0:
        sys.exit(f"verdict: hilgate lost {hg['lost']} / mismatched {hg['mismatched']} frames")
    print("verdict: hilgate forwarded every frame unchanged in value")


p = argparse.ArgumentParser()
sub = p.add_subparsers(dest="cmd", required=True)
g = sub.add_parser("generate")
g.add_argument("path")
g.add_argument("--rate", type=float, default=8000)
g.add_argument("--seconds", type=float, default=3)
a = sub.add_parser("analyse")
a.add_argument("path")
a.add_argument("--name", required=True)
a.add_argument("--candump-stderr")
v = sub.add_parser("verdict")
v.add_argument("path")
args = p.parse_args()
if args.cmd == "generate":
    generate(args.path, args.rate, args.seconds)
elif args.cmd == "analyse":
    analyse(args.path, args.name, args.candump_stderr)
else:
    verdict(args.path)
