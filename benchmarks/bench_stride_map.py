"""Benchmark: batch stride map throughput on one core, accuracy against the scipy reference.

Prints maps/s of the compiled batch map at two tolerances, the accuracy of each against the
independent scipy reference of the tests (tests/reference.py, DOP853 at rtol = atol = 1e-11),
the reference's own maps/s measured in the same run, the ratio, the stride with sensitivities
(the exact 6 x 6 Jacobian of each stride, gait/_monodromy.py) against the plain map in the same
run, and the numba compile time cold (empty cache) and cached.
Run: uv run python benchmarks/bench_stride_map.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from reference import INPUT_KEYS, random_stride_inputs, reference_stride  # noqa: E402

from quadbound.gait import _kernel as k  # noqa: E402
from quadbound.gait._monodromy import stride_jacobian_rows  # noqa: E402
from quadbound.gait.stride import RTOL, map_apex  # noqa: E402
from quadbound.model import dynamics as dyn  # noqa: E402

N_BATCH = 20_000
N_ACCURACY = 300
N_REFERENCE_TIMING = 60


def _packed(inputs):
    rows = zip(inputs["r"], inputs["p"], inputs["j"], strict=True)
    par = np.stack([dyn.pack_parameters(r, p, j) for r, p, j in rows])
    apex = np.stack([inputs[q] for q in ("y", "theta", "xdot", "thetadot")], axis=1)
    gtd = np.stack([inputs["gamma_back"], inputs["gamma_front"]], axis=1)
    return par, apex, gtd


def compile_time(cache_dir: str) -> float:
    code = (
        "import time; t = time.perf_counter(); import quadbound as qb; "
        "qb.stride_map(qb.Shape(r=20, p=0.6, j=1.0), 1.2, 0, 1.5, 0, 0.2, 0.2); "
        "print(time.perf_counter() - t)"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    return float(out.stdout.strip().splitlines()[-1])


def throughput(par, apex, gtd, tol, repeats=3):
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        map_apex(par, apex, gtd, rtol=tol, atol=tol)
        best = min(best, time.perf_counter() - t)
    return len(apex) / best


def jacobian_throughput(par, apex, gtd, tol, repeats=3):
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        stride_jacobian_rows(par, apex, gtd, tol, tol)
        best = min(best, time.perf_counter() - t)
    return len(apex) / best


def accuracy(inputs, refs, tol):
    par, apex, gtd = _packed(inputs)
    out, info, _, status, _, _ = map_apex(par, apex, gtd, rtol=tol, atol=tol)
    errors = []
    for e, ref in enumerate(refs):
        if ref["status"] == "ok" and status[e] == k.OK:
            got = np.r_[out[e], info[e, k.I_TIME]]
            errors.append(np.max(np.abs(got - np.r_[ref["apex"], ref["stride_time"]])))
    return max(errors), len(errors)


def main():
    with tempfile.TemporaryDirectory() as cache:
        cold = compile_time(cache)
        cached = compile_time(cache)
    inputs = random_stride_inputs(N_BATCH, seed=2024)
    par, apex, gtd = _packed(inputs)
    map_apex(par[:10], apex[:10], gtd[:10])  # compile / load

    sample = {q: v[:N_ACCURACY] for q, v in inputs.items()}
    t = time.perf_counter()
    refs = [reference_stride(*(sample[q][e] for q in INPUT_KEYS)) for e in range(N_ACCURACY)]
    ref_rate = N_ACCURACY / (time.perf_counter() - t)

    ok = np.mean(map_apex(par, apex, gtd)[3] == k.OK)
    print(f"batch of {N_BATCH} random strides over the paper's ranges ({ok:.0%} complete a stride)")
    print(f"scipy reference (solve_ivp DOP853, rtol=atol=1e-11): {ref_rate:,.0f} maps/s")
    for tol in (RTOL, 1e-10):
        rate = throughput(par, apex, gtd, tol)
        err, n = accuracy(sample, refs, tol)
        print(
            f"compiled map, rtol=atol={tol:.0e}: {rate:,.0f} maps/s on one core, "
            f"{rate / ref_rate:,.0f}x the reference; max error vs reference {err:.1e} ({n} strides)"
        )
    stride_jacobian_rows(par[:10], apex[:10], gtd[:10], RTOL, RTOL)  # compile / load
    rate = throughput(par, apex, gtd, RTOL)
    jac_rate = jacobian_throughput(par, apex, gtd, RTOL)
    print(
        f"stride with sensitivities (6 x 6 Jacobian), rtol=atol={RTOL:.0e}: {jac_rate:,.0f} /s, "
        f"{rate / jac_rate:.1f} plain maps' time each"
    )
    print(f"numba compile time: cold {cold:.1f} s, cached {cached:.1f} s (import + first map)")


if __name__ == "__main__":
    main()
