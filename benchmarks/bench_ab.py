"""Benchmark: this tree against another checkout, alternating, on the same machine in one run.

Per round, in a fresh process of each tree (warm numba caches, NUMBA_CACHE_DIR per tree): the
plain stride map's throughput at the default tolerance (bench_stride_map's batch, best of 3,
thread CPU time), the stride with sensitivities, and find_gait's median over bench_find_gait's
1,000 targets (thread CPU time). The trees alternate within each round, so a change of the
machine's load hits both; the ratios are this tree / the other.

Run: uv run python benchmarks/bench_ab.py OTHER_CHECKOUT [--rounds 3]
(OTHER_CHECKOUT: a clone with its own synced .venv, e.g. the commit before a change)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE = r"""
import json, sys, time, warnings
import numpy as np
sys.path.insert(0, "tests"); sys.path.insert(0, "benchmarks")
import quadbound as qb
from bench_stride_map import _packed, throughput, jacobian_throughput
from bench_find_gait import _targets
from reference import random_stride_inputs
from quadbound.gait.stride import RTOL
par, apex, gtd = _packed(random_stride_inputs(20_000, seed=2024))
throughput(par[:10], apex[:10], gtd[:10], RTOL, 1)
jacobian_throughput(par[:10], apex[:10], gtd[:10], RTOL, 1)
def cpu_rate(f, *a):
    best = np.inf
    for _ in range(3):
        t = time.thread_time(); f(*a); best = min(best, time.thread_time() - t)
    return len(a[1]) / best
from quadbound.gait.stride import map_apex
from quadbound.gait._monodromy import stride_jacobian_rows
plain = cpu_rate(lambda p, a, g: map_apex(p, a, g, rtol=RTOL, atol=RTOL), par, apex, gtd)
sens = cpu_rate(
    lambda p, a, g: stride_jacobian_rows(p, a, g, RTOL, RTOL), par[:5000], apex[:5000], gtd[:5000]
)
cpu = []
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    qb.find_gait(qb.Shape(r=20, p=0.6, j=1.0), 1.2, 1.5, 0.5)
    for r, p, j, y, fr, thd in _targets():
        t = time.thread_time(); qb.find_gait(qb.Shape(r=r, p=p, j=j), y, fr, thd)
        cpu.append(time.thread_time() - t)
print(json.dumps({"plain": plain, "sens": sens, "find_gait_ms": 1e3 * float(np.median(cpu))}))
"""


def run(tree: Path, python: Path, cache: str) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "VIRTUAL_ENV"))}
    env["NUMBA_CACHE_DIR"] = cache
    out = subprocess.run(
        [str(python), "-c", PROBE], cwd=tree, env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    trees = {
        "this": (ROOT, ROOT / ".venv/bin/python"),
        "other": (args.other, args.other / ".venv/bin/python"),
    }
    with tempfile.TemporaryDirectory() as tmp:
        caches = {name: str(Path(tmp) / name) for name in trees}
        for name, (tree, py) in trees.items():  # compile into each tree's cache
            run(tree, py, caches[name])
        results = {name: [] for name in trees}
        for k in range(args.rounds):
            for name in list(trees) if k % 2 == 0 else list(trees)[::-1]:
                results[name].append(run(*trees[name], caches[name]))
                print(name, results[name][-1], flush=True)
    for key, better in (("plain", max), ("sens", max), ("find_gait_ms", min)):
        a = better(r[key] for r in results["this"])
        b = better(r[key] for r in results["other"])
        ratio = a / b
        rounds = args.rounds
        print(f"{key}: this {a:,.4g}, other {b:,.4g}, this / other {ratio:.3f} (best of {rounds})")


if __name__ == "__main__":
    main()
