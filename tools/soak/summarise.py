#!/usr/bin/env python3
"""The soak's summary: RSS and CPU of `hilgate run` over time (samples.csv from tools/dev soak), the RSS slope
by least squares, the latency harness's loss, and the record's counters, which must add up. Writes
summary.txt and summary.json beside the samples; exits 1 when a target is missed.
Usage: summarise.py OUT_DIR [PLANNED_SECONDS]"""
import glob, json, os, re, sqlite3, sys

out = sys.argv[1]
rows = []
for line in open(os.path.join(out, "samples.csv")).read().splitlines()[1:]:
    t, rss, cpu = line.split(",")
    rows.append((float(t), int(rss) / 1024.0, float(cpu)))
if len(rows) < 3:
    sys.exit("soak: fewer than 3 samples of hilgate's RSS")
# The load runs for `planned` seconds after a 2 s warm-up; after it hilgate stops (summary, report), which
# takes memory once. The slope is fitted on the load only, without its first tenth (the rings and SQLite's
# cache fill).
planned = float(sys.argv[2]) if len(sys.argv) > 2 else rows[-1][0]
load = [r for r in rows if r[0] <= planned + 2] or rows
rows_all, rows = rows, load
settled = [r for r in rows if r[0] >= rows[-1][0] / 10] or rows
n = len(settled)
mt = sum(r[0] for r in settled) / n
mr = sum(r[1] for r in settled) / n
var = sum((r[0] - mt) ** 2 for r in settled)
slope_mib_per_h = (sum((r[0] - mt) * (r[1] - mr) for r in settled) / var) * 3600 if var else 0.0
cpus = [r[2] for r in rows[1:]]

harness = open(os.path.join(out, "harness.txt")).read()
lost = [(int(a), int(b)) for a, b in re.findall(r"lost (\d+) of (\d+)", harness)]
load_lost = [int(x) for x in re.findall(r"CAN .*?, lost (\d+) \(", harness)]
failed_polls = [int(x) for x in re.findall(r"polls \d+ values (\d+) failed", harness)]
records = glob.glob(os.path.join(out, "keep", "*", "runs", "**", "*.db"), recursive=True)
identities, counters = {}, {}
if records:
    c = dict(((s, n), v) for s, n, v in sqlite3.connect(records[0]).execute("SELECT scope, name, value FROM counters"))
    r = {n: v for (s, n), v in c.items() if s == "recorder"}
    counters = r
    # offered = queued + dropped (queue full); queued = written + unwritten (a batch SQLite refused)
    identities["samples: queued = written + unwritten"] = r.get("samples_queued") == r.get("samples_written", 0) + r.get("samples_unwritten", 0)
    identities["frames: queued = written + unwritten"] = r.get("frames_queued") == r.get("frames_written", 0) + r.get("frames_unwritten", 0)
    identities["record: nothing dropped or unwritten"] = (r.get("samples_dropped") == 0 and r.get("frames_dropped") == 0
                                                         and r.get("samples_unwritten", 0) == 0
                                                         and r.get("frames_unwritten", 0) == 0)
    for (scope, name), v in c.items():  # every bus's errors and drops, by name, for the summary
        if scope.startswith("bus:") and v and re.search(r"lost|drop|error|overrun|garbage|failed", name):
            counters[f"{scope}.{name}"] = v
summary = {
    "duration_s": rows[-1][0],
    "samples": len(rows),
    "rss_mib": {"first": rows[0][1], "last": rows[-1][1], "max": max(r[1] for r in rows),
                "max_with_the_stop": max(r[1] for r in rows_all)},
    "rss_slope_mib_per_h": slope_mib_per_h,
    "cpu_pct_of_one_core": {"mean": sum(cpus) / len(cpus) if cpus else 0, "min": min(cpus, default=0),
                            "max": max(cpus, default=0)},
    "a429_lost_of_sent": lost,
    "can_lost": load_lost,
    "record": records[0] if records else None,
    "identities": identities,
    "counters": counters,
}
checks = {
    "RSS slope < 1 MB/h": abs(slope_mib_per_h) * 1.048576 < 1.0,
    "0 ARINC-429 words lost": bool(lost) and all(a == 0 for a, _ in lost),
    "0 CAN frames lost": bool(load_lost) and all(x == 0 for x in load_lost),
    "a record was written": bool(records),
    **identities,
}
summary["checks"] = checks
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump(summary, f, indent=2)
lines = [f"soak: {rows[-1][0] / 3600:.2f} h, {len(rows)} samples of hilgate's RSS and CPU ({out}/samples.csv)",
         f"RSS under load {rows[0][1]:.1f} -> {rows[-1][1]:.1f} MiB (max {summary['rss_mib']['max']:.1f}; "
         f"{summary['rss_mib']['max_with_the_stop']:.1f} with the stop's summary and report), "
         f"slope {slope_mib_per_h:+.3f} MiB/h after the first tenth",
         f"CPU {summary['cpu_pct_of_one_core']['mean']:.1f} % of one core (min {summary['cpu_pct_of_one_core']['min']:.1f}, "
         f"max {summary['cpu_pct_of_one_core']['max']:.1f})",
         f"ARINC-429 lost of sent: {lost}; CAN lost: {load_lost}; Modbus failed polls: {failed_polls}",
         f"counters: {json.dumps(counters)}"]
lines += [f"  {'ok  ' if v else 'FAIL'} {k}" for k, v in checks.items()]
open(os.path.join(out, "summary.txt"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
sys.exit(0 if all(checks.values()) else 1)
