"""Equations of motion of the bounding template, dimensionless (paper eqs. 19-30).

Conventions: docs/conventions.md#equations.

Lengths are in leg rest lengths l0, time in sqrt(l0/g), forces in m g, torques in m g l0.
The state vector has a fixed layout (model/layout.py, re-exported here). The first six entries
are the rigid body; the rest are extra states integrated alongside a stance when losses are
wanted: the series ground deflection of each leg and the running loss integrals. They never feed
back on the body.

Model parameters are packed in one float array ``par`` (layout ``P_*``) so that compiled code
can take them in one argument. With every actuation and loss term zero the model is the passive,
conservative template of section 5; the full actuated, dissipative double-stance equations
(19)-(24) are kept in the same code, with the hip-torque couple sign corrected (docs/errata.md#E6).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import FAST as _FAST
from ..numerics import FAST_RECIPROCAL as _FAST_RECIPROCAL
from ..numerics import LEAF as _LEAF

# the packed layouts (state, parameters, ...) are those of model/layout.py, re-exported here
from .layout import (  # noqa: E402, F401
    BACK,
    FRONT,
    GROUND,
    HIPWORK,
    LG,
    N_BODY,
    N_FULL,
    N_PAR,
    P_B,
    P_FAX,
    P_FC,
    P_J,
    P_P,
    P_R,
    P_RG,
    P_TAU,
    P_TAUG,
    PATH,
    TH,
    THD,
    VISC,
    XD,
    YD,
    X,
    Y,
)


def pack_parameters(
    r: float,
    p: float,
    j: float,
    *,
    leg_damping: float = 0.0,
    coulomb: float = 0.0,
    hip_torque: tuple[float, float] = (0.0, 0.0),
    axial_force: tuple[float, float] = (0.0, 0.0),
    ground_stiffness: float = math.inf,
    ground_time_constant: float = 0.0,
) -> np.ndarray:
    """The ``par`` array of the compiled model (inputs assumed validated by the caller): shape
    (N_PAR,) for scalars, (..., N_PAR) for arrays, which broadcast (the pairs on a last axis)."""
    scalars = (r, p, j, leg_damping, coulomb, ground_stiffness, ground_time_constant)
    columns = (P_R, P_P, P_J, P_B, P_FC, P_RG, P_TAUG)
    if all(isinstance(v, float | int) for v in (*scalars, *hip_torque, *axial_force)):
        par = np.zeros(N_PAR)  # one model given as numbers, the common call: no broadcasting
        for column, value in zip(columns, scalars, strict=True):
            par[column] = value
    else:
        pairs = np.broadcast(np.empty(2), np.asarray(hip_torque), np.asarray(axial_force))
        shape = np.broadcast_shapes(np.broadcast(*scalars).shape, pairs.shape[:-1])
        par = np.zeros((*shape, N_PAR))
        for column, value in zip(columns, scalars, strict=True):
            par[..., column] = value
    par[..., P_TAU : P_TAU + 2] = hip_torque
    par[..., P_FAX : P_FAX + 2] = axial_force
    return par


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def side(i):
    """Hip offset sign s_i: back -1, front +1."""
    return -1.0 if i == 0 else 1.0


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def hip_height(s, p, i):
    return s[Y] + side(i) * p * math.sin(s[TH])


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def leg_terms(s, par, i, toe, c, sn):
    """Toe-to-hip vector (dx, dy), length l, its rate ldot and the axial force F of leg i.

    ``c, sn`` are cos and sin of the pitch angle; F = r (1 - l) + f_i - (f_c sign(ldot) + b ldot).
    """
    sp = side(i) * par[P_P]
    dx = s[X] + sp * c - toe
    dy = s[Y] + sp * sn
    vx = s[XD] - sp * sn * s[THD]
    vy = s[YD] + sp * c * s[THD]
    l = math.sqrt(dx * dx + dy * dy)
    ldot = (dx * vx + dy * vy) / l
    friction = par[P_B] * ldot
    if par[P_FC] != 0.0 and ldot != 0.0:
        friction += math.copysign(par[P_FC], ldot)
    force = par[P_R] * (1.0 - l) + par[P_FAX + i] - friction
    # gamma = atan2(-dx, dy), so gammadot = (dx vy - dy vx) / l^2; hip angle phi = gamma - theta
    phidot = (dx * vy - dy * vx) / (l * l) - s[THD]
    return dx, dy, l, ldot, force, phidot


@njit(cache=True, error_model="numpy", fastmath=_FAST_RECIPROCAL, **_LEAF)
def _spring_over_length(dx, dy, r):
    """Force over length r (1 - l) / l of a leg spring with toe-to-hip vector (dx, dy), rest
    length 1, as l (r / l^2) - r: the square root and the division do not wait on each other."""
    q = dx * dx + dy * dy
    return math.sqrt(q) * (r / q) - r


@njit(cache=True, error_model="numpy", fastmath=_FAST_RECIPROCAL, **_LEAF)
def passive_accel(x, y, c, sn, par, cb, cf, toe_b, toe_f):
    """Accelerations (xdd, ydd, thetadd) of the passive template, eqs. (25)-(27).

    ``c, sn``: cos and sin of the pitch angle; ``cb, cf``: back / front leg on the ground.
    Written without a loop over the legs, so that LLVM inlines it into the unrolled step, and
    with short dependency chains from the pitch (the stages wait on them): the moment of leg i
    about the COM, s_i p (c, sn) x (F/l) (dx, dy), is s_i p (F/l) (c y - sn (x - toe)), as the
    hip offsets cancel, so its arm does not wait on the leg length.
    """
    p = par[P_P]
    r = par[P_R]
    ax = 0.0
    ay = -1.0
    moment = 0.0  # over p
    if cb:  # back hip at -p along the body
        ex = x - toe_b
        dx, dy = ex - p * c, y - p * sn
        f = _spring_over_length(dx, dy, r)
        ax += f * dx
        ay += f * dy
        moment -= f * (c * y - sn * ex)
    if cf:  # front hip at +p
        ex = x - toe_f
        dx, dy = ex + p * c, y + p * sn
        f = _spring_over_length(dx, dy, r)
        ax += f * dx
        ay += f * dy
        moment += f * (c * y - sn * ex)
    return ax, ay, moment * (1.0 / (par[P_J] * p))


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def passive_rhs(s, out, row, par, contact, toe, c, sn):
    """Body-only derivative of the passive template into out[row] (``c, sn`` of s[TH])."""
    ax, ay, ath = passive_accel(s[X], s[Y], c, sn, par, contact[0], contact[1], toe[0], toe[1])
    out[row, X] = s[XD]
    out[row, Y] = s[YD]
    out[row, TH] = s[THD]
    out[row, XD] = ax
    out[row, YD] = ay
    out[row, THD] = ath


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def is_passive(par):
    """True when no actuation or leg friction acts: the passive fast path applies."""
    return (
        par[P_B] == 0.0
        and par[P_FC] == 0.0
        and par[P_TAU] == 0.0
        and par[P_TAU + 1] == 0.0
        and par[P_FAX] == 0.0
        and par[P_FAX + 1] == 0.0
    )


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def stance_rhs(s, out, row, n, par, contact, toe):
    """Time derivative out[row] of state s (first n entries) with legs ``contact[i]`` on the ground.

    Double stance with all terms is eqs. (19)-(21); single stance drops the other leg; flight
    (no contact) is ballistic. Extra states (n > 6) carry the ground deflection and the loss
    integrals of each stance leg.
    """
    p, j = par[P_P], par[P_J]
    c, sn = math.cos(s[TH]), math.sin(s[TH])
    ax = 0.0
    ay = -1.0
    moment = 0.0
    for i in range(2):
        if n > N_BODY:
            out[row, LG + i] = 0.0
            out[row, VISC + i] = 0.0
            out[row, PATH + i] = 0.0
            out[row, GROUND + i] = 0.0
            out[row, HIPWORK + i] = 0.0
        if not contact[i]:
            continue
        sp = side(i) * p
        dx, dy, l, ldot, force, phidot = leg_terms(s, par, i, toe[i], c, sn)
        tau = par[P_TAU + i]
        # axial force along the unit vector (dx, dy)/l; the hip torque tau acting on the leg
        # is balanced at the toe by -(tau/l)(cos gamma, sin gamma) = -(tau/l^2)(dy, -dx)
        fx = (force * dx - tau * dy / l) / l
        fy = (force * dy + tau * dx / l) / l
        ax += fx
        ay += fy
        # moment about the COM: hip arm sp (cos th, sin th) x (fx, fy), minus the torque reaction
        moment += sp * (c * fy - sn * fx) - tau
        if n > N_BODY:
            rg, taug = par[P_RG], par[P_TAUG]
            lg = s[LG + i]
            if math.isinf(rg):
                lgdot = 0.0  # rigid ground
            elif taug == 0.0:
                lgdot = 0.0  # pure spring ground: deflection follows the force, stores and returns
            else:
                lgdot = (force - rg * lg) / (taug * rg)
            out[row, LG + i] = lgdot
            out[row, VISC + i] = ldot * ldot
            out[row, PATH + i] = abs(ldot)
            out[row, GROUND + i] = force * lgdot
            out[row, HIPWORK + i] = tau * phidot
    out[row, X] = s[XD]
    out[row, Y] = s[YD]
    out[row, TH] = s[THD]
    out[row, XD] = ax
    out[row, YD] = ay
    out[row, THD] = moment / (j * p * p)


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def energy(s, par, contact, toe):
    """Mechanical energy (kinetic + potential + leg springs) of the template, in m g l0."""
    p, j, r = par[P_P], par[P_J], par[P_R]
    e = 0.5 * (s[XD] ** 2 + s[YD] ** 2) + 0.5 * j * p * p * s[THD] ** 2 + s[Y]
    c, sn = math.cos(s[TH]), math.sin(s[TH])
    for i in range(2):
        if contact[i]:
            l = leg_terms(s, par, i, toe[i], c, sn)[2]
            e += 0.5 * r * (1.0 - l) ** 2
    return e
