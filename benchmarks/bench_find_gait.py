"""Benchmark: time to find one passive gait from no guess, over 1,000 targets.

Targets are drawn uniformly over the paper's shape ranges (r 10-30, p 0.25-1, j 0.7-1.45), apex
heights 1.05-1.3, Froude numbers 0.6-2.4 and pitch rates -2..2. Prints the median and quantiles
of the wall time per find_gait call (one core, stability included), the same of the thread's
CPU time (less sensitive to other processes on a shared machine), the fraction solved, and
the share of each status. Then the solver alone from no guess with each Jacobian of the cold
start's continuation steps (_newton: Newton's forward differences at every iterate, the
reference; forward differences or the exact Jacobian at the first iterate with Broyden's
updates), in turn on each target (thread CPU time; ratios of the median and 99th percentile
to the reference's), and the largest difference between their solutions.
Run: uv run python benchmarks/bench_find_gait.py
"""

from __future__ import annotations

import time
import warnings
from collections import Counter

import numpy as np

import quadbound as qb
from quadbound.gait import _newton, _solver
from quadbound.gait.fixedpoint import MAX_ITERATIONS, TOLERANCE
from quadbound.model import dynamics as dyn

N = 1000
JACOBIANS = {
    "newton (reference)": _newton.NEWTON,
    "fd + broyden": _newton.FD_BROYDEN,
    "exact + broyden": _newton.EXACT_BROYDEN,
}


def _targets():
    rng = np.random.default_rng(42)
    return [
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


def _quantiles(ms):
    return np.quantile(np.asarray(ms), [0.1, 0.5, 0.9, 0.99])


def find_gait_times(targets):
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
        q = _quantiles(ms)
        print(
            f"find_gait over {N} targets ({name}): median {q[1]:.2f} ms "
            f"(10% {q[0]:.2f}, 90% {q[2]:.2f}, 99% {q[3]:.2f}, max {ms.max():.1f} ms)"
        )
    print(f"solved {statuses['ok'] / N:.1%}; statuses {dict(statuses)}; gaits {dict(gaits)}")


def jacobian_ab(targets):
    cpu = {name: [] for name in JACOBIANS}
    solved = {name: [] for name in JACOBIANS}
    history = np.empty(MAX_ITERATIONS + 1)
    names = list(JACOBIANS)
    for i, (r, p, j, y, fr, thd) in enumerate(targets):
        par = dyn.pack_parameters(r, p, j)
        goal = np.array([y, fr, thd])
        for name in names[i % 3 :] + names[: i % 3]:  # each first in turn
            u = np.zeros(3)
            c = time.thread_time()
            outcome, _, _ = _solver.solve_one(
                par, goal, u, False, TOLERANCE, MAX_ITERATIONS, u, history, JACOBIANS[name]
            )
            cpu[name].append(time.thread_time() - c)
            solved[name].append(u if outcome == _solver.CONVERGED else np.full(3, np.nan))
    ref = names[0]
    q_ref = _quantiles(np.array(cpu[ref]) * 1e3)
    u_ref = np.array(solved[ref])
    for name in names:
        q = _quantiles(np.array(cpu[name]) * 1e3)
        u = np.array(solved[name])
        ok, ok_ref = ~np.isnan(u[:, 0]), ~np.isnan(u_ref[:, 0])
        diff = np.max(np.abs(u[ok & ok_ref] - u_ref[ok & ok_ref]))
        print(
            f"solver from no guess, {name}: median {q[1]:.3f} ms ({q[1] / q_ref[1]:.2f} x), "
            f"99% {q[3]:.2f} ms ({q[3] / q_ref[3]:.2f} x); solved {ok.sum()}, "
            f"{np.sum(ok != ok_ref)} unlike the reference; largest difference {diff:.1e} rad"
        )


def main():
    targets = _targets()
    qb.find_gait(qb.Shape(r=20, p=0.6, j=1.0), 1.2, 1.5, 0.5)  # load the compiled code
    find_gait_times(targets)
    jacobian_ab(targets)


if __name__ == "__main__":
    main()
