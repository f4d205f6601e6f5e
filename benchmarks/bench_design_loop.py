"""Benchmark: what the MuJoCo check adds to a warm `quadbound design` (issue 23: at most 60 s on
the 2-core machine).

In this checkout (numba's cache warm after a first run), `quadbound design --candidates 0` (no
MuJoCo check) and `--candidates 5` (the default: the best five run in MuJoCo in parallel, the
worse ones stopped once the best passing is known) alternately, ``--repeats`` times each; prints
each wall time, the medians and their difference.

Run: uv run python benchmarks/bench_design_loop.py [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _design(out: Path, candidates: int) -> float:
    cmd = ["uv", "run", "--frozen", "quadbound", "design", "--no-animate", "--no-progress",
           "--candidates", str(candidates), "--out", str(out)]  # fmt: skip
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        _design(Path(tmp) / "warm-up", 0)  # the compile, once
        times: dict[int, list[float]] = {0: [], 5: []}
        for k in range(args.repeats):
            for n in (0, 5):
                wall = _design(Path(tmp) / f"d{n}-{k}", n)
                times[n].append(wall)
                print(f"--candidates {n}: {wall:.1f} s")
    without, with_ = statistics.median(times[0]), statistics.median(times[5])
    print(f"median: {without:.1f} s without the MuJoCo check, {with_:.1f} s with it: "
          f"+{with_ - without:.1f} s (x{with_ / without:.2f}); target +60 s")  # fmt: skip


if __name__ == "__main__":
    main()
