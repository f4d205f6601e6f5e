"""Point evaluators: what a sweep computes at each grid point, behind one contract.

The contract (:class:`ChunkEvaluator`)::

    evaluate_chunk(points: dict[str, np.ndarray], fixed: dict[str, float],
                   order: np.ndarray) -> dict[str, np.ndarray]

- ``points`` maps each varied parameter name to a 1-d float array of length n: the chunk's
  points, a rectangular block of neighbouring grid points flattened in C order.
- ``fixed`` holds every other parameter of ``quadbound.study.parameters.PARAMETERS`` (defaults
  filled in), as floats.
- ``order`` is a permutation of ``range(n)`` (int64): a path through the chunk on which
  consecutive points are grid neighbours (a boustrophedon). Evaluate along it, continuing from
  the previous point's solution, and start afresh at the chunk's first point: chunks are
  independent, so the result does not depend on how they are scheduled.
- Return one 1-d float array of length n per output (indexed like ``points``, not like
  ``order``), NaN where the evaluation failed, plus ``"status"``: an integer array, 0 where the
  point is ok and a positive failure code elsewhere (-1 is reserved for "not computed").

The outputs are those of ``quadbound.study.parameters.OUTPUTS``, unless the evaluator carries an
``outputs`` attribute (a tuple of names). Two more optional attributes: ``status_meanings``
(code -> message, written to the status attrs) and ``preflight()``, called once before a sweep
starts, which raises when the evaluator cannot run (so that nothing is started in vain).

An evaluator is a module-level function, given as an object or as an import path
``"package.module:function"``; ``functools.partial`` of one (keyword arguments only) is accepted,
and its keywords become part of the evaluator's name (and so of a store's identity).
"""

from __future__ import annotations

import functools
import importlib
import time
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import ParameterError
from ..status import CODES, stage_codes
from .parameters import OUTPUTS

DEFAULT_EVALUATOR = "quadbound.study.evaluate:gait_evaluate_chunk"
TOY_EVALUATOR = "quadbound.study.evaluate:toy_evaluate_chunk"


@runtime_checkable
class ChunkEvaluator(Protocol):
    """See the module docstring for the full contract."""

    def __call__(
        self, points: dict[str, np.ndarray], fixed: dict[str, float], order: np.ndarray
    ) -> dict[str, np.ndarray]: ...


# --- the real evaluator: a passive periodic gait by Newton, and its energetics -----------------


# the sweep's codes of the one status table (quadbound/status.py)
GAIT_STATUS_ENERGETICS = stage_codes("sweep")["no_energetics"]
GAIT_STATUS_STRIDE = stage_codes("sweep")["stride_failed"]
GAIT_STATUS_CROSSED = stage_codes("sweep")["crossed"]
_ENERGETICS_OUTPUTS = (
    "mechanical_loss",
    "ground_loss",
    "total_loss",
    "mechanical_cost",
    "ground_cost",
    "cost_of_locomotion",
    "specific_resistance",
    "hip_torque",
    "hip_speed_max",
)


# code -> meaning of the sweep's status, from the one status table (which imports nothing
# compiled, so that importing the study does not import the compiled solver: a test checks): the
# solver's failures (its codes, "no gait: " and its message), then the sweep's own codes
GAIT_STATUS_MEANINGS = {
    **{c.value: f"no gait: {c.message}" for c in CODES if c.stage == "solver"},
    **{c.value: c.message for c in CODES if c.stage == "sweep"},
}


def _gait_preflight() -> None:
    """Load (or compile) the solver and the energetics before a sweep starts, by evaluating
    the default point: local worker processes forked after this start with them loaded. On a
    cold cache they compile over forked processes first (quadbound.jit.compile_sweep_kernels)."""
    from ..jit import compile_sweep_kernels
    from .parameters import DEFAULTS

    compile_sweep_kernels()
    d = DEFAULTS
    points = {"r": np.array([d["r"]])}
    fixed = {k: v for k, v in d.items() if k != "r"}
    gait_evaluate_chunk(points, fixed, np.zeros(1, dtype=np.int64))


FAMILY_JUMP = 0.3  # rad: a larger change of (theta, gamma_b, gamma_f) between neighbours
MAX_RESTARTS = 32  # per chunk
RESTART_WINDOW = 64  # points re-solved at a time after a restart
REJOIN_TOLERANCE = 1e-8  # rad: two paths agree (Newton converges to 1e-10)


def _off_family(u: np.ndarray, outcome: np.ndarray, start: int, converged: int) -> int | None:
    """The first path index after ``start`` whose solution jumped from its predecessor's.

    A crossed leg (a touchdown angle < 0: a toe behind its hip) is no sign of another family:
    along a family the touchdown angles pass continuously through 0 (issue 14)."""
    ok = outcome[start:] == converged
    step = np.max(np.abs(np.diff(u[start:], axis=0)), axis=1)
    jumped = ok[1:] & ok[:-1] & (step > FAMILY_JUMP)
    flagged = np.flatnonzero(jumped)
    return None if flagged.size == 0 else start + 1 + int(flagged[0])


def _solve_one_family(solver, par, targets, tol, max_iterations, u_out, outcome, iterations):
    """``solve_path`` along the chunk, kept on the pronk-connected, uncrossed family.

    Continuation seeds Newton with the neighbour's solution; near another family's basin
    Newton can converge there (Fig. 9 had a stripe of crossed-leg solutions, back touchdown
    angle ~ -1 rad). Grid neighbours on one family differ by far less than FAMILY_JUMP, so a
    larger jump restarts the path at that point from the cold start (the pronk, then
    continuation in pitch rate, by arclength through folds) and continues from there; each
    restart is further along, so this ends (after MAX_RESTARTS at most); a restart re-solves
    the path only until it meets the old solutions again. Solutions with a crossed leg are
    kept (the family passes through gamma = 0; the sign of the touchdown angles labels them):
    GAIT_STATUS_CROSSED is no longer given (stores written before keep its meaning)."""
    solver.solve_path(par, targets, tol, max_iterations, u_out, outcome, iterations)
    n, start = len(par), 0
    for _ in range(MAX_RESTARTS):
        e = _off_family(u_out, outcome, start, solver.CONVERGED)
        if e is None:
            break
        # re-solve window by window until the new path meets the old one again: from there on
        # the old solutions were continued from the same point
        end = e
        while end < n:
            stop = min(n, end + RESTART_WINDOW)
            old_u, old_outcome = u_out[stop - 1].copy(), outcome[stop - 1]
            solver.solve_path(
                par[end:stop],
                targets[end:stop],
                tol,
                max_iterations,
                u_out[end:stop],
                outcome[end:stop],
                iterations[end:stop],
            )
            if outcome[stop - 1] == old_outcome and np.allclose(
                u_out[stop - 1], old_u, rtol=0.0, atol=REJOIN_TOLERANCE, equal_nan=True
            ):
                break
            end = stop
        start = e


def gait_evaluate_chunk(points, fixed, order):
    """The real evaluator (the default): passive periodic gaits by Newton, and their energetics.

    All the chunk's gaits are solved in ONE compiled ``_solver.solve_path`` call along
    ``order``: each point starts Newton from the previous point's solution (continuation from
    its grid neighbour); where that fails, at the chunk's first point and after any failure, it
    falls back on the cold start of ``quadbound.find_gait`` (the pronk, then continuation in
    pitch rate from 0). So the sweep follows the pronk-connected gait family: the continuation
    only seeds Newton, and the cold start is that family by construction. (Near a fold the
    neighbour's seed could, in principle, land on another branch; the cold start cannot.)

    For the converged points, as ``find_gait`` and ``quadbound.energetics`` (defaults:
    minimum-jerk swing, ground AUTO) compute them for one gait, but all at once: the losses
    by ``energetics_rows`` (whose recorded stride is the stride at each solution) and the
    stability Jacobians in one batch call (``fixedpoint.stability_rows``; where its polish
    fell back to the solver's point, ``multipliers_polished`` is 0).
    Status (the codes of quadbound/status.py): 0 ok; the solver's outcome codes 101-106 where
    no gait was found (all outputs NaN); 301 where a leg never touches down (gait outputs kept,
    the others NaN); 302 where the stride at the solution failed. A crossed leg (gamma_back or
    gamma_front < 0) is a label of the solution, not a cut (see :func:`_solve_one_family`);
    stores written before kept such points as 303. Stores written before the table used 1-6,
    7, 8, 9 (their attrs say so).
    """
    from ..energetics._energetics import (
        DEFAULT_SWING,
        ROW_LOSS_STRIDE,
        ROW_NO_STANCE,
        GroundMethod,
        energetics_rows,
    )
    from ..gait import _solver
    from ..gait.fixedpoint import MAX_ITERATIONS, TOLERANCE, stability_rows
    from ..gait.stride import ATOL, RTOL
    from ..model import dynamics as dyn
    from ..model.layout import A_TH

    order = np.asarray(order, dtype=np.int64)
    n = len(order)
    v = {k: np.full(n, float(fixed[k])) for k in fixed}
    v.update({k: np.asarray(points[k], float) for k in points})
    v = {k: a[order] for k, a in v.items()}  # along the path
    r, p, j, y, fr, w = (v[k] for k in ("r", "p", "j", "apex_height", "froude", "pitch_rate"))
    par = dyn.pack_parameters(r, p, j)
    targets = np.ascontiguousarray(np.stack([y, fr, w], axis=1))
    u_out = np.empty((n, 3))
    outcome = np.empty(n, dtype=np.int64)
    iterations = np.empty(n, dtype=np.int64)
    _solve_one_family(_solver, par, targets, TOLERANCE, MAX_ITERATIONS, u_out, outcome, iterations)

    res = {name: np.full(n, np.nan) for name in OUTPUTS}
    status = np.where(outcome == _solver.CONVERGED, 0, outcome).astype(np.int32)
    rows = np.flatnonzero(status == 0)
    apex = np.stack([y[rows], u_out[rows, 0], fr[rows], w[rows]], axis=1)  # A_Y, A_TH, ...
    gtd = np.ascontiguousarray(u_out[rows, 1:3])
    loss_names = ("leg_damping", "coulomb", "ground_stiffness", "ground_time_constant")
    en = energetics_rows(  # also the stride at each solution (recorded)
        np.stack([r[rows], p[rows], j[rows]], axis=1),
        fr[rows],
        apex,
        gtd,
        np.stack([v[k][rows] for k in loss_names], axis=1),
        swing=DEFAULT_SWING,
        swing_fraction=1.0,
        ground=GroundMethod.AUTO,
        rtol=RTOL,
        atol=ATOL,
    )
    failed = en["status"] == ROW_LOSS_STRIDE
    status[rows[failed]] = GAIT_STATUS_STRIDE
    status[rows[en["status"] == ROW_NO_STANCE]] = GAIT_STATUS_ENERGETICS
    rows, apex, gtd = rows[~failed], apex[~failed], gtd[~failed]
    en = {name: a[~failed] for name, a in en.items()}
    spectra = stability_rows(par[rows], apex, gtd)
    res["gamma_back"][rows], res["gamma_front"][rows] = gtd[:, 0], gtd[:, 1]
    res["theta_apex"][rows] = apex[:, A_TH]
    res["stride_time"][rows] = en["stride_time"]
    res["stable"][rows] = spectra.stable
    res["multipliers_polished"][rows] = spectra.polished
    scale = 2.0 * p[rows] / (en["stride_time"] * fr[rows])  # e* = (E*/T*)(2p/Fr), eq. (40)
    en["mechanical_cost"] = en["mechanical_loss"] * scale
    en["ground_cost"] = en["ground_loss"] * scale
    for name in _ENERGETICS_OUTPUTS:
        res[name][rows] = en[name]
    out = {name: np.empty(n) for name in OUTPUTS}
    for name in OUTPUTS:
        out[name][order] = res[name]  # back to the chunk's indexing
    out["status"] = np.empty(n, np.int32)
    out["status"][order] = status
    return out


def _attach(evaluator: Callable, **attributes: object) -> None:
    """Give ``evaluator`` the optional attributes of the protocol (module docstring)."""
    for name, value in attributes.items():
        setattr(evaluator, name, value)


_attach(gait_evaluate_chunk, preflight=_gait_preflight, status_meanings=GAIT_STATUS_MEANINGS)


# --- an analytic stand-in -------------------------------------------------------------------------

TOY_STATUS_NO_GAIT = 3
TOY_STATUS_MEANINGS = {TOY_STATUS_NO_GAIT: "toy: no gait (pitch rate too large for r and j)"}


def toy_evaluate_chunk(points, fixed, order, *, sleep: float = 0.0):
    """A cheap, deterministic analytic stand-in for the gait evaluator (NOT physics).

    Same contract and outputs as the real one. Its shapes are chosen to look like the paper's
    (mechanical cost falling and ground cost rising with r, so that an optimal r exists and
    moves up with b* and r_g; a cost minimum at pitch rate 0 and at a moderate Froude number);
    points with |pitch_rate| > 1.5 sqrt(j) (r/20)^(1/4) fail with status 3. Each point is a
    function of its own parameters only, so any chunking gives the same values.

    It checks the engine's side of the contract: ``order`` must be a permutation along which
    consecutive points differ in at most one parameter. ``sleep`` (s) is spent per point,
    walking along ``order``, to make sweeps slow enough to kill in tests.
    """
    names = list(points)
    n = len(next(iter(points.values())))
    order = np.asarray(order)
    if sorted(order.tolist()) != list(range(n)):
        raise ValueError("toy_evaluate_chunk: order is not a permutation of the chunk's points")
    if n > 1:
        stacked = np.stack([np.asarray(points[k])[order] for k in names])
        changed = (np.diff(stacked, axis=1) != 0).sum(axis=0)
        if (changed > 1).any():
            raise ValueError("toy_evaluate_chunk: consecutive points in order are not neighbours")
    if sleep > 0:
        for _ in order:
            time.sleep(sleep)
    v = {k: np.broadcast_to(np.asarray(fixed[k], float), (n,)) for k in fixed}
    v.update({k: np.asarray(points[k], float) for k in names})
    r, p, j, y = v["r"], v["p"], v["j"], v["apex_height"]
    fr, w, b = v["froude"], v["pitch_rate"], v["leg_damping"]
    fc, rg, tau = v["coulomb"], v["ground_stiffness"], v["ground_time_constant"]

    w2 = w * w
    gamma0 = np.arcsin(np.clip(0.35 * np.sqrt(20.0 / r) * (fr / 1.5) ** 0.3, -0.95, 0.95))
    gamma_back = gamma0 + 0.06 * w / np.sqrt(j)
    gamma_front = gamma0 - 0.06 * w / np.sqrt(j)
    theta_apex = 0.015 * w * p
    flight = 2.0 * np.sqrt(2.0 * np.maximum(y - np.cos(gamma0), 1e-3))
    stance = np.pi / np.sqrt(r) * (1.0 + 0.05 * w2)
    stride_time = flight + stance
    speed = (0.5 + 0.3 * fr * fr) / fr
    mech_cost = (b * 1.7 + 1.0 * fc) * (20.0 / r) * (1.0 + 0.6 * w2 / j) * speed * (0.7 + p) ** 2
    ground_cost = (
        1.6 * (r / rg) * (1.0 + 10.0 * tau) * (1.0 - 0.15 * w2 / (1.0 + w2)) * speed / (0.4 + p)
    )
    cost = mech_cost + ground_cost
    per_cost = stride_time * fr / (2.0 * p)  # E* = e* T* Fr / (2p)
    mech_loss = mech_cost * per_cost
    ground_loss = ground_cost * per_cost
    total = mech_loss + ground_loss
    out = {
        "gamma_back": gamma_back,
        "gamma_front": gamma_front,
        "theta_apex": theta_apex,
        "stride_time": stride_time,
        "mechanical_loss": mech_loss,
        "ground_loss": ground_loss,
        "total_loss": total,
        "mechanical_cost": mech_cost,
        "ground_cost": ground_cost,
        "cost_of_locomotion": cost,
        "specific_resistance": total / (fr * stride_time),
        "hip_torque": total / (4.0 * gamma0) * (1.0 + 0.2 * np.abs(w)),
        "hip_speed_max": 2.0 * gamma0 / stance * (1.0 + 0.3 * np.abs(w)),
        "stable": (np.abs(w) < 1.0).astype(float),
        "multipliers_polished": np.full_like(w, np.nan),  # no multipliers computed
    }
    ok = np.abs(w) <= 1.5 * np.sqrt(j) * (r / 20.0) ** 0.25
    status = np.where(ok, 0, TOY_STATUS_NO_GAIT).astype(np.int32)
    out = {k: np.where(ok, np.asarray(a, float), np.nan) for k, a in out.items()}
    out["status"] = status
    return out


_attach(toy_evaluate_chunk, status_meanings=TOY_STATUS_MEANINGS)


# --- resolving an evaluator -----------------------------------------------------------------------


def resolve_evaluator(evaluator) -> tuple[Callable[..., dict], str]:
    """(callable, name) of an evaluator given as ``"module:function"``, a module-level function
    or a ``functools.partial`` of one with keyword arguments. Bad ones raise ParameterError."""
    if isinstance(evaluator, str):
        return _import(evaluator), evaluator
    if isinstance(evaluator, functools.partial):
        if evaluator.args:
            raise ParameterError(
                "evaluator: a functools.partial may bind keyword arguments only, "
                f"got positional {evaluator.args!r}"
            )
        _, base = resolve_evaluator(evaluator.func)
        kw = ", ".join(f"{k}={v!r}" for k, v in sorted(evaluator.keywords.items()))
        return evaluator, f"{base}({kw})"
    if not callable(evaluator):
        raise ParameterError(
            f"evaluator = {evaluator!r} is invalid: give 'module:function' or a function"
        )
    module = getattr(evaluator, "__module__", None)
    qualname = getattr(evaluator, "__qualname__", None)
    if not module or not qualname or "<" in qualname:
        raise ParameterError(
            f"evaluator = {evaluator!r} is invalid: it must be a module-level function "
            "(worker processes import it by name)"
        )
    name = f"{module}:{qualname}"
    try:
        found = _import(name)
    except ParameterError:
        found = None
    if found is not evaluator:
        raise ParameterError(
            f"evaluator = {evaluator!r} is invalid: {name} does not import back to it; "
            "give a module-level function"
        )
    return evaluator, name


@functools.lru_cache(maxsize=32)
def _import(path: str):
    module_name, sep, attr = path.partition(":")
    if not sep or not module_name or not attr:
        raise ParameterError(
            f"evaluator = '{path}' is invalid: write it as 'package.module:function'"
        )
    try:
        obj = importlib.import_module(module_name)
    except ImportError as exc:
        raise ParameterError(f"evaluator '{path}': cannot import {module_name}: {exc}") from None
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise ParameterError(
                f"evaluator '{path}': {module_name} has no attribute '{attr}'"
            ) from None
    if not callable(obj):
        raise ParameterError(f"evaluator '{path}' is not callable")
    return obj


def evaluator_attribute(evaluator, name: str, default=None):
    """An optional attribute of an evaluator (looked up through functools.partial)."""
    while isinstance(evaluator, functools.partial):
        if hasattr(evaluator, name):
            break
        evaluator = evaluator.func
    return getattr(evaluator, name, default)


def output_names(evaluator) -> tuple[str, ...]:
    """The outputs an evaluator declares (its ``outputs`` attribute), or the default OUTPUTS."""
    names = evaluator_attribute(evaluator, "outputs")
    if names is None:
        return tuple(OUTPUTS)
    names = tuple(str(n) for n in names)
    if "status" in names or len(set(names)) != len(names) or not names:
        raise ParameterError(
            f"evaluator outputs {names!r} are invalid: distinct names, without 'status'"
        )
    return names


def evaluate_points(evaluator, points: dict, fixed: dict) -> dict[str, np.ndarray]:
    """Call ``evaluator`` on arbitrary points, each as its own one-point chunk (for checks)."""
    fn, _ = resolve_evaluator(evaluator)
    n = len(next(iter(points.values())))
    rows = []
    for i in range(n):
        one = {k: np.asarray(v, float)[i : i + 1] for k, v in points.items()}
        rows.append(fn(one, dict(fixed), np.zeros(1, dtype=np.int64)))
    return {k: np.concatenate([np.asarray(r[k]) for r in rows]) for k in rows[0]}
