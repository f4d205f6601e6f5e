"""The machine model's hybrid modes, compiled: the events' values, what each event does (the
runner's liftoff and touchdown, the slide limits' lock and release, the toe's stick and slip, the
servo's end), the placed swing of the template's law, the release of a row whose force has the
wrong sign, and the stride's peaks. The layout (P_*, S_*, M_*, E_*, A_*) is _layout.py's."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import INNER as _INNER
from ..numerics import LEAF as _LEAF
from ._impact import impulse
from ._layout import (
    A_AN,
    A_DIST,
    A_FLIM,
    A_FN,
    A_FT,
    A_LAW,
    A_TAU,
    A_TTD,
    A_UD,
    A_VT,
    E_APEX,
    E_ARM,
    E_CONTACT,
    E_FALL_BODY,
    E_FALL_TH,
    E_FALL_Y,
    E_LOADED,
    E_LOCK,
    E_OFF,
    E_RLIFT,
    E_SERVO,
    E_SLIP,
    E_STICK,
    E_UNLOCK,
    I_TSWB,
    I_UB,
    M_ARMED,
    M_BALL,
    M_GROUND,
    M_HAD,
    M_LOADED,
    M_LOCK,
    M_RISING,
    M_RST,
    M_SLIP,
    N_AUX,
    N_E,
    N_EL,
    NQ,
    NY,
    P_CLR,
    P_CMP,
    P_D,
    P_EXT,
    P_FRIC,
    P_RIGID,
    S_CARRY,
    S_PHILO,
    S_SWITCH,
    S_TNOM,
    Y_SV,
)
from ._multibody import (
    _placed,
    _toe_speed,
    evaluate,
)

RIGID_CLEAR = 1e-12  # l0: a toe's least height above a rigid ground (events)


@njit(cache=True, **_LEAF)
def event_values(t, y, p, md, inp, aux, g):
    """The events' values at (t, y) (aux from evaluate there); inactive ones +1."""
    for k in range(N_E):
        g[k] = 1.0
    for i in range(2):
        sl = 4 + 2 * i
        b = N_EL * i
        dist = aux[A_DIST + i]
        s = y[sl]
        if md[M_ARMED + i] != 0 and md[M_GROUND + i] == 0:
            g[b + E_CONTACT] = max(dist, -aux[A_LAW + i])
        if md[M_GROUND + i] != 0:
            g[b + E_OFF] = aux[A_FN + i]
        if md[M_RST + i] != 0 and md[M_LOADED + i] == 0:
            g[b + E_LOADED] = s - p[P_CMP]
        # on a rigid ground a toe is above it by RIGID_CLEAR (its height at the surface is the
        # solver's drift), and never while on it
        up = dist
        if p[P_RIGID] != 0.0:
            up = dist - RIGID_CLEAR if md[M_GROUND + i] == 0 else min(dist, 0.0)
        if md[M_RST + i] != 0 and md[M_LOADED + i] != 0:
            g[b + E_RLIFT] = -min(up, s - p[P_EXT])
        if md[M_ARMED + i] == 0:
            gam = y[3 + 2 * i] + y[2]
            g[b + E_ARM] = -min(up, p[P_CLR] - abs(gam - inp[I_UB + i]))
        if md[M_LOCK + i] != 0:
            g[b + E_UNLOCK] = aux[A_FLIM + i]
        else:
            g[b + E_LOCK] = 1e-13 - s  # (released at s = 0, a foot moving out is caught)
        if md[M_RST + i] == 0 and y[Y_SV + i] < 1.0:
            g[b + E_SERVO] = aux[A_TTD + i] - t
        if md[M_GROUND + i] != 0 and md[M_SLIP + i] != 0:
            g[b + E_STICK] = md[M_SLIP + i] * aux[A_VT + i]
        if md[M_GROUND + i] != 0 and md[M_SLIP + i] == 0 and math.isfinite(p[P_FRIC]):
            g[b + E_SLIP] = p[P_FRIC] * aux[A_FN + i] - abs(aux[A_FT + i])
    if (
        md[M_RST] == 0
        and md[M_RST + 1] == 0
        and md[M_RISING] != 0
        and md[M_HAD] != 0
        and md[M_HAD + 1] != 0
    ):
        g[E_APEX] = y[NQ + 1]
    g[E_FALL_Y] = y[1] - 0.4
    g[E_FALL_TH] = 1.0 - abs(y[2])
    g[E_FALL_BODY] = y[1] - p[P_D] * abs(math.sin(y[2])) - 0.05


@njit(cache=True, **_LEAF)
def reads_evaluation(k):
    """Whether event k's value (event_values) reads the evaluation's aux (the forces, the toe's
    distance, the servo's prediction) and not the state alone (the slides' lock and load, the
    apex, the falls)."""
    if k >= E_APEX:
        return False
    e = k % N_EL
    return e != E_LOCK and e != E_LOADED


@njit(cache=True, **_LEAF)
def _liftoff(i, t, y, p, md, fs, inp, rec):
    """run.py's liftoff of leg i: its stance torque ends, its swing starts."""
    md[M_RST + i] = 0
    if _placed(p, md, i):
        _place(y, inp, i)
    md[M_ARMED + i] = 0
    y[Y_SV + i] = 0.0
    fs[i] = y[3 + 2 * i]
    fs[S_TNOM - S_PHILO + i] = t + inp[I_TSWB + i]
    fs[S_CARRY - S_PHILO + i] = y[NQ + 3 + 2 * i] * inp[I_TSWB + i]
    md[M_BALL + i] = 0
    md[M_BALL + 1 - i] = 1
    fs[S_SWITCH - S_PHILO + 1 - i] = t
    rec[2 + i] = t
    if md[M_RST + 1 - i] == 0 and y[NQ + 1] > 0.0:
        md[M_RISING] = 1


@njit(cache=True, **_INNER)
def _fire(k, t, y, p, md, fs, inp, rec):
    """Apply event k at (t, y): the mode, the servo, impulses. rec: per-leg touchdown and
    liftoff times, impact losses (rec[4], rec[5]). Returns 1 at the apex, -1 at a fall."""
    if k >= E_APEX:
        return 1 if k == E_APEX else -1
    i, e = k // N_EL, k % N_EL
    if e == E_CONTACT:
        md[M_GROUND + i] = 1
        md[M_SLIP + i] = 0
        if math.isfinite(p[P_FRIC]) and p[P_RIGID] == 0.0:  # Coulomb: the toe slides to rest
            vt = _toe_speed(p, y, i)
            md[M_SLIP + i] = 1 if vt > 0.0 else (-1 if vt < 0.0 else 0)
        else:
            rec[4] += impulse(p, y, md, i, np.int64(2))  # int64, not a literal: one compile
        if md[M_RST + i] == 0:
            md[M_RST + i] = 1
            md[M_HAD + i] = 1
            md[M_LOADED + i] = 0
            md[M_RISING] = 0
            rec[i] = t
    elif e == E_OFF:
        md[M_GROUND + i] = 0
        md[M_SLIP + i] = 0
        # on a rigid ground the toe is at the surface when its force ends (its height there is
        # the solver's drift, of either sign): the runner's liftoff is then, its leg extended
        if (
            p[P_RIGID] != 0.0
            and md[M_RST + i] != 0
            and md[M_LOADED + i] != 0
            and y[4 + 2 * i] > p[P_EXT]
        ):
            _liftoff(i, t, y, p, md, fs, inp, rec)
    elif e == E_LOADED:
        md[M_LOADED + i] = 1
    elif e == E_RLIFT:
        _liftoff(i, t, y, p, md, fs, inp, rec)
    elif e == E_ARM:
        md[M_ARMED + i] = 1
    elif e == E_UNLOCK:
        md[M_LOCK + i] = 0
        y[4 + 2 * i] = min(y[4 + 2 * i], 0.0)
    elif e == E_LOCK:
        md[M_LOCK + i] = 1
        y[4 + 2 * i] = 0.0
        rec[5] += impulse(p, y, md, i, np.int64(0))
    elif e == E_SERVO:
        y[Y_SV + i] = 1.0
    elif e == E_STICK:
        md[M_SLIP + i] = 0
    elif e == E_SLIP:
        aux = np.empty(N_AUX)
        dy = np.empty(NY)
        evaluate(t, y, p, md, fs, inp, dy, aux)
        md[M_SLIP + i] = -1 if aux[A_FT + i] > 0.0 else 1
    return 0


@njit(cache=True, **_LEAF)
def _place(y, inp, i):
    """The template's swing: leg i at its touchdown angle, at rest in absolute angle (a jump
    of the leg alone; its effect on the torso is of the leg's mass)."""
    y[3 + 2 * i] = inp[I_UB + i] - y[2]
    y[NQ + 3 + 2 * i] = -y[NQ + 2]


@njit(cache=True, **_INNER)
def _settle(t, y, p, md, fs, inp, dy, aux):
    """evaluate, releasing a unilateral row whose force already has the wrong sign (a limit
    that would pull, a ground that would pull). A toe on a rigid ground that would pull but,
    released, would accelerate into the ground (no consistent release: the leg's inertia at a
    touchdown at zero spring force) is held, pulling, until its force turns: released, it
    would sink through the surface undetected (a rigid ground has no recontact law). Returns
    the evaluations it took."""
    held = np.zeros(2, np.int64)
    n = 0
    for _it in range(8):  # an active set: the worst violation released first, then again
        evaluate(t, y, p, md, fs, inp, dy, aux)
        n += 1
        worst, which, leg = 0.0, -1, -1
        for i in range(2):
            if md[M_LOCK + i] != 0 and aux[A_FLIM + i] < worst:
                worst, which, leg = aux[A_FLIM + i], 0, i
            if held[i] != 0:
                continue
            if md[M_GROUND + i] != 0 and aux[A_FN + i] < worst:
                worst, which, leg = aux[A_FN + i], 1, i
            elif (
                md[M_GROUND + i] != 0
                and md[M_SLIP + i] == 0
                and p[P_FRIC] * aux[A_FN + i] - abs(aux[A_FT + i]) < worst
            ):
                worst, which, leg = p[P_FRIC] * aux[A_FN + i] - abs(aux[A_FT + i]), 2, i
        if which < 0:
            break
        if which == 0:
            md[M_LOCK + leg] = 0
            y[4 + 2 * leg] = min(y[4 + 2 * leg], 0.0)
        elif which == 1:
            slip = md[M_SLIP + leg]
            md[M_GROUND + leg] = 0
            md[M_SLIP + leg] = 0
            if p[P_RIGID] != 0.0 and aux[A_DIST + leg] <= 0.0:
                evaluate(t, y, p, md, fs, inp, dy, aux)
                n += 1
                if aux[A_AN + leg] < 0.0 and aux[A_UD + leg] >= 0.0:
                    md[M_GROUND + leg] = 1
                    md[M_SLIP + leg] = slip
                    held[leg] = 1
        else:
            md[M_SLIP + leg] = -1 if aux[A_FT + leg] > 0.0 else 1
    return n


@njit(cache=True, **_LEAF)
def _track(y, aux, peaks):
    for i in range(2):
        peaks[i] = max(peaks[i], abs(aux[A_TAU + i]))
        peaks[2 + i] = max(peaks[2 + i], abs(y[NQ + 3 + 2 * i]))
        if aux[A_FN + i] > 1e-9:
            peaks[4 + i] = max(peaks[4 + i], abs(aux[A_FT + i]) / aux[A_FN + i])
