"""Benchmark: time to find one passive gait from no guess, over 1,000 targets.

Targets are drawn uniformly over the paper's shape ranges (r 10-30, p 0.25-1, j 0.7-1.45), apex
heights 1.05-1.3, Froude numbers 0.6-2.4 and pitch rates -2..2. Prints the median and quantiles
of the wall time per find_gait call (one core, stability included), the same of the thread's
CPU time (less sensitive to other processes on a shared machine), the fraction solved, and
the share of each status. Run: uv run python benchmarks/bench_find_gait.py
"""

from __future__ import annotations

import time
import warnings
from collections import Counter

import numpy as np

import quadbound as qb

N = 1000


def main():
    rng = np.random.default_rng(42)
    targets = [
        (
            rng.uniform(10, 30),
            rng.uniform(0.25, 1.0),
            rng.uniform(0.7, 1.45),
            rng.uniform(1.05, 1.3),
            rng.uniform(0.6, 2.4),
            rng.uniform(-2.0, 2.0),
        )
        for _ in range(N)
    ]
    qb.find_gait(qb.Shape(r=20, p=0.6, j=1.0), 1.2, 1.5, 0.5)  # load the compiled code
    times, cpu, statuses, gaits = [], [], Counter(), Counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for r, p, j, y, fr, thd in targets:
            shape = qb.Shape(r=r, p=p, j=j)
            t, c = time.perf_counter(), time.thread_time()
            fp = qb.find_gait(shape, y, fr, thd)
            times.append(time.perf_counter() - t)
            cpu.append(time.thread_time() - c)
            statuses[fp.status] += 1
            gaits[fp.gait or "-"] += 1
    for name, values in (("wall", times), ("cpu", cpu)):
        ms = np.array(values) * 1e3
        q = np.quantile(ms, [0.1, 0.5, 0.9, 0.99])
        print(
            f"find_gait over {N} targets ({name}): median {q[1]:.2f} ms "
            f"(10% {q[0]:.2f}, 90% {q[2]:.2f}, 99% {q[3]:.2f}, max {ms.max():.1f} ms)"
        )
    print(f"solved {statuses['ok'] / N:.1%}; statuses {dict(statuses)}; gaits {dict(gaits)}")


if __name__ == "__main__":
    main()
