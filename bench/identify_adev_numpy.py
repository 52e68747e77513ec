"""The same overlapping ADEV on the same octave grid, vectorised in numpy, on 3.6 M samples: the comparison
for bench_identify_adev (run both in one go: bench/identify_adev_numpy.py BUILD_DIR)."""
import subprocess
import sys
import time

import numpy as np


def oadev_octave(y, tau0):
    x = np.concatenate(([0.0], np.cumsum((y - y.mean()) * tau0)))
    n, out, m = len(x), [], 1
    while 2 * m <= len(y):
        d = x[2 * m:] - 2 * x[m:n - m] + x[:n - 2 * m]
        out.append(np.sqrt(np.dot(d, d) / (2.0 * (m * tau0) ** 2 * (n - 2 * m))))
        m *= 2
    return out


y = np.random.default_rng(7).normal(0, 1, 3_600_000)
wall, cpu = [], []
for _ in range(5):
    w0, c0 = time.perf_counter(), time.process_time()
    oadev_octave(y, 0.01)
    wall.append(time.perf_counter() - w0)
    cpu.append(time.process_time() - c0)
# CPU time as well as wall: on a loaded machine the wall time is mostly waiting, and Google Benchmark prints both.
print(f"numpy oadev, 3.6 M samples, octave grid: {min(wall) * 1000:.0f} ms wall, {min(cpu) * 1000:.0f} ms CPU "
      "(best of 5)")
if len(sys.argv) > 1:
    subprocess.run([f"{sys.argv[1]}/bench/bench_identify_adev", "--benchmark_repetitions=5",
                    "--benchmark_report_aggregates_only=true"], check=True)
