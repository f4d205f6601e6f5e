"""Stance events (compiled): their values, and a crossing located on a step's dense output.

All are falling crossings, index 4 * leg + kind (EV_*): touchdown (hip height down to
cos(gamma_td)), hip at the ground, liftoff (axial force down to zero), leg collapsed to zero.
The model enters by its ``leg`` function, the liftoff value and length of leg i in stance:
(s, par, i, toe, c, sn) -> (liftoff, length), ``c, sn`` cos and sin of the pitch of s; and, to
locate, its ``state_at`` (_stance_models.py).
"""

from __future__ import annotations

import math

from numba import njit

from ..model.dynamics import leg_terms, side
from ..model.layout import (
    EV_COLLAPSE,
    EV_HIP_GROUND,
    EV_LIFTOFF,
    EV_TOUCHDOWN,
    N_EV_KINDS,
    N_LEGS,
    P_P,
    P_R,
    X,
    Y,
)
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF
from ..numerics import illinois
from ._codes import IN_STANCE, PENDING

COLLAPSED_LENGTH = 1e-3
ROOT_ITERATIONS = 60
# the bracket's width (in fractions of a step) at which a crossing counts as located: the
# bracket, not two iterates in a row, which can agree while its event end is still far
BRACKET_WIDTH = 1e-15


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def passive_leg(s, par, i, toe, c, sn):
    """The passive leg: it lifts off where it is back at its rest length l = 1."""
    sp = side(i) * par[P_P]
    hip = s[Y] + sp * sn
    dx = s[X] + sp * c - toe[i]
    l = math.sqrt(dx * dx + hip * hip)
    return par[P_R] * (1.0 - l), l


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def general_leg(s, par, i, toe, c, sn):
    """The general leg: it lifts off where its axial force falls to zero."""
    _, _, l, _, force, _ = leg_terms(s, par, i, toe[i], c, sn)
    return force, l


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def event_values(leg, s, par, ctd, legs, toe, g, c, sn):
    """Values g of all candidate events; 1 where an event does not apply."""
    p = par[P_P]
    for i in range(N_LEGS):
        hip = s[Y] + side(i) * p * sn
        g[N_EV_KINDS * i + EV_HIP_GROUND] = hip
        g[N_EV_KINDS * i + EV_TOUCHDOWN] = hip - ctd[i] if legs[i] == PENDING else 1.0
        if legs[i] == IN_STANCE:
            liftoff, l = leg(s, par, i, toe, c, sn)
            g[N_EV_KINDS * i + EV_LIFTOFF] = liftoff
            g[N_EV_KINDS * i + EV_COLLAPSE] = l - COLLAPSED_LENGTH
        else:
            g[N_EV_KINDS * i + EV_LIFTOFF] = 1.0
            g[N_EV_KINDS * i + EV_COLLAPSE] = 1.0


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _event_value(leg, k, s, par, ctd, toe, c, sn):
    """Value of event k of event_values, for a k that applies."""
    i = k // N_EV_KINDS
    kind = k - N_EV_KINDS * i
    hip = s[Y] + side(i) * par[P_P] * sn
    if kind == EV_HIP_GROUND:
        return hip
    if kind == EV_TOUCHDOWN:
        return hip - ctd[i]
    liftoff, l = leg(s, par, i, toe, c, sn)
    if kind == EV_LIFTOFF:
        return liftoff
    return l - COLLAPSED_LENGTH


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def locate(model, k, g0, g1, s, F, n, par, ctd, toe, c0, s0, ytmp):
    """Root in (0, 1] of event k on the dense output F of the step from s (Illinois regula
    falsi); ``c0, s0``: cos and sin of s[TH]. Only event k is evaluated, on the entries of the
    state that model.state_at interpolates into ytmp."""
    xa, xb, ga, gb = 0.0, 1.0, g0, g1
    side_kept = 0
    for _ in range(ROOT_ITERATIONS):
        x = (xa * gb - xb * ga) / (gb - ga)
        c, sn = model.state_at(s, F, x, n, c0, s0, ytmp)
        g = _event_value(model.leg, k, ytmp, par, ctd, toe, c, sn)
        xa, ga, xb, gb, side_kept = illinois(x, g, xa, ga, xb, gb, side_kept)
        if g == 0.0 or xb - xa <= BRACKET_WIDTH:
            break  # the bracket's event side xb is the event time to ~1e-15 of a step
    return xb
