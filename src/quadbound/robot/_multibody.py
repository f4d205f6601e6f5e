"""The planar multibody robot, compiled: its mass matrix, velocity terms and constrained
accelerations (the ODE's right-hand side). The layout of its flat arrays is _layout.py's, the
mass matrix's factor and the constraint solve _factor.py's, the hips' limits and swing servo
_servo.py's, its impacts _impact.py's, its hybrid modes and events _hybrid.py's, the stride
(DOP853 with dense output and located events) _stride.py's.

Everything here is dimensionless (the template's units: m, l0, sqrt(l0/g); g = 1). The flat
parameter array ``p`` (indices P_*) and the machine state (indices S_*) are built and read by
dynamics.py, which documents the model. Coordinates q = (x, y, theta, phi_b, s_b, phi_f, s_f) as
robot.xml's qpos: leg i's hip at (x, y) + s_i d (cos theta, sin theta) (s_b = -1, s_f = +1), its
absolute angle gamma_i = phi_i + theta, its direction e = (sin gamma, -cos gamma); the upper leg's
centre of mass at c_u e from the hip, the foot's centre at (l0 - rho + s_i) e.

The ODE state y: q (7), qdot (7), the swing servos' progress (2), the servo feedforward's
low-passed torso acceleration (3, run.py's ACCELERATION_FILTER), and integrals (Y_W..: hip work,
torque squared, leg damping loss, ground work per leg, hip speed squared).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import INNER as _INNER
from ..numerics import LEAF as _LEAF
from ._factor import (
    _cholesky,
    _chosolve,
    _solve,
)
from ._layout import (
    A_AN,
    A_DIST,
    A_FLIM,
    A_FN,
    A_FT,
    A_LAW,
    A_RATE,
    A_SINGULAR,
    A_TAU,
    A_TTD,
    A_UD,
    A_VT,
    I_SB,
    I_UT,
    M_GROUND,
    M_LOCK,
    M_RST,
    M_SLIP,
    N_WS,
    NQ,
    P_B,
    P_BG,
    P_CU,
    P_D,
    P_FRIC,
    P_G,
    P_HIPON,
    P_IA,
    P_IF,
    P_IU,
    P_JT,
    P_K,
    P_KG,
    P_L0,
    P_MADD,
    P_MF,
    P_MT,
    P_MU,
    P_PLACE,
    P_RHO,
    P_RIGID,
    P_TF,
    W_BIAS,
    W_J,
    W_JU,
    W_JXF,
    W_JZF,
    W_L,
    W_M,
    W_Q,
    W_QD,
    W_QDD,
    W_RHS,
    W_RR,
    W_TRIG,
    W_VPF,
    W_W,
    W_X,
    Y_AF,
    Y_SV,
    Y_W,
)
from ._servo import (
    _servo,
    clip,
)


@njit(cache=True, **_LEAF)
def _point(S, d, g, m, own, c, foot, i, thd, gd, sd, rx, rz):
    """Add a body of leg i (mass m, own inertia ``own``, at c along the leg; the foot slides
    with s) to the workspace S's mass matrix and bias; the foot's COM Jacobian rows into S[rx],
    S[rz] (``foot``; its columns x, y, theta, phi, s nonzero, Jx[0] = Jz[1] = 1); returns its
    (ax, az) velocity terms (d the half hip separation, g gravity; the pitch's and the leg's
    sines and cosines in S[W_TRIG])."""
    si = -1.0 if i == 0 else 1.0
    sth, cth = S[W_TRIG, 0], S[W_TRIG, 1]
    sg, cg = S[W_TRIG, 2 + 2 * i], S[W_TRIG, 3 + 2 * i]
    ph, sl = 3 + 2 * i, 4 + 2 * i
    x2, z2 = -si * d * sth + c * cg, si * d * cth + c * sg
    xp, zp = c * cg, c * sg
    xs, zs, cd = (sg, -cg, sd) if foot else (0.0, 0.0, 0.0)
    if foot:
        for k in range(NQ):
            S[rx, k] = 0.0
            S[rz, k] = 0.0
        S[rx, 0], S[rz, 1] = 1.0, 1.0
        S[rx, 2], S[rz, 2], S[rx, ph], S[rz, ph] = x2, z2, xp, zp
        S[rx, sl], S[rz, sl] = xs, zs
    ax = -si * d * cth * thd * thd + 2.0 * cd * cg * gd - c * sg * gd * gd
    az = -si * d * sth * thd * thd + 2.0 * cd * sg * gd + c * cg * gd * gd
    if m != 0.0:  # m (Jx^T Jx + Jz^T Jz) over the upper triangle of the columns that can be
        # nonzero (_mass_bias mirrors it)
        M, bz = W_M, az + g
        S[M, 0] += m
        S[M + 1, 1] += m
        S[M, 2] += m * x2
        S[M + 1, 2] += m * z2
        S[M + 2, 2] += m * (x2 * x2 + z2 * z2)
        S[M, ph] += m * xp
        S[M + 1, ph] += m * zp
        S[M + 2, ph] += m * (x2 * xp + z2 * zp)
        S[M + ph, ph] += m * (xp * xp + zp * zp)
        S[W_BIAS, 0] += m * ax
        S[W_BIAS, 1] += m * bz
        S[W_BIAS, 2] += m * (x2 * ax + z2 * bz)
        S[W_BIAS, ph] += m * (xp * ax + zp * bz)
        if foot:
            S[M, sl] += m * xs
            S[M + 1, sl] += m * zs
            S[M + 2, sl] += m * (x2 * xs + z2 * zs)
            S[M + ph, sl] += m * (xp * xs + zp * zs)
            S[M + sl, sl] += m * (xs * xs + zs * zs)
            S[W_BIAS, sl] += m * (xs * ax + zs * bz)
    S[W_M + 2, 2] += own
    S[W_M + 2, ph] += own
    S[W_M + ph, ph] += own
    return ax, az


@njit(cache=True, **_LEAF)
def _mass_bias(p, y, S):
    """mass_bias into the workspace S (rows W_M, W_BIAS, W_JXF, W_JZF, W_VPF)."""
    for a in range(NQ):  # (the upper triangle: the lower is its mirror, below)
        S[W_BIAS, a] = 0.0
        for b in range(a, NQ):
            S[W_M + a, b] = 0.0
    S[W_M, 0] = p[P_MT]
    S[W_M + 1, 1] = p[P_MT]
    S[W_M + 2, 2] = p[P_JT]
    S[W_BIAS, 1] = p[P_MT] * p[P_G]
    th, thd = y[2], y[NQ + 2]
    S[W_TRIG, 0], S[W_TRIG, 1] = math.sin(th), math.cos(th)
    for i in range(2):
        gam = y[3 + 2 * i] + th
        S[W_TRIG, 2 + 2 * i], S[W_TRIG, 3 + 2 * i] = math.sin(gam), math.cos(gam)
    for i in range(2):
        ph, sl = 3 + 2 * i, 4 + 2 * i
        gd = thd + y[NQ + ph]
        d, g = p[P_D], p[P_G]
        _point(S, d, g, p[P_MU], p[P_IU], p[P_CU], False, i, thd, gd, 0.0, W_JU, W_JU + 1)
        c = p[P_L0] - p[P_RHO] + y[sl]
        ax, az = _point(
            S,
            d,
            g,
            p[P_MF],
            p[P_IF],
            c,
            True,
            i,
            thd,
            gd,
            y[NQ + sl],
            W_JXF + i,
            W_JZF + i,
        )
        S[W_VPF + i, 0] = ax
        S[W_VPF + i, 1] = az
        S[W_M + ph, ph] += p[P_IA]
    for a in range(1, NQ):  # the lower triangle (_point fills the upper)
        for b in range(a):
            S[W_M + a, b] = S[W_M + b, a]


@njit(cache=True)
def mass_bias(p, y, M, bias, Jxf, Jzf, vpf):
    """M(q) and bias (Coriolis, centrifugal and gravity: MuJoCo's qfrc_bias) at y; the feet
    centres' Jacobian rows (Jxf[i], Jzf[i]) and velocity terms vpf[i] = (ax, az)."""
    S = np.empty((N_WS, NQ))
    _mass_bias(p, y, S)
    for a in range(NQ):
        bias[a] = S[W_BIAS, a]
        for b in range(NQ):
            M[a, b] = S[W_M + a, b]
        for i in range(2):
            Jxf[i, a] = S[W_JXF + i, a]
            Jzf[i, a] = S[W_JZF + i, a]
    for i in range(2):
        vpf[i, 0] = S[W_VPF + i, 0]
        vpf[i, 1] = S[W_VPF + i, 1]


@njit(cache=True, **_INNER)
def workspace():
    """The scratch arrays of the right-hand side (_evaluate), allocated once per stride, not per
    call: the rows of NQ (W_*), the constraint rows' kinds and legs, the constraint solve's
    matrix and forces."""
    return np.empty((N_WS, NQ)), np.empty((2, 6), np.int64), np.empty((6, 6)), np.empty(6)


@njit(cache=True, **_INNER)
def evaluate(t, y, p, md, fs, inp, dy, aux):
    """The ODE's right-hand side dy at (t, y) in the mode md; aux: torques, ground and limit
    forces, the recontact law, the servo's touchdown times and rates, toe heights."""
    ws, iw, A, lam = workspace()
    _evaluate(t, y, p, md, fs, inp, dy, aux, ws, iw, A, lam)


@njit(cache=True, **_LEAF)
def _evaluate(t, y, p, md, fs, inp, dy, aux, S, iw, A, lam):
    """evaluate with the scratch arrays of workspace() (S's rows W_* indexed, not sliced): the
    one compiled right-hand side, called by the step's stages (_step), its dense output and
    the events' location (inlined into the step as well, it was a second copy to type and
    optimise: the machine model's cold compile 27.0 -> 19.1 CPU s, the strides bit for bit
    and no slower)."""
    _mass_bias(p, y, S)
    for a in range(NQ):
        S[W_QD, a] = y[NQ + a]
        S[W_Q, a] = -S[W_BIAS, a]
    both = md[M_RST] != 0 and md[M_RST + 1] != 0
    placed = (_placed(p, md, np.int64(0)), _placed(p, md, np.int64(1)))
    for i in range(2):
        ph, sl = 3 + 2 * i, 4 + 2 * i
        aux[A_RATE + i] = 0.0
        aux[A_TTD + i] = math.inf
        if md[M_RST + i] != 0:
            tau = inp[I_SB + i] * inp[I_UT] * p[P_HIPON]
        elif placed[i]:
            tau = 0.0  # the placed leg's hip torque is its row's multiplier (below)
        elif not both:
            tau = _servo(t, y, p, md, fs, inp, i, aux, S)
        else:
            tau = 0.0
        if not placed[i]:
            tau = clip(p, tau, y[NQ + ph])
        aux[A_TAU + i] = tau
        S[W_Q, ph] += tau
        S[W_Q, sl] += -p[P_K] * y[sl] - p[P_B] * y[NQ + sl]
    # constraint rows
    # J the rows, W their force directions (J but for a slipping toe's normal row), kind 1
    # normal, 2 tangential, 3 a placed leg's absolute angle (its force the hip torque); a slide
    # on its stop (locked) is held out of the solve (_cholesky), its force read off its row
    # below
    J, W = W_J, W_W  # (each row written whole where it is made: no rows zeroed up front)
    nr = np.int64(0)  # (an int64 from the start: a literal 0 would compile callees twice)
    rho = p[P_RHO]
    mu = p[P_FRIC]
    for i in range(2):
        ph, sl = 3 + 2 * i, 4 + 2 * i
        jx, jz = W_JXF + i, W_JZF + i
        dist = (
            y[1]
            + (-1.0 if i == 0 else 1.0) * p[P_D] * S[W_TRIG, 0]
            - (p[P_L0] - rho + y[sl]) * S[W_TRIG, 3 + 2 * i]
            - rho
        )
        aux[A_DIST + i] = dist
        vz = 0.0
        for a in range(NQ):
            vz += S[jz, a] * y[NQ + a]
        aux[A_UD + i] = -vz
        aux[A_FN + i] = 0.0
        aux[A_FLIM + i] = 0.0
        aux[A_FT + i] = 0.0
        lever = rho * S[W_TRIG, 3 + 2 * i]  # the toe's tip (rho below the foot's centre)
        vt = lever * (y[NQ + 2] + y[NQ + ph])
        for a in range(NQ):
            vt += S[jx, a] * y[NQ + a]
        aux[A_VT + i] = vt
        if md[M_GROUND + i] != 0:
            u, ud = -dist, -vz
            slip = md[M_SLIP + i]
            for a in range(NQ):
                S[J + nr, a] = S[jz, a]
                S[W + nr, a] = S[jz, a]
            S[W_RR, nr], S[W_RHS, nr] = 0.0, 0.0
            if slip != 0:  # Coulomb: the normal force drags mu f_n against the slip
                for a in range(NQ):
                    S[W + nr, a] -= slip * mu * S[jx, a]
                S[W + nr, 2] -= slip * mu * lever
                S[W + nr, ph] -= slip * mu * lever
            iw[0, nr], iw[1, nr] = 1, i
            if p[P_RIGID] != 0.0:
                S[W_RHS, nr] = -S[W_VPF + i, 1]
                nr += 1
            elif p[P_MADD] > 0.0:
                S[W_RR, nr] = 1.0 / p[P_MADD]
                S[W_RHS, nr] = (p[P_KG] * u + p[P_BG] * ud) / p[P_MADD]
                nr += 1
            else:  # no added mass: the ground force is given
                fn = p[P_KG] * u + p[P_BG] * ud
                for a in range(NQ):
                    S[W_Q, a] += S[W + nr, a] * fn
                    S[J + nr, a] = 0.0
                    S[W + nr, a] = 0.0
                aux[A_FN + i] = fn
                if slip != 0:
                    aux[A_FT + i] = -slip * mu * fn
            if slip == 0:
                for a in range(NQ):
                    S[J + nr, a] = S[jx, a]
                    S[W + nr, a] = S[jx, a]
                S[W_RR, nr] = 0.0
                S[J + nr, 2] += lever
                S[J + nr, ph] += lever
                S[W + nr, 2] += lever
                S[W + nr, ph] += lever
                gd = y[NQ + 2] + y[NQ + ph]
                S[W_RHS, nr] = -(S[W_VPF + i, 0] - rho * S[W_TRIG, 2 + 2 * i] * gd * gd)
                iw[0, nr], iw[1, nr] = 2, i
                nr += 1
        if placed[i]:  # gamma'' = 0 by the hip torque
            for a in range(NQ):
                S[J + nr, a] = 0.0
                S[W + nr, a] = 0.0
            S[W_RR, nr], S[W_RHS, nr] = 0.0, 0.0
            S[J + nr, 2] = 1.0
            S[J + nr, ph] = 1.0
            S[W + nr, ph] = 1.0
            iw[0, nr], iw[1, nr] = 3, i
            nr += 1
    aux[A_SINGULAR] = 0.0
    held = md[M_LOCK] + 2 * md[M_LOCK + 1]  # the locked slides, out of the solve (_cholesky)
    _cholesky(S, W_M, W_L, held)
    _chosolve(S, W_L, np.int64(W_Q), np.int64(W_QDD))  # the unconstrained accelerations
    if nr > 0:
        for r in range(nr):
            _chosolve(S, W_L, W + r, W_X + r)
        for r in range(nr):
            s = S[W_RHS, r]
            for a in range(NQ):
                s -= S[J + r, a] * S[W_QDD, a]
            lam[r] = s
            for c in range(nr):
                v = 0.0
                for a in range(NQ):
                    v += S[J + r, a] * S[W_X + c, a]
                A[r, c] = v
            A[r, r] += S[W_RR, r]
        if not _solve(A, lam, nr):
            aux[A_SINGULAR] = 1.0
        for r in range(nr):
            for a in range(NQ):
                S[W_QDD, a] += S[W_X + r, a] * lam[r]
            i = iw[1, r]
            kind = iw[0, r]
            if kind == 1:
                aux[A_FN + i] = lam[r]
                if md[M_SLIP + i] != 0:
                    aux[A_FT + i] = -md[M_SLIP + i] * mu * lam[r]
            elif kind == 2:
                aux[A_FT + i] = lam[r]
            else:
                aux[A_TAU + i] = lam[r]
    for i in range(2):  # a locked slide's stop force: its row of M qdd = Q + sum W^T lam
        if md[M_LOCK + i] != 0:
            sl = 4 + 2 * i
            f = -S[W_Q, sl]
            for a in range(NQ):
                f += S[W_M + sl, a] * S[W_QDD, a]
            for r in range(nr):
                f -= S[W + r, sl] * lam[r]
            aux[A_FLIM + i] = -f
    for i in range(2):  # the recontact law of a penetrating toe off the ground (MuJoCo's row)
        a_n = 0.0
        for a in range(NQ):
            a_n += S[W_JZF + i, a] * S[W_QDD, a]
        aux[A_AN + i] = a_n + S[W_VPF + i, 1]
        if md[M_GROUND + i] == 0:
            aux[A_LAW + i] = (
                p[P_KG] * (-aux[A_DIST + i]) + p[P_BG] * aux[A_UD + i] - p[P_MADD] * a_n
            )
        else:
            aux[A_LAW + i] = aux[A_FN + i]
    for a in range(NQ):
        dy[a] = y[NQ + a]
        dy[NQ + a] = S[W_QDD, a]
    for i in range(2):
        dy[Y_SV + i] = aux[A_RATE + i] if md[M_RST + i] == 0 else 0.0
    for k in range(3):
        dy[Y_AF + k] = 0.0 if both else (S[W_QDD, k] - y[Y_AF + k]) / p[P_TF]
    tb, tf = aux[A_TAU], aux[A_TAU + 1]
    qd3, qd4, qd5, qd6 = y[NQ + 3], y[NQ + 4], y[NQ + 5], y[NQ + 6]
    dy[Y_W] = tb * qd3
    dy[Y_W + 1] = tf * qd5
    dy[Y_W + 2] = tb * tb
    dy[Y_W + 3] = tf * tf
    dy[Y_W + 4] = p[P_B] * (qd4 * qd4 + qd6 * qd6)
    # the robot's work on the ground: normal (with the added mass) and, slipping, tangential
    dy[Y_W + 5] = aux[A_FN] * aux[A_UD] - aux[A_FT] * aux[A_VT]
    dy[Y_W + 6] = aux[A_FN + 1] * aux[A_UD + 1] - aux[A_FT + 1] * aux[A_VT + 1]
    dy[Y_W + 7] = qd3 * qd3
    dy[Y_W + 8] = qd5 * qd5


@njit(cache=True, **_INNER)
def energy(p, y):
    """Mechanical energy of the robot: kinetic, gravity, leg springs (not the ground's)."""
    M = np.empty((NQ, NQ))
    bias = np.empty(NQ)
    Jxf = np.empty((2, NQ))
    Jzf = np.empty((2, NQ))
    vpf = np.empty((2, 2))
    mass_bias(p, y, M, bias, Jxf, Jzf, vpf)
    ke = 0.0
    for a in range(NQ):
        for b in range(NQ):
            ke += 0.5 * y[NQ + a] * M[a, b] * y[NQ + b]
    pe = p[P_MT] * y[1]
    th = y[2]
    for i in range(2):
        si = -1.0 if i == 0 else 1.0
        ph, sl = 3 + 2 * i, 4 + 2 * i
        hz = y[1] + si * p[P_D] * math.sin(th)
        cg = math.cos(y[ph] + th)
        pe += p[P_MU] * (hz - p[P_CU] * cg) + p[P_MF] * (hz - (p[P_L0] - p[P_RHO] + y[sl]) * cg)
        pe += 0.5 * p[P_K] * y[sl] * y[sl]
    return ke + pe * p[P_G]


@njit(cache=True, **_LEAF)
def _placed(p, md, i):
    """Whether leg i's swing is the template's (P_PLACE): in flight, off the ground."""
    return p[P_PLACE] != 0.0 and md[M_RST + i] == 0 and md[M_GROUND + i] == 0


@njit(cache=True, **_LEAF)
def _toe_speed(p, y, i):
    ph, sl = 3 + 2 * i, 4 + 2 * i
    si = -1.0 if i == 0 else 1.0
    th, gam = y[2], y[ph] + y[2]
    c = p[P_L0] - p[P_RHO] + y[sl]
    qd = y[NQ : 2 * NQ]
    vx = (
        qd[0]
        - si * p[P_D] * math.sin(th) * qd[2]
        + c * math.cos(gam) * (qd[2] + qd[ph])
        + math.sin(gam) * qd[sl]
    )
    return vx + p[P_RHO] * math.cos(gam) * (qd[2] + qd[ph])
