"""Benchmark: cost of ``energetics`` for one fixed point against plain stride maps, same run.

Target (issue 4): energetics for a fixed point costs no more than about two stride maps. The
reference is one plain passive stride map through the raw batch entry point (``map_apex`` on
one row, no extra states) and the public ``stride_map``; energetics runs one passive stride
with every stance step recorded and evaluates the loss integrals and hip kinematics on it
(energetics/_stance.py). Timings interleave the candidates (best of several rounds) so that a
busy machine slows them alike. Also prints a batch of 1,000 gaits (``energetics_rows``, as the
studies call it, against ``map_apex`` on the same rows), the active-gait solve time and the
cost of the ground against tau_g.
Run: uv run python benchmarks/bench_energetics.py
"""

from __future__ import annotations

import time

import numpy as np

import quadbound as qb
from quadbound.energetics import Losses, active_gait, energetics
from quadbound.energetics._energetics import energetics_rows
from quadbound.energetics._stance import N_OUT, scratch, stance_integrals
from quadbound.gait import _kernel as k
from quadbound.gait.stride import ATOL, RTOL, map_apex
from quadbound.model import dynamics as dyn

SHAPE = qb.Shape(r=20, p=0.6, j=1.0)
ROUNDS, CALLS = 7, 200


def best_time(functions: dict, rounds=ROUNDS, calls=CALLS) -> dict:
    best = dict.fromkeys(functions, np.inf)
    for f in functions.values():
        f()  # compile / load
    for _ in range(rounds):
        for name, f in functions.items():
            t = time.perf_counter()
            for _ in range(calls):
                f()
            best[name] = min(best[name], (time.perf_counter() - t) / calls)
    return best


def _compiled_work(par, apex, gtd, tau_g):
    """The kernel's stride alone, and energetics' compiled work: the recorded stride plus the
    stance integrals (buffers allocated once, as a batch caller would)."""
    cap = k.STEP_ROWS * 256
    rec = (np.empty(cap), np.empty((cap, dyn.N_FULL)), np.empty(cap, np.int8), np.zeros(1, int))
    none = (np.empty(0), np.empty((0, dyn.N_FULL)), np.empty(0, np.int8), np.zeros(1, int))
    out_apex, info = np.empty((1, 4)), np.empty((1, k.N_INFO))
    extra, status, done = np.empty((1, 0)), np.empty(1, int), np.empty(1, int)
    phases, nph = np.zeros((1, k.MAX_PHASES), np.int8), np.zeros(1, int)
    out, work = np.empty((2, N_OUT)), scratch()
    args = (out_apex, info, extra, status, done, phases, nph)

    def stride(dt, record):
        record[3][0] = 0
        k.run_strides(par, apex, gtd, dyn.N_BODY, 1, RTOL, ATOL, dt, record, *args)

    def recorded(tg):
        stride(-1.0, rec)
        toes = np.ascontiguousarray(info[0, k.I_TOE : k.I_TOE + 2])
        stance_integrals(rec[0], rec[1], rec[2], int(rec[3][0]), par[0], toes, tg, out, work)

    return {
        "plain stride": lambda: stride(0.0, none),
        "recorded stride": lambda: stride(-1.0, rec),
        "recorded + integrals, rigid": lambda: recorded(0.0),
        f"recorded + integrals, tau_g {tau_g:g}": lambda: recorded(tau_g),
    }


def _batch(count=1000):
    """energetics_rows on ``count`` gaits (r 15-25, pitch rate -1.5-1.5) against map_apex."""
    shapes, apexes, gtds = [], [], []
    for r in np.linspace(15.0, 25.0, 5):
        for w in np.linspace(-1.5, 1.5, 9):
            fp = qb.find_gait(qb.Shape(r=r, p=0.6, j=1.0), 1.2, 1.5, w, stability=False)
            if fp.ok:
                shapes.append((r, 0.6, 1.0))
                apexes.append(fp.apex)
                gtds.append((fp.gamma_back, fp.gamma_front))
    pick = np.arange(count) % len(shapes)
    shape, apex, gtd = (np.array(a)[pick] for a in (shapes, apexes, gtds))
    par = np.array([dyn.pack_parameters(*row) for row in shape])
    froude = np.full(count, 1.5)

    def rows(losses):
        table = np.tile(losses, (count, 1))
        options = {"swing": "minimum_jerk", "swing_fraction": 1.0, "ground": "auto"}
        return lambda: energetics_rows(
            shape, froude, apex, gtd, table, **options, rtol=RTOL, atol=ATOL
        )

    times = best_time(
        {
            "map_apex": lambda: map_apex(par, apex, gtd),
            "energetics_rows, rigid": rows([0.01, 0.005, np.inf, 0.0]),
            "energetics_rows, tau_g 0.01": rows([0.01, 0.005, 50.0, 0.01]),
        },
        rounds=3,
        calls=3,
    )
    base = times["map_apex"]
    print(f"\nbatch of {count} gaits ({len(shapes)} distinct bounds and pronks), per gait:")
    for name, t in times.items():
        print(f"  {name:30s} {t / count * 1e6:7.1f} us   {t / base:5.2f} batch stride maps")


def main():
    for pitch_rate in (0.0, 1.0):
        fp = qb.find_gait(SHAPE, 1.2, 1.5, pitch_rate, stability=False)
        par = dyn.pack_parameters(SHAPE.r, SHAPE.p, SHAPE.j)[None]
        apex, gtd = fp.apex[None], np.array([[fp.gamma_back, fp.gamma_front]])
        friction = Losses(leg_damping=0.01, coulomb=0.005)
        ground = Losses(0.01, 0.005, ground_stiffness=50.0, ground_time_constant=0.02)
        times = best_time(
            {
                "map_apex (plain stride)": lambda: map_apex(par, apex, gtd),  # noqa: B023
                "stride_map (public)": lambda: qb.stride_map(SHAPE, *fp.apex, *gtd[0]),  # noqa: B023
                "energetics, rigid ground": lambda: energetics(fp, friction),  # noqa: B023
                "energetics, ground tau_g 0.02": lambda: energetics(fp, ground),  # noqa: B023
            }
        )
        plain = times["map_apex (plain stride)"]
        print(f"\n{fp.gait} ({fp.phases}), r = 20, p = 0.6, j = 1, y = 1.2, Fr = 1.5")
        for name, t in times.items():
            print(f"  {name:32s} {t * 1e6:9.1f} us   {t / plain:5.2f} plain stride maps")
        compiled = best_time(_compiled_work(par, apex, gtd, ground.ground_time_constant))
        base = compiled["plain stride"]
        print("  compiled work alone (no Python wrappers):")
        for name, t in compiled.items():
            print(f"    {name:30s} {t * 1e6:9.1f} us   {t / base:5.2f} plain strides")
        t = time.perf_counter()
        a = active_gait(fp, ground)
        print(
            f"  active gait: {time.perf_counter() - t:.3f} s, {a.iterations} Newton iterations, "
            f"status {a.status}"
        )
    _batch()
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 0.0, stability=False)
    print("\nground cost (pronk): tau_g*, body steps per stride, time / plain stride map")
    par = dyn.pack_parameters(SHAPE.r, SHAPE.p, SHAPE.j)[None]
    apex, gtd = fp.apex[None], np.array([[fp.gamma_back, fp.gamma_front]])
    for tg in (0.1, 0.01, 1e-3, 1e-4, 1e-5, 1e-7):
        losses = Losses(ground_stiffness=50.0, ground_time_constant=tg)
        times = best_time(
            {
                "plain": lambda: map_apex(par, apex, gtd),
                "integrate": lambda: energetics(fp, losses, ground="integrate"),  # noqa: B023
                "asymptotic": lambda: energetics(fp, losses, ground="asymptotic"),  # noqa: B023
            },
            rounds=3,
            calls=20,
        )
        steps = energetics(fp, losses, ground="integrate").steps
        print(
            f"  {tg:8.0e} {steps:6d} body steps   integrate "
            f"{times['integrate'] / times['plain']:6.1f}"
            f"   asymptotic {times['asymptotic'] / times['plain']:5.1f}"
        )


if __name__ == "__main__":
    main()
