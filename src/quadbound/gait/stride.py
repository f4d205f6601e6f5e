"""The apex-to-apex stride map and full trajectories, as Python entry points.

``stride_map`` evaluates a whole batch of strides in one compiled call; ``simulate`` runs one or
several strides of one robot and returns the sampled trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError, check_positive
from ..model import dynamics as dyn
from ..model.params import Shape
from . import _kernel as k
from .status import PHASE_NAMES, StrideStatus, phase_string

# Default integration tolerances: the map then agrees with a tight (1e-11) reference to ~1e-9.
RTOL = 1e-10
ATOL = 1e-10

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
    out_apex = np.full((m, 4), np.nan)
    info = np.full((m, k.N_INFO), np.nan)
    extra = np.zeros((m, max(n_states - dyn.N_BODY, 0)))
    status = np.zeros(m, np.int64)
    phases = np.zeros((m, k.MAX_PHASES), np.int8)
    nph = np.zeros(m, np.int64)
    k.stride_batch(
        np.ascontiguousarray(par, dtype=float),
        np.ascontiguousarray(apex, dtype=float),
        np.ascontiguousarray(gtd, dtype=float),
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
    bad = status != k.OK
    out_apex[bad] = np.nan
    info[bad, : k.I_STEPS] = np.nan
    return out_apex, info, extra, status, phases, nph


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
    arrays = np.broadcast_arrays(*(np.asarray(a, float) for a in (y, theta, xdot, thetadot)),
                                 np.asarray(gamma_back, float), np.asarray(gamma_front, float))
    out_shape = arrays[0].shape
    flat = [a.reshape(-1) for a in arrays]
    apex = np.stack(flat[:4], axis=1)
    gtd = np.stack(flat[4:], axis=1)
    par = np.broadcast_to(dyn.pack_parameters(shape.r, shape.p, shape.j), (len(apex), dyn.N_PAR))
    out, info, _, status, phases, nph = map_apex(par, apex, gtd, rtol=rtol, atol=atol)

    def legwise(i):
        return info[:, i : i + 2].reshape(*out_shape, 2)

    names = np.array([phase_string(p, n) if s == k.OK else "" for p, n, s in zip(phases, nph, status)], dtype=object)
    return StrideResult(
        *(out[:, q].reshape(out_shape) for q in range(4)),
        stride_time=info[:, k.I_TIME].reshape(out_shape),
        distance=info[:, k.I_DIST].reshape(out_shape),
        touchdown_time=legwise(k.I_TD),
        liftoff_time=legwise(k.I_LO),
        liftoff_angle=legwise(k.I_GLO),
        phases=names.reshape(out_shape),
        status=status.reshape(out_shape),
        steps=info[:, k.I_STEPS].reshape(out_shape),
    )
