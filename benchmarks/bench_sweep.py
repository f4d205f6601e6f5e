"""Benchmark: what the sweep engine costs per chunk, against the evaluator's own compute.

A SIZE x SIZE sweep (r x pitch_rate, default 100 x 100) is run serially and on local worker
processes (default 1 and 2), in memory and into a Zarr store. For each run it prints the wall
time, the evaluator's time summed over chunks (measured on the workers), the engine overhead
per chunk, (wall x workers - compute) / chunks, which includes scheduling, transfers, writes
and idle workers at the end, and the overhead as a fraction of wall x workers. Starting the
local cluster is reported apart (it is paid once per sweep).

With the toy evaluator the compute is ~0, so the overhead per chunk is the number that
matters; --sleep S emulates an evaluator costing S seconds per point (default: 0 and 0.001,
a gait point with its energetics costs about half a millisecond). For the real evaluator:

    uv run python benchmarks/bench_sweep.py --size 30 --sleep 0 \
        --evaluator quadbound.study.evaluate:gait_evaluate_chunk

Run: uv run python benchmarks/bench_sweep.py [--size N] [--workers 1,2] [--sleep 0,0.001]
"""

from __future__ import annotations

import argparse
import functools
import shutil
import tempfile
import time
from pathlib import Path

from quadbound.study import TOY_EVALUATOR, run, toy_evaluate_chunk


def _evaluator(name: str, sleep: float):
    if name == TOY_EVALUATOR:
        return functools.partial(toy_evaluate_chunk, sleep=sleep) if sleep else TOY_EVALUATOR
    if sleep:
        raise SystemExit("--sleep applies to the toy evaluator only")
    return name


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--evaluator", default=TOY_EVALUATOR, help="module:function")
    ap.add_argument("--size", type=int, default=100, help="points along each axis")
    ap.add_argument("--workers", default="1,2", help="comma list of worker counts")
    ap.add_argument("--sleep", default="0,0.001", help="toy: seconds per point, comma list")
    ap.add_argument("--chunk-size", type=int, default=None, help="points per chunk")
    args = ap.parse_args()
    grid = {"r": f"10:30:{args.size}", "pitch_rate": f"-2:2:{args.size}"}
    sleeps = [float(s) for s in args.sleep.split(",")] if args.evaluator == TOY_EVALUATOR else [0]
    workers = [int(w) for w in args.workers.split(",")]
    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    print(f"grid {args.size} x {args.size} = {args.size**2} points, evaluator {args.evaluator}")
    head = (
        f"{'s/point':>8} {'workers':>7} {'store':>5} {'chunk':>9} {'chunks':>6} {'startup s':>9} "
        f"{'wall s':>8} {'compute s':>9} {'write ms/chunk':>14} {'overhead ms/chunk':>17} "
        f"{'overhead':>8}"
    )
    print(head)
    print("-" * len(head))
    try:
        for sleep in sleeps:
            ev = _evaluator(args.evaluator, sleep)
            for w in workers:
                for use_store in (False, True):
                    store = tmp / f"s{sleep}-{w}.zarr" if use_store else None
                    if store is not None and store.exists():
                        shutil.rmtree(store)
                    t0 = time.perf_counter()
                    st = run(grid, evaluator=ev, workers=w, store=store,
                             chunk_size=args.chunk_size, progress=False).stats  # fmt: skip
                    total = time.perf_counter() - t0
                    shape = "x".join(map(str, st.chunk_shape))
                    print(
                        f"{sleep:>8g} {w:>7d} {'zarr' if use_store else 'mem':>5} {shape:>9} "
                        f"{st.chunks_computed:>6d} {st.startup:>9.2f} {st.wall:>8.3f} "
                        f"{st.compute:>9.3f} {1e3 * st.write / st.chunks_computed:>14.2f} "
                        f"{1e3 * st.overhead_per_chunk:>17.2f} "
                        f"{100 * st.overhead_fraction:>7.1f}%   (call {total:.1f} s)"
                    )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
