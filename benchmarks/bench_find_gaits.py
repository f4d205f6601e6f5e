"""Benchmark: all the gaits at a target (find_gaits), against find_gait at the same targets.

Targets drawn as the coverage tests draw them (shapes r 10-30, p 0.25-1, j 0.7-1.45; apex
height 1.05-1.3, every fourth 1; Froude 0.6-2.4; pitch rate -2..2). Reference, in the same run
and alternately: one find_gait from no guess per target (stability included). Prints the
median wall time per target of each, the ratio, and the solutions found per target.
Run: uv run python benchmarks/bench_find_gaits.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "gait"))

from independent import random_targets  # noqa: E402 (the coverage tests' targets)

import quadbound as qb  # noqa: E402

N = 20
REPEATS = 3


def _timed(f, targets):
    times, out = [], []
    for t in targets:
        start = time.perf_counter()
        out.append(f(*t))
        times.append(time.perf_counter() - start)
    return np.array(times), out


def main():
    targets = random_targets(N, seed=1)
    qb.find_gaits(*targets[0])  # load the compiled code
    all_t, one_t = [], []
    for _ in range(REPEATS):  # alternately, so that the load of the machine hits both alike
        t, found = _timed(qb.find_gaits, targets)
        all_t.append(t)
        t, _ = _timed(qb.find_gait, targets)
        one_t.append(t)
    per_all = float(np.median(np.median(all_t, axis=0)))
    per_one = float(np.median(np.median(one_t, axis=0)))
    counts = [len(f) for f in found]
    print(
        f"find_gaits: median {per_all * 1e3:.0f} ms per target (max "
        f"{np.max(np.median(all_t, axis=0)) * 1e3:.0f} ms), {np.mean(counts):.1f} gaits per target"
    )
    print(f"find_gait from no guess: median {per_one * 1e3:.1f} ms per target")
    print(f"ratio find_gaits / find_gait {per_all / per_one:.0f}")


if __name__ == "__main__":
    main()
