#!/usr/bin/env bash
# Peak resident memory of `hilgate demo --duration 60 --no-status` (record and report included) is under
# 50 MB (issue 7). The peak is the kernel's: VmHWM sampled from /proc while it runs, and the child's
# ru_maxrss after it exits (the larger is asserted).
set -euo pipefail
h=${HILGATE:?}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
python3 - "$h" <<'EOF'
import resource, subprocess, sys, time

limit_kib = 50 * 1024


def run_demo():
    with open("demo.out", "w") as out:
        p = subprocess.Popen([sys.argv[1], "demo", "--duration", "60", "--no-status"], stdout=out,
                             stderr=subprocess.STDOUT)
        hwm = 0
        while p.poll() is None:
            try:
                with open(f"/proc/{p.pid}/status") as s:
                    for line in s:
                        if line.startswith("VmHWM:"):
                            hwm = max(hwm, int(line.split()[1]))
            except (FileNotFoundError, ProcessLookupError):
                pass
            time.sleep(0.05)
    return p, hwm, open("demo.out").read()


# The demo's Modbus port (15020) is fixed: another demo (demo_test) may hold it; wait for it to end.
for attempt in range(40):
    p, hwm_kib, text = run_demo()
    if not (p.returncode == 2 and "Address already in use" in text):
        break
    time.sleep(5)
maxrss_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
peak = max(hwm_kib, maxrss_kib)
print(f"demo --duration 60: exit {p.returncode}, VmHWM {hwm_kib / 1024:.1f} MiB, "
      f"ru_maxrss {maxrss_kib / 1024:.1f} MiB (limit 50 MiB)")
# 1 is a summary that does not hold (the 60 s window ends before the campaign's faults): still a full run.
if p.returncode not in (0, 1) or "Record:" not in text:
    print(text)
    sys.exit(f"FAIL: the demo did not run to its end (exit {p.returncode})")
if peak >= limit_kib:
    sys.exit(f"FAIL: peak RSS {peak / 1024:.1f} MiB is not under 50 MiB")
print("rss: PASS")
EOF
