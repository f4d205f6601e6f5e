"""The apex-to-apex stride map and full trajectories, as Python entry points.

``stride_map`` evaluates a whole batch of strides in one compiled call; ``simulate`` runs one or
several strides of one robot and returns the sampled trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError, check_positive
from ..model import dynamics as dyn
from ..model.layout import N_APEX
from ..model.params import Shape
from . import _kernel as k
from .status import PHASE_NAMES, StrideStatus, phase_string

# default integration tolerances: the kernel's one STRIDE_TOL (gait/_codes.py)
RTOL = k.STRIDE_TOL
ATOL = k.STRIDE_TOL

APEX_NAMES = ("y", "theta", "xdot", "thetadot")


def _check_tolerance(rtol, atol):
    check_positive("rtol", rtol)
    check_positive("atol", atol)


def map_apex(par, apex, gtd, *, n_states=dyn.N_BODY, rtol=RTOL, atol=ATOL):
    """Raw batch stride map on packed parameters: rows of par (m, N_PAR), apex (m, 4), gtd (m, 2).

    Returns (next apex (m, 4), info (m, N_INFO), extra states (m, n_states - 6), status (m,),
    phase codes (m, MAX_PHASES), number of phases (m,)).
    """
    m = apex.shape[0]
    out_apex = np.full((m, N_APEX), np.nan)
    info = np.full((m, k.N_INFO), np.nan)
    extra = np.zeros((m, max(n_states - dyn.N_BODY, 0)))
    status = np.zeros(m, np.int64)
    phases = np.zeros((m, k.MAX_PHASES), np.int8)
    nph = np.zeros(m, np.int64)
    # contiguous and writable copies where needed (a broadcast view is read-only): one set of
    # argument types, so that the kernel is compiled once
    k.stride_batch(
        np.require(par, float, "CW"),
        np.require(apex, float, "CW"),
        np.require(gtd, float, "CW"),
        n_states,
        rtol,
        atol,
        out_apex,
        info,
        extra,
        status,
        phases,
        nph,
    )
    blank_failed(status, info, out_apex)
    return out_apex, info, extra, status, phases, nph


def blank_failed(status, info, *rows) -> None:
    """NaN, in place, in the rows of a batch whose stride failed (status != OK): in each array of
    ``rows``, and in ``info``'s columns before I_STEPS (the step counts stay)."""
    bad = status != k.OK
    for a in rows:
        a[bad] = np.nan
    info[bad, : k.I_STEPS] = np.nan


@dataclass(frozen=True)
class StrideResult:
    """Next apex state, timing and events of a batch of strides (arrays of the broadcast shape).

    Failed elements have status != OK and NaN numbers; ``phases`` holds strings like
    'fl-b-bf-f-fl'. Per-leg arrays have a trailing axis of length 2 (back, front).
    """

    y: np.ndarray
    theta: np.ndarray
    xdot: np.ndarray
    thetadot: np.ndarray
    stride_time: np.ndarray
    distance: np.ndarray
    touchdown_time: np.ndarray
    liftoff_time: np.ndarray
    liftoff_angle: np.ndarray
    phases: np.ndarray
    status: np.ndarray
    steps: np.ndarray = field(repr=False)

    @property
    def ok(self) -> np.ndarray:
        return self.status == StrideStatus.OK

    @property
    def apex(self) -> np.ndarray:
        """Next apex state stacked on a trailing axis (y, theta, xdot, thetadot)."""
        return np.stack([self.y, self.theta, self.xdot, self.thetadot], axis=-1)

    def messages(self) -> np.ndarray:
        return np.vectorize(lambda s: StrideStatus(s).message, otypes=[object])(self.status)

    def to_xarray(self):
        import xarray as xr

        dims = tuple(f"dim_{i}" for i in range(np.ndim(self.y)))
        legs = (*dims, "leg")
        data = {
            name: (dims, getattr(self, name))
            for name in ("y", "theta", "xdot", "thetadot", "stride_time", "distance", "status")
        }
        data["phases"] = (dims, self.phases.astype(str))
        for name in ("touchdown_time", "liftoff_time", "liftoff_angle"):
            data[name] = (legs, getattr(self, name))
        return xr.Dataset(data, coords={"leg": ["back", "front"]})


def stride_map(
    shape: Shape,
    y,
    theta,
    xdot,
    thetadot,
    gamma_back,
    gamma_front,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> StrideResult:
    """Apex-to-apex return map of the passive template for arrays of apex states and angles.

    The inputs broadcast against each other; the apex state is (y, theta, xdot, thetadot) with
    xdot the Froude number; gamma_back, gamma_front are the absolute touchdown angles (rad,
    from the downward vertical, positive with the toe ahead of the hip). One compiled call.
    """
    if not isinstance(shape, Shape):
        raise ParameterError(f"shape = {shape!r} is invalid: it must be a quadbound.Shape")
    _check_tolerance(rtol, atol)
    arrays = np.broadcast_arrays(
        *(np.asarray(a, float) for a in (y, theta, xdot, thetadot)),
        np.asarray(gamma_back, float),
        np.asarray(gamma_front, float),
    )
    out_shape = arrays[0].shape
    flat = [a.reshape(-1) for a in arrays]
    apex = np.stack(flat[:N_APEX], axis=1)
    gtd = np.stack(flat[N_APEX:], axis=1)
    par = np.broadcast_to(dyn.pack_parameters(shape.r, shape.p, shape.j), (len(apex), dyn.N_PAR))
    out, info, _, status, phases, nph = map_apex(par, apex, gtd, rtol=rtol, atol=atol)

    def legwise(i):
        return info[:, i : i + 2].reshape(*out_shape, 2)

    names = np.array(
        [
            phase_string(p, n) if s == k.OK else ""
            for p, n, s in zip(phases, nph, status, strict=True)
        ],
        dtype=object,
    )
    y, theta, xdot, thetadot = (out[:, q].reshape(out_shape) for q in range(4))
    return StrideResult(
        y,
        theta,
        xdot,
        thetadot,
        stride_time=info[:, k.I_TIME].reshape(out_shape),
        distance=info[:, k.I_DIST].reshape(out_shape),
        touchdown_time=legwise(k.I_TD),
        liftoff_time=legwise(k.I_LO),
        liftoff_angle=legwise(k.I_GLO),
        phases=names.reshape(out_shape),
        status=status.reshape(out_shape),
        steps=info[:, k.I_STEPS].reshape(out_shape),
    )


@dataclass(frozen=True)
class Trajectory:
    """Sampled motion of one or several strides of one robot (dimensionless).

    time (N,), state (N, 6): x, y, theta, xdot, ydot, thetadot; phase (N,) codes (0 flight,
    1 back stance, 2 front stance, 3 double stance); per-leg arrays (N, 2) for back and front:
    leg_length, leg_force (axial, toe -> hip), leg_angle (absolute gamma), hip_angle (gamma -
    theta), toe (x of the toe, NaN in swing). Swing legs are drawn held at their touchdown angle,
    shortened where the hip is too low for a full leg (legs retract in swing:
    docs/conventions.md#swing).
    ``strides`` holds the per-stride StrideResult-like numbers; ``status`` how the run ended.
    """

    shape: Shape
    gamma_touchdown: tuple[float, float]
    time: np.ndarray
    state: np.ndarray
    phase: np.ndarray
    leg_length: np.ndarray
    leg_force: np.ndarray
    leg_angle: np.ndarray
    hip_angle: np.ndarray
    toe: np.ndarray
    energy: np.ndarray
    stride_end: np.ndarray
    touchdown_time: np.ndarray
    liftoff_time: np.ndarray
    phases: tuple[str, ...]
    status: StrideStatus

    @property
    def strides(self) -> int:
        return len(self.stride_end)

    @property
    def phase_names(self) -> list[str]:
        return [PHASE_NAMES[int(c)] for c in self.phase]

    def to_xarray(self):
        import xarray as xr

        names = ("x", "y", "theta", "xdot", "ydot", "thetadot")
        data = {n: ("time", self.state[:, q]) for q, n in enumerate(names)}
        data["phase"] = ("time", self.phase)
        data["energy"] = ("time", self.energy)
        for name in ("leg_length", "leg_force", "leg_angle", "hip_angle", "toe"):
            data[name] = (("time", "leg"), getattr(self, name))
        attrs = {
            **{k_: v for k_, v in self.shape.to_dict().items()},
            "gamma_back": self.gamma_touchdown[0],
            "gamma_front": self.gamma_touchdown[1],
            "phases": ",".join(self.phases),
            "status": self.status.label,
            "units": "dimensionless: lengths / l0, time / sqrt(l0/g), forces / (m g)",
        }
        return xr.Dataset(data, coords={"time": self.time, "leg": ["back", "front"]}, attrs=attrs)


def simulate(
    shape: Shape,
    y: float,
    theta: float,
    xdot: float,
    thetadot: float,
    gamma_back: float,
    gamma_front: float,
    *,
    strides: int = 1,
    dt: float = 0.005,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> Trajectory:
    """Simulate ``strides`` strides from an apex state at fixed touchdown angles, sampled every dt.

    The run stops early, with the failing status, if a stride fails; what was simulated is kept.
    """
    if not isinstance(shape, Shape):
        raise ParameterError(f"shape = {shape!r} is invalid: it must be a quadbound.Shape")
    if int(strides) != strides or strides < 1:
        raise ParameterError(f"strides = {strides!r} is invalid: it must be an integer >= 1")
    check_positive("dt", dt)
    _check_tolerance(rtol, atol)
    strides = int(strides)
    par = dyn.pack_parameters(shape.r, shape.p, shape.j)
    apex = np.array([y, theta, xdot, thetadot], float)
    gtd = np.array([gamma_back, gamma_front], float)
    capacity = int(strides * 20.0 / dt) + 16
    while True:
        rec = (
            np.empty(capacity),
            np.empty((capacity, dyn.N_FULL)),
            np.empty(capacity, np.int8),
            np.zeros(1, np.int64),
        )
        info = np.full((strides, k.N_INFO), np.nan)
        phases = np.zeros((strides, k.MAX_PHASES), np.int8)
        nph = np.zeros(strides, np.int64)
        status, done = k.simulate_strides(
            par, apex, gtd, strides, rtol, atol, dt, rec, info, phases, nph
        )
        if status != k.RECORD_FULL:
            break
        capacity *= 4
    count = int(rec[3][0])
    time, state, phase = rec[0][:count], rec[1][:count, :6], rec[2][:count].astype(np.int64)
    rows = done + (1 if status != k.OK else 0)  # a failed stride keeps its partial events
    stride_start = np.concatenate([[0.0], np.cumsum(info[:done, k.I_TIME])])[:rows]
    which = np.clip(np.searchsorted(stride_start, time + 1e-12) - 1, 0, None)
    toe = np.full((count, 2), np.nan)
    for i in range(2):
        in_stance = (phase >> i) & 1 == 1
        toe[in_stance, i] = info[which[in_stance], k.I_TOE + i]
    stride_end = np.cumsum(info[:done, k.I_TIME])
    length, force, angle = _legs(state, phase, toe, shape, gtd)
    energy = _energy(state, length, phase, shape)
    return Trajectory(
        shape=shape,
        gamma_touchdown=(float(gtd[0]), float(gtd[1])),
        time=time,
        state=state,
        phase=phase,
        leg_length=length,
        leg_force=force,
        leg_angle=angle,
        hip_angle=angle - state[:, 2:3],
        toe=toe,
        energy=energy,
        stride_end=stride_end,
        touchdown_time=info[:rows, k.I_TD : k.I_TD + 2] + stride_start[:, None],
        liftoff_time=info[:rows, k.I_LO : k.I_LO + 2] + stride_start[:, None],
        phases=tuple(phase_string(phases[q], nph[q]) for q in range(done)),
        status=StrideStatus(status),
    )


def _hips(state, p):
    side = np.array([-1.0, 1.0])
    hx = state[:, :1] + side * p * np.cos(state[:, 2:3])
    hy = state[:, 1:2] + side * p * np.sin(state[:, 2:3])
    return hx, hy


def _legs(state, phase, toe, shape, gtd):
    hx, hy = _hips(state, shape.p)
    stance = np.stack([(phase >> i) & 1 == 1 for i in range(2)], axis=1)
    dx = np.where(stance, toe - hx, np.sin(gtd))
    dy = np.where(stance, -hy, -np.cos(gtd))
    length = np.hypot(dx, dy)
    # swing legs: unit length at the touchdown angle, retracted if the hip is too low
    swing_length = np.minimum(1.0, np.maximum(hy, 0.0) / np.cos(gtd))
    length = np.where(stance, length, swing_length)
    angle = np.where(stance, np.arctan2(dx, -dy), gtd)
    force = np.where(stance, shape.r * (1.0 - length), 0.0)
    return length, force, angle


def _energy(state, length, phase, shape):
    stance = np.stack([(phase >> i) & 1 == 1 for i in range(2)], axis=1)
    spring = np.where(stance, 0.5 * shape.r * (1.0 - length) ** 2, 0.0).sum(axis=1)
    kinetic = (
        0.5 * (state[:, 3] ** 2 + state[:, 4] ** 2) + 0.5 * shape.j * shape.p**2 * state[:, 5] ** 2
    )
    return kinetic + state[:, 1] + spring
