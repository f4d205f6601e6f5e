"""The design search of section 10: shapes x catalogue drives -> the optimal robot.

1. **Shapes.** The passive gait and its energetics at every point of the shape grid (r, p and
   optionally j or a gait target such as the Froude number), by the study's sweep
   (:func:`quadbound.study.run`): the cost of locomotion e* and the hip demand (tau*, omega*).
2. **Drives.** Every compatible catalogue motor/gearhead pair (:func:`quadbound.drive.combine`)
   sized for the target mass at every shape (eqs. 48-55, :func:`quadbound.drive.size_pairs`).
   By default each pair's own catalogue ratings set its limits (efficiency, gearhead mass, speed
   and continuous torque: the drive one buys must carry the demand by its data sheet); the
   paper's method, limits from the scaling factors of Table 3, is ``DriveLimits.FACTORS``. Pairs
   whose sizing inputs are identical give identical robots: each such class is sized once and
   represented by its lightest catalogue pair; counts always refer to all pairs.
3. **Feasibility**, per (shape, pair), first failing reason: no gait at the shape; negative
   payload (the four drives outweigh the robot); over the target mass (the gearhead speed limit
   (51) forces a leg length whose density-law mass exceeds the target; the paper keeps the mass
   ratio at or below eq. (48)); motor overload (eq. 46 >= 1).
4. **Index.** P.I. of eq. (56) over the feasible evaluations. The cost depends on the shape only,
   so at each shape the pair with the largest payload has the shape's largest index: the map of
   Fig. 17 is that per-shape maximum, and the optimum is its maximum.
5. **Beyond the weighted sum.** The Pareto front of payload against cost (and speed in m/s when
   the Froude number is varied), over each shape's best pair; the optimum's sensitivity to the
   weights (w_e from 0 to 1 at the same total) and to the body density rho.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping

import numpy as np
import xarray as xr

from .. import defaults
from ..control import design_control_of
from ..drive import (
    DriveLimits,
    get_factors,
)
from ..energetics import Losses, active_gait
from ..errors import (
    NoSolution,
    ParameterError,
    ParameterRangeWarning,
    check_member,
    check_positive,
)
from ..gait import GaitTargets, find_gait
from ..jit import NICE_STEP, in_background
from ..model import Shape
from ..robot.build import describe
from ..robot.dynamics import compile_machine_model, warm_machine_model
from .checks import (
    COSTS,
    MachineChecks,
    check_cost,
)
from .details import optimum_details
from .drives import (
    _catalogue,
    _demand,
    _Drives,
    drive_classes,
)
from .honest import held_torque
from .index import check_weights
from .on_machine import MachineEvaluation, best_on_machine, orbit_record
from .on_machine import evaluate as evaluate_on_machine
from .point import DEFAULT_LIMITS, design_point
from .reasons import CODES, FEASIBLE, NO_ACTIVE, REASONS
from .result import Candidate, Design, DesignInputs, Screening
from .trade_offs import Ranking, _density_sensitivity, _optimum, _pareto, _weight_sensitivity

DEFAULT_GRID = {"r": np.linspace(*defaults.GRID_R), "p": np.linspace(*defaults.GRID_P)}
DEFAULT_GAIT = GaitTargets(defaults.APEX_HEIGHT, defaults.FROUDE, defaults.PITCH_RATE)
DEFAULT_LOSSES = Losses(**defaults.LOSSES)
DENSITY_FACTORS = (0.5, 0.75, 1.0, 1.5, 2.0)
SHAPE_NAMES = ("r", "p", "j")
GAIT_NAMES = ("apex_height", "froude", "pitch_rate")


def design(
    target_mass: float = defaults.TARGET_MASS,
    *,
    gait: GaitTargets | Mapping | None = None,
    losses: Losses | None = None,
    catalogue=None,
    weights=defaults.WEIGHTS,
    grid: Mapping | None = None,
    j: float = defaults.GRID_J,
    factors: str = defaults.FACTORS,
    limits: DriveLimits | str = DEFAULT_LIMITS,
    rho: float = defaults.BODY_DENSITY,
    g: float = defaults.GRAVITY,
    cost: str = defaults.COST,
    checks: MachineChecks | None = None,
    densities=None,
    workers: int | None = 1,
    store=None,
    progress=None,
    screen=None,
    candidates: int = defaults.CANDIDATES,
    on_machine: bool | None = None,
    log=None,
) -> Design:
    """The optimal robot of ``target_mass`` (kg) over a shape grid and a drive catalogue.

    ``gait``: apex targets (GaitTargets or a mapping with apex_height, froude, pitch_rate;
    default 1.2, 1.5, 1.0); ``losses``: default b* 0.1, r_g 100, tau_g* 0.01; ``catalogue``: see
    :func:`_catalogue` (default: the shipped maxon motors and gearheads, compatible pairs);
    ``weights`` (w_e, w_p) of eq. (56); ``grid``: values of r, p (and j, apex_height, froude or
    pitch_rate when varied), default {default_grid}; ``j`` when not varied;
    ``factors`` "paper" (Table 3) or "refit"; ``limits`` a :class:`~quadbound.drive.DriveLimits`
    (or its name): CATALOGUE (each pair's ratings, default) or FACTORS (the paper's method; see
    :func:`quadbound.drive.size_pairs`); ``rho``
    the body density (kg/m^3); ``cost`` the cost measure of eq. (56): "specific_resistance"
    (E / (m g distance), default) or "paper" (e* of eq. 40); ``checks``: the geometric and
    torque limits of :class:`MachineChecks` (default: its defaults; ``MachineChecks.paper()``
    drops them); ``densities`` the rho values of the sensitivity study (default
    rho x 0.5, 0.75, 1, 1.5, 2); ``workers``, ``store`` and ``progress`` as for
    :func:`quadbound.study.sweep`. ``screen``: a machine check of the ``candidates`` best
    designs (a callable taking a list of :class:`Candidate` and returning their
    :class:`Screening`, e.g. quadbound.machine.loop.mujoco_screen()); the design is then the
    best that passes (the best, with its failed screening, when none does). ``on_machine``:
    every shape screened on the machine model and the ``candidates`` best evaluated on it in
    full, the drives sized again on its demand (design/on_machine.py; default: with a
    ``screen`` and legs with mass); ``log`` gets the screen's line and a line per shape
    evaluated in full.

    Raises ParameterError on bad input and when no evaluation is feasible (naming the reasons).
    """
    import time

    from ..study import run

    timings = {}
    t0 = time.perf_counter()
    target = check_positive("target_mass", target_mass)
    weights = check_weights(weights)
    cost_name = COSTS[check_cost(cost)]
    checks = MachineChecks() if checks is None else checks
    if not isinstance(checks, MachineChecks):
        raise ParameterError(f"checks = {checks!r} is invalid: it must be a MachineChecks")
    targets = _gait_targets(gait)
    losses = DEFAULT_LOSSES if losses is None else losses
    if not isinstance(losses, Losses):
        raise ParameterError(f"losses = {losses!r} is invalid: it must be a quadbound.Losses")
    f = get_factors(factors)
    limits = check_member("limits", limits, DriveLimits)
    rho = check_positive("rho", rho)
    g = check_positive("g", g)
    if screen is not None and (
        isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < 1
    ):
        raise ParameterError(f"candidates = {candidates!r} is invalid: it must be an integer >= 1")
    densities = tuple(rho * x for x in DENSITY_FACTORS) if densities is None else densities
    densities = tuple(check_positive("densities", d) for d in np.atleast_1d(densities))
    grid = dict(DEFAULT_GRID if grid is None else grid)
    unknown = set(grid) - set(SHAPE_NAMES) - set(GAIT_NAMES)
    if unknown:
        raise ParameterError(
            f"grid parameter {sorted(unknown)[0]!r} is unknown: a design grid "
            f"varies {', '.join(SHAPE_NAMES + GAIT_NAMES)}"
        )
    pairs, source = _catalogue(catalogue, allow_sensorless=checks.allow_sensorless)
    if len(pairs) == 0:
        raise ParameterError(f"the catalogue ({source}) has no compatible motor/gearhead pair")

    fixed = {
        "j": check_positive("j", j),
        "apex_height": targets.apex_height,
        "froude": targets.froude,
        "pitch_rate": targets.pitch_rate,
        "leg_damping": losses.leg_damping,
        "coulomb": losses.coulomb,
        "ground_stiffness": losses.ground_stiffness,
        "ground_time_constant": losses.ground_time_constant,
    }
    for name in grid:
        fixed.pop(name, None)
    if on_machine is None:
        on_machine = screen is not None and checks.leg_mass_fraction > 0
    # the machine model's kernels compile in a child beside the grid's (a cold cache)
    machine_compiled = warm_machine_model() if on_machine else (lambda: None)
    sweep = run(grid, fixed, workers=workers, store=store, progress=progress)
    ds = sweep.dataset
    timings["gaits"] = time.perf_counter() - t0

    t1 = time.perf_counter()
    reps_idx, _, sizes = drive_classes(pairs, limits)
    reps = pairs.take(reps_idx)
    flat = _flat_inputs(ds, fixed)
    demand, stride_checks = _demand(ds, flat, checks)
    timings["checks"] = time.perf_counter() - t1
    costs = {name: ds[var].values.reshape(-1) for name, var in COSTS.items()}
    ranking = Ranking(flat, costs, cost, weights, demand, reps, sizes, target, f, limits, g, checks)
    drives = ranking.drives_at(rho)
    counts = {REASONS[k]: int(drives.counts[k]) for k in REASONS}
    inputs = DesignInputs(
        target_mass=target,
        gait=targets,
        losses=losses,
        weights=weights,
        grid={k: tuple(float(x) for x in ds[k].values) for k in grid},
        j=fixed.get("j", math.nan),
        factors=f.name,
        limits=limits,
        rho=rho,
        g=g,
        catalogue=source,
        pairs=len(pairs),
        cost=check_cost(cost),
        checks=checks,
    )
    timings["drives"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    point_args = (ds, losses, rho)
    count = candidates if screen is not None or on_machine else 1
    evaluations: dict[int, MachineEvaluation] = {}
    if on_machine:
        machine_compiled()
        compile_machine_model()  # loaded here: the screen's forked parts inherit it
        chosen, evaluations = _on_machine(ranking, drives, counts, point_args, count, inputs, log)
    else:
        chosen = _best_shapes(ranking, drives, counts, point_args, count)
    if not chosen:
        raise NoSolution(_no_design_message(target, counts))
    screening: tuple[tuple[Candidate, Screening], ...] = ()
    best, point, _ = chosen[0]
    # the density sensitivity's drives (the demand is final here) beside the MuJoCo check,
    # niced as its second candidate: its first, which the design waits for, keeps a core
    others = [d for d in densities if d != rho]
    sized = in_background(
        lambda: {d: ranking.drives_at(d, exhaustive=False) for d in others}, nice=NICE_STEP
    )
    if screen is not None:
        best, point, screening = _screened(chosen, screen, inputs, evaluations)
    pi = ranking.index(drives)
    fixed_point, gait_energetics, sheet = point
    speed = flat["froude"] * np.sqrt(g * drives.leg_length)
    shapes = _shape_dataset(ds, drives, pi, speed, reps_idx, stride_checks, demand)
    # the design's own rejections (no active gait; failed in MuJoCo), for the other optima
    runs_actively = _runs_actively(ranking, ds, losses)
    failed = {c.index for c, r in screening if r.rejected}

    def accept(k) -> bool:
        return int(k) not in failed and runs_actively(k)

    cost_optima = {
        name: ranking.optimum_row(ranking.index(drives, cost=name), drives, accept)[1]
        for name in costs
    }
    index = dict(
        zip(ds.status.dims, (int(i) for i in np.unravel_index(best, ds.status.shape)), strict=True)
    )
    index["pair"] = int(reps_idx[drives.best[best]])
    pareto = _pareto(shapes, cost_name, "froude" in grid)
    w_sens = _weight_sensitivity(ranking, drives, accept)
    d_sens = _density_sensitivity(ranking, densities, known={**sized(), rho: drives}, accept=accept)
    timings["optimum"] = time.perf_counter() - t2
    t3 = time.perf_counter()
    details = optimum_details(
        inputs,
        shapes,
        pairs,
        sheet,
        index,
        fixed_point,
        gait_energetics,
        held_torque(sheet, checks),
        reps_idx,
    )
    timings["details"] = time.perf_counter() - t3
    robot = describe({**sheet.to_dict(), "inputs": inputs.to_dict()})
    t4 = time.perf_counter()
    control = design_control_of(fixed_point, losses, sheet)
    timings["control"] = time.perf_counter() - t4
    timings["total"] = time.perf_counter() - t0
    return Design(
        inputs,
        shapes,
        pairs,
        sheet,
        index,
        counts,
        pareto,
        w_sens,
        d_sens,
        timings,
        fixed_point,
        gait_energetics,
        cost_optima,
        details,
        robot,
        screening,
        control,
        evaluations,
    )


def _table_codes(reasons: np.ndarray) -> np.ndarray:
    """Reason positions (-1 none) as codes of the status table (0 none)."""
    return np.where(reasons >= 0, np.asarray(CODES)[np.maximum(reasons, 0)], 0)


def _range_text(first: float, last: float, count: int) -> str:
    """A grid's (first, last, count) as the docstrings write it: "10-30 (21)"."""
    return f"{first:g}-{last:g} ({count})"


# the default grid in design()'s docstring is quadbound.defaults'
design.__doc__ = (design.__doc__ or "").format(
    default_grid=f"r {_range_text(*defaults.GRID_R)}, p {_range_text(*defaults.GRID_P)}"
)


def _gait_targets(gait) -> GaitTargets:
    if gait is None:
        return DEFAULT_GAIT
    if isinstance(gait, GaitTargets):
        return gait
    if isinstance(gait, Mapping):
        extra = set(gait) - set(GAIT_NAMES)
        if extra:
            raise ParameterError(
                f"gait key {sorted(extra)[0]!r} is unknown: it must be one of "
                f"{', '.join(GAIT_NAMES)}"
            )
        d = DEFAULT_GAIT
        return GaitTargets(
            gait.get("apex_height", d.apex_height),
            gait.get("froude", d.froude),
            gait.get("pitch_rate", d.pitch_rate),
        )
    raise ParameterError(f"gait = {gait!r} is invalid: it must be a GaitTargets or a mapping")


def _flat_inputs(ds: xr.Dataset, fixed: dict) -> dict[str, np.ndarray]:
    """Every shape and gait parameter at every grid point, flattened in C order."""
    shape = ds.status.shape
    out = {}
    for name in SHAPE_NAMES + GAIT_NAMES:
        if name in ds.dims:
            grid_values = ds[name].broadcast_like(ds.status).transpose(*ds.status.dims)
            out[name] = grid_values.values.reshape(-1)
        else:
            out[name] = np.full(int(np.prod(shape)), float(fixed[name]))
    return out


def _shape_dataset(ds, drives: _Drives, pi, speed, reps_idx, sc, demand) -> xr.Dataset:
    dims, shape = ds.status.dims, ds.status.shape
    m = demand.machine  # (NaN where the machine model did not evaluate the shape)
    pair = np.where(drives.best >= 0, reps_idx[np.maximum(drives.best, 0)], -1)
    new = {
        "payload": (drives.payload, "kg", "payload of the shape's best drive, eq. (55)"),
        "drive": (pair, "1", "index of the shape's best drive into Design.pairs (-1: none)"),
        "feasible_pairs": (drives.feasible_pairs, "1", "catalogue pairs feasible at the shape"),
        "performance_index": (pi, "1", "eq. (56) with the shape's best drive (maximised)"),
        "leg_length": (drives.leg_length, "m", "l0 = L s_m with the best drive"),
        "robot_mass": (drives.robot_mass, "kg", "M m_m with the best drive"),
        "speed": (speed, "m/s", "Fr sqrt(g l0) with the best drive"),
        "binding": (drives.binding.astype(str), "", "binding sizing limit of the best drive"),
        "toe_gap": (sc.toe_gap, "l0", "least front-toe minus back-toe distance over the stride"),
        "hip_height_min": (sc.hip_height, "l0", "least hip height over the stride"),
        "hip_angle_max": (sc.hip_angle, "rad", "largest |hip angle| over the stride"),
        "hip_torque_rms": (sc.torque_rms, "m g l0", "RMS hip torque over the stride, per hip"),
        "hip_torque_peak": (sc.torque_peak, "m g l0", "peak hip torque over the stride, per hip"),
        "machine_torque_rms_ratio": (
            m[:, 0] / m[:, 3],
            "1",
            "machine model's RMS hip torque over the template's (its drive's rotor reflected)",
        ),
        "machine_torque_peak_ratio": (
            m[:, 1] / m[:, 4],
            "1",
            "machine model's peak hip torque over the template's (its drive's rotor reflected)",
        ),
        "machine_speed_peak_ratio": (
            m[:, 2] / demand.omega,
            "1",
            "machine model's peak hip speed over the template's",
        ),
        "geometry_reason": (
            _table_codes(demand.rejected),
            "1",
            "failed geometric check (status table code; 0: none)",
        ),
    }
    out = ds.copy()
    for name, (values, units, description) in new.items():
        out[name] = (
            dims,
            np.asarray(values).reshape(shape),
            {"units": units, "description": description},
        )
    return out


MAX_ACTIVE_TRIES = 20  # shapes tried, best first, for one whose gait also runs actively


def _optimum_with_active_gait(ranking: Ranking, drives: _Drives, counts, point_args, exclude=()):
    """The best shape by eq. (56) whose gait also runs as an active gait (constant hip torques
    replacing the losses: the paper's premise, section 9), with its gait, energetics and sheet.

    A shape whose passive gait has no active twin is moved, in place, from the feasible count
    to NO_ACTIVE and out of ``drives`` and the demand's solved shapes; the next best is tried.
    ``point_args``: (the sweep's dataset, losses, rho); ``exclude``: shapes not to return (those
    already taken). Returns (index, point, P.I.), index None when no feasible shape is left; the
    P.I. is every shape's (``exclude`` not applied)."""
    for _ in range(MAX_ACTIVE_TRIES):
        pi = ranking.index(drives)
        ranked = pi.copy()
        ranked[list(exclude)] = np.nan
        best = _optimum(ranked)
        if best is None:
            return None, None, pi
        point = _optimum_point(ranking, best, int(drives.best[best]), float(pi[best]), *point_args)
        if math.isfinite(point[2].active_hip_torque):
            return best, point, pi
        drives.reject(best, NO_ACTIVE, counts)
        ranking.demand.solved[best] = False
    raise ParameterError(
        f"no active gait at the {MAX_ACTIVE_TRIES} best shapes: constant hip torques cannot "
        "keep their passive gaits running with these losses"
    )


def _best_shapes(ranking: Ranking, drives: _Drives, counts, point_args, count: int) -> list:
    """The ``count`` best shapes with an active gait, [(index, point, P.I.)], best first."""
    chosen: list = []
    while len(chosen) < count:
        best, point, pi = _optimum_with_active_gait(
            ranking, drives, counts, point_args, exclude=[c[0] for c in chosen]
        )
        if best is None:
            break
        chosen.append((best, point, pi))
    return chosen


def _on_machine(
    ranking: Ranking,
    drives: _Drives,
    counts,
    point_args,
    count: int,
    inputs: DesignInputs,
    log=None,
):
    """The ``count`` best shapes after every shape's screen and their full evaluation on the
    machine model (design/on_machine.py), their points' sheets with the machine's demand; and
    the evaluations."""
    leg = inputs.to_dict()

    def choose(n: int) -> list:
        return _best_shapes(ranking, drives, counts, point_args, n)

    def at(k: int, drive: int, point, near) -> MachineEvaluation:
        return evaluate_on_machine(k, drive, point, leg, near)

    ds, losses, rho = point_args
    pi = ranking.index(drives)

    def screen_at(k: int, near) -> MachineEvaluation:
        drive = int(drives.best[k])
        point = _optimum_point(ranking, k, drive, float(pi[k]), ds, losses, rho, premise=False)
        return evaluate_on_machine(k, drive, point, leg, near, screen=True)

    if log is not None:
        log(
            "machine model: every shape screened, then the "
            f"{count} best evaluated in full (its kernels compiled on a first run)"
        )
    chosen, done = best_on_machine(
        ranking, drives, counts, rho, choose, at, count, log, screen_at=screen_at
    )
    out = []
    for k, point, pi in chosen:
        drive = int(drives.best[k])
        ev = done.get(k)
        if ev is not None and ev.ok and ev.drive != drive:
            # the rounds ran out with this shape's best drive changed by its last sizing: its
            # orbit again with that drive's rotor, the drive kept (its sheet checks the limits)
            template = _optimum_point(ranking, k, drive, float(pi[k]), ds, losses, rho)
            again = at(k, drive, template, ev)
            if log is not None:
                log(again.line() + " (again: the drive its sizing chose last)")
            if again.ok:
                ev = done[k] = again
        if ev is not None and ev.demand is not None:
            point = _optimum_point(
                ranking, k, drive, float(pi[k]), ds, losses, rho, demand=ev.demand
            )
        out.append((k, point, pi))
    return out, done


def _screened(chosen: list, screen, inputs: DesignInputs, evaluations: dict):
    """The shapes ``chosen`` [(index, point, P.I.)], best first, run through ``screen`` (a
    list of Candidate -> a list of Screening, in the same order; each with its machine
    ``evaluations``' orbit where it has one); the best that passes is the design's, else the
    best. Returns (index, point, the candidates with their screenings)."""
    candidates = [
        Candidate(
            rank=k + 1,
            index=int(i),
            sheet=pt[2],
            performance_index=float(pt[2].performance_index),
            robot=describe({**pt[2].to_dict(), "inputs": inputs.to_dict()}),
            orbit=orbit_record(evaluations.get(int(i))),
        )
        for k, (i, pt, _) in enumerate(chosen)
    ]
    results = tuple(screen(candidates))
    if len(results) != len(candidates):
        raise RuntimeError(f"the screen returned {len(results)} results for {len(candidates)}")
    screened = tuple(zip(candidates, results, strict=True))
    passing = [k for k, (_, r) in enumerate(screened) if r.passed]
    k = passing[0] if passing else 0
    index, point, _ = chosen[k]
    return index, point, screened


def _runs_actively(ranking: Ranking, ds, losses):
    """``accept(k)``: whether shape k's gait also runs as an active gait (the test
    :func:`_optimum_with_active_gait` applies to the design's optimum), cached per shape, for
    the trade-offs' optima (the other cost measure, the weights, the densities)."""
    seen: dict[int, bool] = {}
    flat = ranking.flat

    def accept(k) -> bool:
        k = int(k)
        if k not in seen:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ParameterRangeWarning)
                shape = Shape(flat["r"][k], flat["p"][k], flat["j"][k])
                guess = tuple(
                    float(ds[n].values.reshape(-1)[k])
                    for n in ("theta_apex", "gamma_back", "gamma_front")
                )
                fp = find_gait(
                    shape,
                    flat["apex_height"][k],
                    flat["froude"][k],
                    flat["pitch_rate"][k],
                    guess=guess,
                )
                ok = bool(fp.ok)
                if ok:
                    active = active_gait(fp, losses)
                    ok = bool(active.ok and math.isfinite(active.hip_torque_with_ground))
            seen[k] = ok
        return seen[k]

    return accept


def _optimum_point(ranking: Ranking, best, rep, pi, ds, losses, rho, demand=None, premise=True):
    """The optimum's gait, energetics and sheet, Newton started from the sweep's solution
    (``demand`` and ``premise``: design_point's)."""
    flat = ranking.flat
    with warnings.catch_warnings():  # the design states its grid's range (outside_paper_range)
        warnings.simplefilter("ignore", ParameterRangeWarning)
        shape = Shape(flat["r"][best], flat["p"][best], flat["j"][best])
    targets = GaitTargets(flat["apex_height"][best], flat["froude"][best], flat["pitch_rate"][best])
    guess = tuple(
        float(ds[k].values.reshape(-1)[best]) for k in ("theta_apex", "gamma_back", "gamma_front")
    )
    return design_point(
        shape,
        targets,
        losses,
        ranking.target,
        ranking.reps.take([rep]),
        factors=ranking.factors,
        limits=ranking.limits,
        rho=rho,
        g=ranking.g,
        guess=guess,
        performance_index=pi,
        checks=ranking.checks,
        cost=ranking.cost,
        demand=demand,
        premise=premise,
    )


def _no_design_message(target: float, counts: dict[str, int]) -> str:
    total = sum(counts.values())
    worst = sorted(((v, k) for k, v in counts.items() if v), reverse=True)
    why = "; ".join(f"{k}: {v} of {total}" for v, k in worst)
    if counts.get(REASONS[FEASIBLE]):  # feasible pairs exist, none can be ordered
        why += " (no feasible pair is orderable: id_kind none)"
    return f"no feasible design for target_mass = {target:g} kg: {why}"
