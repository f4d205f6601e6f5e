"""Speed of the vectorised drive sizing (quadbound.drive.size_pairs) over shape x drive grids.

Run: ``uv run python benchmarks/drive_sizing.py``. The design step evaluates thousands of
(shape x drive) combinations; this times every compatible shipped maxon pair against a batch
of hip demands (one per shape), broadcast as (shapes, 1) x (pairs,).
"""

from __future__ import annotations

import time

import numpy as np

from quadbound.drive import combine, size_pairs


def main(n_shapes: int = 64, repeat: int = 3) -> None:
    pairs = combine()
    rng = np.random.default_rng(0)
    tau = rng.uniform(0.005, 0.1, (n_shapes, 1))
    omega = rng.uniform(0.5, 5.0, (n_shapes, 1))
    r = rng.uniform(10, 30, (n_shapes, 1))
    for limits in ("factors", "catalogue"):
        best = np.inf
        for _ in range(repeat):
            start = time.perf_counter()
            res = size_pairs(pairs, 10.0, hip_torque=tau, hip_speed=omega, r=r, p=0.75, j=1.0,
                             limits=limits)  # fmt: skip
            best = min(best, time.perf_counter() - start)
        n = res.mass_ratio.size
        print(f"limits={limits:9s} {n_shapes} shapes x {len(pairs)} pairs = {n:,} sizings: "
              f"{best:.3f} s ({n / best / 1e6:.1f} M/s)")  # fmt: skip


if __name__ == "__main__":
    main()
