"""Benchmark: a gait family with folds and multipliers, against find_gait calls in the same run.

The pronk-connected family of r 20, p 0.6, j 1 at y* 1.2, Fr 1.5, traced in pitch rate over
0..3 (one fold near 2.52, a crossed front leg, the upper branch back to its end), with the
multipliers at every point and its events located. Reference: 200 find_gait calls from no
guess at pitch rates along the family's range (cold starts, stability included). Prints the
median wall time of each over the repeats, the time per family point and the ratio.
Run: uv run python benchmarks/bench_family.py
"""

from __future__ import annotations

import time

import numpy as np

import quadbound as qb
from quadbound.gait import trace_family

SHAPE = qb.Shape(r=20, p=0.6, j=1.0)
REPEATS = 5


def _family():
    start = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    return trace_family(start, "pitch_rate", 0.0, 3.0)


def _find_gaits(rates):
    return [qb.find_gait(SHAPE, 1.2, 1.5, w) for w in rates]


def main():
    curve = _family()  # load the compiled code
    rates = np.linspace(0.0, 2.5, 200)
    _find_gaits(rates[:5])
    family_t, find_t = [], []
    for _ in range(REPEATS):  # alternately, so that the load of the machine hits both alike
        t = time.perf_counter()
        curve = _family()
        family_t.append(time.perf_counter() - t)
        t = time.perf_counter()
        _find_gaits(rates)
        find_t.append(time.perf_counter() - t)
    fam, ref = float(np.median(family_t)), float(np.median(find_t))
    kinds = {k: len(curve.events_of(k)) for k in sorted({e.kind for e in curve.events})}
    print(
        f"family: {len(curve)} points, events {kinds}, ends {curve.end_message}: "
        f"{fam * 1e3:.0f} ms ({fam / len(curve) * 1e3:.2f} ms per point)"
    )
    print(
        f"200 find_gait from no guess: {ref * 1e3:.0f} ms; "
        f"ratio family / 200 find_gait {fam / ref:.2f}"
    )
    scaled = fam / len(curve) * 200
    print(f"a 200-point family at this rate: {scaled * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
