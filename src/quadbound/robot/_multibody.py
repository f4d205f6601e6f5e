"""The planar multibody robot, compiled: the layout of its flat arrays, mass matrix, velocity
terms, constrained accelerations (the ODE's right-hand side) and the swing servo. Its impacts
are _impact.py's, its hybrid modes and events _hybrid.py's, the stride (DOP853 with dense
output and located events) _stride.py's.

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

from ..energetics._profile import _carry, _minimum_jerk
from ..numerics import INNER as _INNER
from ..numerics import LEAF as _LEAF
from ..numerics import gauss

# -- parameters (dimensionless) ---------------------------------------------------------------
P_MT, P_JT, P_D, P_L0 = 0, 1, 2, 3  # torso mass, torso pitch inertia, half hip separation, l0
P_MU, P_CU, P_IU = 4, 5, 6  # upper leg (virtual): mass, COM from the hip, own inertia
P_MF, P_RHO, P_IF = 7, 8, 9  # foot (virtual): mass, radius, own inertia
P_IA = 10  # hip armature (virtual: two rotors)
P_K, P_B = 11, 12  # virtual leg spring 2k, damping b
P_KG, P_BG, P_MADD, P_RIGID = 13, 14, 15, 16  # ground under a virtual toe; MuJoCo's added mass
P_G = 17  # gravity (1)
P_SVI, P_SVA, P_SVM, P_WSW = 18, 19, 20, 21  # servo: leg inertia, armature, first moment, omega_n
P_STALL, P_W0, P_PEAK = 22, 23, 24  # HipLimits (virtual leg), inf when unlimited
P_EXT, P_CMP, P_CLR, P_TF = 25, 26, 27, 28  # run.py: extended, compressed, clearance, filter
P_HIPON = 29  # stance torque on (1) or off (0)
P_FRIC = 30  # toe friction coefficient (inf: the toe sticks; reported, not enforced yet)
P_PLACE = 31  # 1: the template's swing (the leg placed at its touchdown angle, held there)
N_P = 32

# -- stride inputs ----------------------------------------------------------------------------
I_UB, I_UF, I_UT, I_SB, I_SF = 0, 1, 2, 3, 4  # touchdown angles, stance torque, its signs
I_TSWB, I_TSWF, I_THB, I_THF = 5, 6, 7, 8  # Timing: swing times, pitch at touchdown
I_TMAX = 9  # the stride's time budget
N_I = 10

# -- ODE state --------------------------------------------------------------------------------
NQ = 7
Y_SV = 14  # servo progress (2)
Y_AF = 16  # filtered torso acceleration (xdd, zdd, thdd)
Y_W = 19  # integrals: hip work b, f; torque^2 b, f; leg damping loss; ground work b, f;
N_INT = 9  # hip speed^2 b, f
NY = Y_W + N_INT
# the step's error control: the mechanical state, servos, filter and the energy integrals; the
# hip speed's squares (a quadrature read at the end, fed back nowhere) are integrated with the
# same steps but do not choose them
N_CONTROLLED = Y_W + 7

# -- machine state (the map's state at an apex) -----------------------------------------------
# y[:Y_W] (the mechanical state, servos and filter), then the discrete state
S_PHILO = 19  # servo start angle (2)
S_TNOM = 21  # servo nominal touchdown time, from now (2)
S_CARRY = 23  # servo: the liftoff speed x the nominal swing time (2)
S_SWITCH = 25  # servo: when its flight turned ballistic (the other leg's liftoff), from now (2)
S_MODE = 27  # flags (N_MODE): below
M_GROUND, M_LOCK, M_RST, M_LOADED, M_ARMED, M_BALL, M_HAD = 0, 2, 4, 6, 8, 10, 12
M_RISING = 14
M_SLIP = 15  # the toe's slip direction (sign of its horizontal velocity), 0 while it sticks
N_MODE = 17
N_S = S_MODE + N_MODE

# -- events (all fire when their value falls through zero); per leg 8, then global -----------
E_CONTACT, E_OFF, E_LOADED, E_RLIFT, E_ARM, E_UNLOCK, E_LOCK, E_SERVO, E_STICK, E_SLIP = range(10)
N_EL = 10
E_APEX = 2 * N_EL
E_FALL_Y, E_FALL_TH, E_FALL_BODY = E_APEX + 1, E_APEX + 2, E_APEX + 3
N_E = E_APEX + 4

# -- aux outputs of a dynamics evaluation -----------------------------------------------------
A_TAU, A_FN, A_FLIM, A_LAW, A_FT, A_TTD, A_RATE, A_DIST, A_UD = 0, 2, 4, 6, 8, 10, 12, 14, 16
A_VT = 18  # the contact point's horizontal velocity
A_AN = 20  # the foot centre's vertical acceleration
A_SINGULAR = 22  # 1: the evaluation's constraint matrix was singular (its accelerations NaN)
N_AUX = 23

# -- status -----------------------------------------------------------------------------------
ST_OK, ST_FELL, ST_TIMEOUT, ST_STEP, ST_STEPS, ST_INPUT, ST_SINGULAR = 0, 1, 2, 3, 4, 5, 6
ST_RAISED = 7  # the stride's arithmetic raised (a division by zero): a status, not an exception


# -- the evaluation's workspace: one array of rows of NQ (views of it would cost numba two atomic
# reference counts each, per call: a large share of a stride's time when the right-hand side
# sliced it)
W_M, W_L, W_J, W_W, W_X = 0, 7, 14, 20, 27  # mass matrix, its Cholesky factor, rows J, W, X
W_Q = W_W + 6  # the applied forces (W's last row)
W_JXF, W_JZF, W_VPF = 33, 35, 37  # the feet's COM Jacobian rows (2 each), velocity terms
W_BIAS, W_RR, W_RHS, W_JU, W_QD, W_QDD = 39, 40, 41, 42, 44, 45  # W_JU: upper legs' (unwritten)
W_TRIG = 46  # sin, cos of the pitch, then of each leg's absolute angle (_mass_bias's)
W_PIVOT = 47  # the reciprocals of the Cholesky factor's diagonal (_cholesky's)
N_WS = 48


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


@njit(cache=True, **_LEAF)
def _root(s):
    """A pivot's square root; NaN where it is <= 0 (M not positive definite: a trial stage state
    far off), which the step control rejects."""
    return math.sqrt(s) if s > 0.0 else math.nan


@njit(cache=True, **_LEAF)
def _cholesky(S, m, r, held):
    """The Cholesky factor of the mass matrix at S's rows m.. into its rows r.. (rows of one
    array, not views: a view or another array passed costs numba reference counts), in the
    order (phi_b, s_b, phi_f, s_f, x, y, theta): the legs do not couple, so in that order the
    factor has no fill between them (each leg a 2 x 2 block, then the torso's three rows
    against all); the factor's rows and columns in that order, the reciprocals of its
    diagonal in row W_PIVOT (a division per row, as LAPACK's potrf). ``held``: bit i set, leg
    i's slide is held at rest (its stop's lock): the factor is then that of the other
    coordinates, and _chosolve gives the slide's acceleration 0 (its pivot's reciprocal 0, its
    column 0), whatever the force on it (the lock's, which the caller reads off its row)."""
    for i in range(2):  # the legs' blocks
        a, k = 3 + 2 * i, 2 * i
        d = _root(S[m + a, a])
        S[r + k, k], S[W_PIVOT, k] = d, 1.0 / d
        if (held >> i) & 1:
            S[r + k + 1, k], S[r + k + 1, k + 1], S[W_PIVOT, k + 1] = 0.0, 1.0, 0.0
            continue
        low = S[m + a + 1, a] * S[W_PIVOT, k]
        d = _root(S[m + a + 1, a + 1] - low * low)
        S[r + k + 1, k], S[r + k + 1, k + 1], S[W_PIVOT, k + 1] = low, d, 1.0 / d
    for t in range(3):  # the torso's rows against the legs' columns
        for i in range(2):
            a, k = 3 + 2 * i, 2 * i
            l0 = S[m + t, a] * S[W_PIVOT, k]
            S[r + 4 + t, k] = l0
            S[r + 4 + t, k + 1] = (S[m + t, a + 1] - l0 * S[r + k + 1, k]) * S[W_PIVOT, k + 1]
    for j in range(3):  # the torso's Schur complement, factored
        for t in range(j, 3):
            s = S[m + t, j]
            for k in range(4 + j):
                s -= S[r + 4 + t, k] * S[r + 4 + j, k]
            if t == j:
                d = _root(s)
                S[r + 4 + j, 4 + j], S[W_PIVOT, 4 + j] = d, 1.0 / d
            else:
                S[r + 4 + t, 4 + j] = s * S[W_PIVOT, 4 + j]


@njit(cache=True, **_LEAF)
def _chosolve(S, r, b, x):
    """S[x] = M^-1 S[b] (x another row than b), M's factor at S's rows r.. (as _cholesky: legs
    first), the substitutions in place in S[x]."""
    for i in range(2):  # forward: the legs, then the torso
        a, k = 3 + 2 * i, 2 * i
        S[x, a] = S[b, a] * S[W_PIVOT, k]
        S[x, a + 1] = (S[b, a + 1] - S[r + k + 1, k] * S[x, a]) * S[W_PIVOT, k + 1]
    for t in range(3):
        s = S[b, t]
        for k in range(4):
            s -= S[r + 4 + t, k] * S[x, 3 + k]
        for u in range(t):
            s -= S[r + 4 + t, 4 + u] * S[x, u]
        S[x, t] = s * S[W_PIVOT, 4 + t]
    for t in range(2, -1, -1):  # back: the torso, then the legs
        s = S[x, t]
        for u in range(t + 1, 3):
            s -= S[r + 4 + u, 4 + t] * S[x, u]
        S[x, t] = s * S[W_PIVOT, 4 + t]
    for i in range(2):
        a, k = 3 + 2 * i, 2 * i
        s = S[x, a + 1]
        for t in range(3):
            s -= S[r + 4 + t, k + 1] * S[x, t]
        S[x, a + 1] = s * S[W_PIVOT, k + 1]
        s = S[x, a] - S[r + k + 1, k] * S[x, a + 1]
        for t in range(3):
            s -= S[r + 4 + t, k] * S[x, t]
        S[x, a] = s * S[W_PIVOT, k]


@njit(cache=True)
def _solve(A, b, n):
    """A[:n, :n] x = b[:n] in place (numerics.gauss): x in b; where A is singular (the contact
    rows dependent) x is NaN and the result False (the stride's status says so)."""
    if gauss(A, b, n, b) == 0.0:
        for i in range(n):
            b[i] = math.nan
        return False
    return True


@njit(cache=True, **_LEAF)
def clip(p, tau, w):
    """HipLimits.clip: the peak torque and, when motoring, the torque-speed line."""
    lim = p[P_PEAK]
    if tau * w > 0.0 and math.isfinite(p[P_W0]):
        lim = min(lim, max(p[P_STALL] * (1.0 - abs(w) / p[P_W0]), 0.0))
    return min(max(tau, -lim), lim)


@njit(cache=True)
def switch_blend(t, t_switch, t_landing):
    """The share of the ballistic prediction in the swing servo's target at time t: the
    minimum-jerk move from 0 at the switch (t_switch: the other leg's liftoff) to 1 at the
    predicted touchdown, so that the reference keeps its position, speed and acceleration
    where the prediction takes over (the nominal swing's end may lie far from it)."""
    if t_landing <= t_switch:
        return 1.0
    x = (t - t_switch) / (t_landing - t_switch)
    if x >= 1.0:
        return 1.0
    if x <= 0.0:
        return 0.0
    return _minimum_jerk(x)[0]


@njit(cache=True, **_LEAF)
def _servo(t, y, p, md, fs, inp, i, aux, S):
    """SwingServo.torque of leg i (run.py's profile swing), in continuous time: the progress
    rate (1 - s) / (t_td - t) goes to aux[A_RATE + i], the touchdown time to aux[A_TTD + i]
    (the workspace S's sines and cosines, W_TRIG, at y)."""
    th, thd, vz = y[2], y[NQ + 2], y[NQ + 1]
    si = -1.0 if i == 0 else 1.0
    h = si * p[P_D]
    st, ct = S[W_TRIG, 0], S[W_TRIG, 1]
    cmd = inp[I_UB + i]
    g = p[P_G]
    flying = md[M_RST] == 0 and md[M_RST + 1] == 0
    land = math.inf
    if flying and md[M_BALL + i] != 0:
        c = y[1] + h * st - (p[P_L0] - p[P_RHO]) * math.cos(cmd) - p[P_RHO]
        if c > 0.0:
            b = vz + h * ct * thd
            land = (b + math.sqrt(b * b + 2.0 * g * c)) / g
    t_td = fs[S_TNOM - S_PHILO + i]
    th_td = inp[I_THB + i]
    if land < math.inf:  # the prediction blended in from the nominal one since the switch
        t0 = fs[S_SWITCH - S_PHILO + i]
        b = switch_blend(t, t0, t + land)
        t_td += b * (t + land - t_td)
        th_td += b * (th + thd * land - th_td)
    aux[A_TTD + i] = t_td
    s = y[Y_SV + i]
    left = t_td - t
    rate = (1.0 - s) / left if (left > 0.0 and s < 1.0) else 0.0
    aux[A_RATE + i] = rate
    q, qd, qdd = _minimum_jerk(s)
    c, cd, cdd = _carry(s)
    phi_lo, carry = fs[i], fs[S_CARRY - S_PHILO + i]
    rise = (cmd - th_td) - phi_lo
    ref = phi_lo + rise * q + carry * c
    speed = (rise * qd + carry * cd) * rate
    acc = (rise * qdd + carry * cdd) * rate * rate
    xdd, zdd, thdd = y[Y_AF], y[Y_AF + 1], y[Y_AF + 2]
    ax = xdd - thdd * h * st - thd * thd * h * ct
    az = zdd + thdd * h * ct - thd * thd * h * st
    ff = (
        p[P_SVI] * (acc + thdd)
        + p[P_SVA] * acc
        + p[P_SVM] * (S[W_TRIG, 2 + 2 * i] * (az + g) + S[W_TRIG, 3 + 2 * i] * ax)
    )
    total = p[P_SVI] + p[P_SVA]
    w = p[P_WSW]
    return ff + total * w * w * (ref - y[3 + 2 * i]) + 2.0 * total * w * (speed - y[NQ + 3 + 2 * i])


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


# the stride's output row (dynamics.py names them)
O_STATUS, O_TIME, O_STEPS, O_EVENTS = 0, 1, 2, 3
O_TD, O_LO = 4, 6  # touchdown and (runner) liftoff times per leg
O_LOSS_TD, O_LOSS_LOCK = 8, 9  # impact losses: toe stops, foot on the slide limit
O_PEAK_TAU, O_PEAK_W, O_FRIC = 10, 12, 14  # per leg; O_FRIC the largest |f_t| / f_n
O_INT = 16  # the integrals (N_INT)
O_E0, O_E1 = O_INT + N_INT, O_INT + N_INT + 1  # mechanical energy at the start and the end
N_O = O_E1 + 1
