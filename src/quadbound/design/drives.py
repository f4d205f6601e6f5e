"""The drives of the design search: catalogue pairs in classes of identical sizing inputs, each
class sized at every shape (eqs. 48-55) against the shape's hip demand over the stride."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from ..drive import (
    LIMITS,
    DriveLimits,
    DrivePairs,
    GearheadCatalogue,
    MotorCatalogue,
    combine,
    load_gearheads,
    load_motors,
    size_pairs,
)
from ..errors import ParameterError
from .checks import (
    COSTS,
    MachineChecks,
    drive_torques,
    geometry_failures,
    reflected_inertia,
    shape_checks,
    torque_demand,
)
from .reasons import (
    FEASIBLE,
    GEOMETRY_CODES,
    NO_GAIT,
    OVER_MASS,
    OVERLOAD,
    PAYLOAD_NEGATIVE,
    REASONS,
)

SIZING_CODES = (FEASIBLE, OVERLOAD, OVER_MASS, PAYLOAD_NEGATIVE)  # the reasons a sizing gives
# (shape, drive) evaluations sized at once: the sizing's ~30 arrays of 2 MB stay in the caches
# (measured on the default design's 399 shapes x 35k classes: 0.52 s, against 2.0 s at 2M)
_CHUNK = 250_000
_BLOCK = 1024  # drive classes per block when only the best drive is wanted


def _catalogue(catalogue, allow_sensorless: bool = False) -> tuple[DrivePairs, str]:
    """Compatible pairs from ``catalogue``: None (shipped), DrivePairs, (motors, gearheads), or a
    path: a CSV of motors or of gearheads (the other shipped) or a folder with motors.csv and/or
    gearheads.csv. Pairs with a sensorless motor are left out unless ``allow_sensorless``: a
    hip servo needs the rotor's position (:attr:`MotorCatalogue.sensorless`)."""
    pairs, source = _all_pairs(catalogue)
    if allow_sensorless:
        return pairs, source
    sensed = ~np.asarray(pairs.motor_sensorless, dtype=bool)
    left_out = int((~sensed).sum())
    if left_out and not sensed.any():
        raise ParameterError(
            f"the catalogue ({source}) has only sensorless motors ({left_out} pairs): hips need "
            "position sensing; --allow-sensorless (allow_sensorless=True) admits them"
        )
    return (pairs.take(np.flatnonzero(sensed)), source) if left_out else (pairs, source)


def _all_pairs(catalogue) -> tuple[DrivePairs, str]:
    """The compatible pairs of ``catalogue`` (see :func:`_catalogue`), sensorless or not."""
    if catalogue is None:
        return combine(), "shipped catalogue"
    if isinstance(catalogue, DrivePairs):
        return catalogue, "given pairs"
    if isinstance(catalogue, tuple) and len(catalogue) == 2:
        return combine(*catalogue), "given motors and gearheads"
    path = Path(catalogue)
    motors, gearheads = None, None
    if path.is_dir():
        if (path / "motors.csv").exists():
            motors = MotorCatalogue.from_csv(path / "motors.csv")
        if (path / "gearheads.csv").exists():
            gearheads = GearheadCatalogue.from_csv(path / "gearheads.csv")
        if motors is None and gearheads is None:
            raise ParameterError(
                f"catalogue = {str(path)!r}: the folder has no motors.csv or gearheads.csv"
            )
    elif path.is_file():
        header = path.read_text(encoding="utf-8-sig").split("\n", 1)[0]
        if "reduction" in header.split(","):
            gearheads = GearheadCatalogue.from_csv(path)
        else:
            motors = MotorCatalogue.from_csv(path)
    else:
        raise ParameterError(f"catalogue = {str(path)!r} is neither a file nor a folder")
    pairs = combine(motors or load_motors(), gearheads or load_gearheads())
    return pairs, str(path)


def drive_classes(
    pairs: DrivePairs, limits: DriveLimits
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Representatives (the lightest orderable pair of each class of identical sizing inputs, the
    lightest pair where none is orderable), the class of every pair and the class sizes."""
    # the rotor inertia loads the swing (design/checks.py): drives differing in it differ
    cols = [
        pairs.motor_mass_kg,
        pairs.motor_size_m,
        pairs.reduction,
        pairs.stages,
        pairs.rotor_inertia_kg_m2,
    ]
    if limits.own_ratings:
        cols += [
            pairs.efficiency,
            pairs.gearhead_mass_kg,
            pairs.no_load_speed_rad_s,
            pairs.max_input_speed_rad_s,
            pairs.stall_torque_Nm,
            pairs.max_cont_torque_Nm,
            pairs.output_peak_torque_Nm,
        ]
    keys = np.nan_to_num(np.stack(cols, axis=1), nan=-1.0)
    _, cls, sizes = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    cls = cls.reshape(-1)
    order = np.lexsort((pairs.drive_mass_kg, ~pairs.orderable, cls))  # orderable, lightest 1st
    first = np.ones(len(order), dtype=bool)
    first[1:] = cls[order][1:] != cls[order][:-1]
    return order[first], cls, sizes


@dataclass(frozen=True)
class _Drives:
    """Per shape: best class, its payload, its sizing of interest, feasible pair count and its
    evaluation counts per reason (``shape_counts``, shapes x REASONS); ``counts`` their sum."""

    best: np.ndarray
    payload: np.ndarray
    leg_length: np.ndarray
    robot_mass: np.ndarray
    binding: np.ndarray
    feasible_pairs: np.ndarray
    shape_counts: np.ndarray

    @property
    def counts(self) -> np.ndarray:
        return self.shape_counts.sum(axis=0)

    def reject(self, k, code: int, counts: dict) -> None:
        """Shapes ``k`` out for the reason ``code``: their feasible evaluations moved to it,
        here and in the design's ``counts`` (by reason name), their drive cleared."""
        k = np.atleast_1d(np.asarray(k, dtype=np.int64))
        moved = int(self.shape_counts[k, FEASIBLE].sum())
        self.shape_counts[k, code] += self.shape_counts[k, FEASIBLE]
        self.shape_counts[k, FEASIBLE] = 0
        self.payload[k], self.best[k], self.feasible_pairs[k] = math.nan, -1, 0
        counts[REASONS[FEASIBLE]] -= moved
        counts[REASONS[code]] += moved

    def put(self, k, some: _Drives) -> np.ndarray:
        """``some`` (the drives of shapes ``k`` sized again: Ranking.sized) written in at k;
        returns their evaluation counts per reason."""
        k = np.atleast_1d(np.asarray(k, dtype=np.int64))
        names = ("best", "payload", "leg_length", "robot_mass", "binding", "feasible_pairs")
        for name in (*names, "shape_counts"):
            getattr(self, name)[k] = getattr(some, name)
        return some.counts


def continuous_over_peak(drives: DrivePairs, factors, limits: DriveLimits):
    """The drives' continuous over peak torque rating at the hip (the factors' tau_max* over
    tau_stall* with the paper's limits): the weight of the peak in the torque demand."""
    if limits.own_ratings:
        return drives.output_cont_torque_Nm / drives.output_peak_torque_Nm
    return np.full(len(drives), float(factors.tau_max) / float(factors.tau_stall))


def _evaluate_drives(
    demand,
    reps: DrivePairs,
    sizes,
    target,
    factors,
    limits,
    rho,
    g,
    checks: MachineChecks,
    *,
    exhaustive: bool = True,
):
    """Size the representative drives at every solved shape; the best one per shape.

    Exhaustive: every class at every shape (the counts per reason are complete). Otherwise the
    classes go in blocks by their payload bound (the payload at the target mass with no hip
    demand, which no limit can raise) and a shape stops once its best beats every bound left:
    the same optimum for a fraction of the work (the counts are then partial)."""
    n, u = len(demand.solved), len(reps)
    solved, rejected = demand.solved, demand.rejected
    out = _Drives(
        best=np.full(n, -1),
        payload=np.full(n, np.nan),
        leg_length=np.full(n, np.nan),
        robot_mass=np.full(n, np.nan),
        binding=np.full(n, "", dtype=object),
        feasible_pairs=np.zeros(n, dtype=np.int64),
        shape_counts=np.zeros((n, len(REASONS)), np.int64),
    )
    pairs = int(sizes.sum())
    out.shape_counts[~solved & (rejected < 0), NO_GAIT] = pairs
    for code in GEOMETRY_CODES.values():
        out.shape_counts[rejected == code, code] = pairs
    ratio = continuous_over_peak(reps, factors, limits)
    sizing = dict(factors=factors, limits=limits, rho=rho, g=g)
    if exhaustive:
        blocks, bound = [np.arange(u)], np.full(u, np.inf)
    else:
        bound = size_pairs(
            reps, target, hip_torque=0.0, hip_speed=0.0, r=1.0, p=1.0, j=1.0, **sizing
        ).payload
        order = np.argsort(-bound, kind="stable")
        blocks = np.array_split(order, max(1, u // _BLOCK))
    running = np.full(n, -np.inf)
    for cls in blocks:
        rows = np.flatnonzero(solved & (running < bound[cls].max()))
        if rows.size == 0:
            break
        drives, weights = reps.take(cls), sizes[cls]
        step = max(1, _CHUNK // len(cls))
        for start in range(0, len(rows), step):
            i = rows[start : start + step]
            col = (slice(None), None)
            c = reflected_inertia(drives.rotor_inertia_kg_m2, drives.reduction, target, rho, checks)
            peak, rms = drive_torques(
                {k: v[i] for k, v in demand.profile.items()}, demand.mean[i], c, checks
            )
            peak, rms, omega = demand.on_machine(i, peak, rms)
            tau = torque_demand(demand.mean[i][col], rms, peak, ratio[cls], checks)
            s = size_pairs(
                drives,
                target,
                hip_torque=tau,
                hip_speed=omega[col],
                r=demand.r[i][col],
                p=demand.p[i][col],
                j=demand.j[i][col],
                **sizing,
            )
            reason = np.full(s.shape, FEASIBLE, dtype=np.int8)
            reason[s.motor_load >= 1] = OVERLOAD
            reason[s.robot_mass > target * (1 + 1e-9)] = OVER_MASS
            reason[s.payload < 0] = PAYLOAD_NEGATIVE
            for code in SIZING_CODES:
                out.shape_counts[i, code] += (reason == code) @ weights
            ok = reason == FEASIBLE
            payload = np.where(ok & drives.orderable, s.payload, -np.inf)  # best: orderable only
            b = np.argmax(payload, axis=1)
            k = np.arange(len(i))
            better = payload[k, b] > running[i]
            w, kb = i[better], (k[better], b[better])
            running[w] = payload[kb]
            out.best[w] = cls[b[better]]
            out.payload[w] = payload[kb]
            out.leg_length[w] = s.leg_length[kb]
            out.robot_mass[w] = s.robot_mass[kb]
            out.binding[w] = np.asarray(LIMITS)[s.limit_code[kb]]  # not the whole table's
            out.feasible_pairs[i] += (ok * weights).sum(axis=1)
    return out


@dataclass(frozen=True)
class _Demand:
    """Per shape (flat): the hip demand (torques per physical hip, m g l0: the mean in stance,
    RMS and peak over the stride; the peak speed), the shape, whether it has a gait that passes
    the geometric checks, and the geometric reason code of those that do not (-1: none).

    ``machine``: per shape, the machine model's orbit (design/on_machine.py) with one drive:
    its RMS torque, peak torque and peak speed, and the template's RMS and peak torque with that
    drive; NaN where not evaluated. Where known, a drive's torques are the machine's shifted by
    the template's difference between its rotor and the orbit's (exact for the orbit's drive);
    the speed is the machine's. ``scale``: (RMS, peak, speed) factors on the template's demand
    where the machine's is not known (1: the template's; design/on_machine.py sets them from the
    shapes evaluated)."""

    mean: np.ndarray
    profile: dict  # the stride profiles' arrays (ShapeChecks.profile), zero where not solved
    omega: np.ndarray
    r: np.ndarray
    p: np.ndarray
    j: np.ndarray
    solved: np.ndarray
    rejected: np.ndarray
    machine: np.ndarray  # (shapes, 5)
    scale: np.ndarray  # (3,)

    def on_machine(self, rows, peak, rms):
        """(peak, rms, peak speed) at ``rows`` from the template's (``peak``, ``rms``: arrays
        rows x drives): the machine's where known (see the class), else the template's scaled."""
        m = self.machine[rows]
        known = np.isfinite(m[:, 0])
        omega = np.where(known, m[:, 2], self.scale[2] * self.omega[rows])
        peak, rms = peak.copy(), rms.copy()
        rms[~known] *= self.scale[0]
        peak[~known] *= self.scale[1]
        rms[known] += (m[known, 0] - m[known, 3])[:, None]
        peak[known] += (m[known, 1] - m[known, 4])[:, None]
        return peak, rms, omega

    def template_torques(self, k: int, c, checks) -> tuple[float, float]:
        """(peak, rms) of the template at shape ``k`` with a drive of reflected inertia ``c``."""
        peak, rms = drive_torques(
            {n: v[k : k + 1] for n, v in self.profile.items()}, self.mean[k : k + 1], c, checks
        )
        return float(np.ravel(peak)[0]), float(np.ravel(rms)[0])

    def rows(self, k) -> _Demand:
        """The shapes ``k`` (an index array) alone."""
        return _Demand(
            self.mean[k],
            {n: v[k] for n, v in self.profile.items()},
            self.omega[k],
            self.r[k],
            self.p[k],
            self.j[k],
            self.solved[k],
            self.rejected[k],
            self.machine[k],
            self.scale,
        )


def _demand(ds: xr.Dataset, flat: dict, checks: MachineChecks):
    """The hip demand and the stride checks of every shape (see _Demand); also the checks."""
    tau = ds.hip_torque.values.reshape(-1)
    omega = ds.hip_speed_max.values.reshape(-1)
    solved = (ds.status.values.reshape(-1) == 0) & np.isfinite(tau) & np.isfinite(omega)
    for name in COSTS.values():
        solved &= np.isfinite(ds[name].values.reshape(-1))
    gait = {k: ds[k].values.reshape(-1) for k in ("theta_apex", "gamma_back", "gamma_front")}
    sc = shape_checks(flat, {**gait, "hip_torque": tau}, solved, checks)
    solved &= np.isfinite(sc.torque_rms)
    rejected = np.full(len(tau), -1)
    for name, fails in reversed(geometry_failures(sc, checks).items()):
        rejected[solved & fails] = GEOMETRY_CODES[name]  # the first failing reason is kept
    ok = solved & (rejected < 0)
    mean, omega = np.where(ok, tau, 0.0), np.where(ok, omega, 0.0)
    # unused rows: zero torques over a unit stride time
    profile = {
        k: np.where(ok if v.ndim == 1 else ok[:, None], v, 1.0 if v.ndim == 1 else 0.0)
        for k, v in sc.profile.items()
    }
    machine = np.full((len(tau), 5), np.nan)
    demand = _Demand(
        mean, profile, omega, flat["r"], flat["p"], flat["j"], ok, rejected, machine, np.ones(3)
    )
    return demand, sc
