"""Loss integrals and hip kinematics of each stance, from one recorded stride.

The kernel records every accepted stance step of the stride with its 7th-order continuous
extension (``dt_rec < 0``, in the format of model/layout.py), so the body state is known
everywhere in stance to the integrator's accuracy, and no step crosses an event. Per leg and
stance, at N_FRICTION Gauss-Legendre nodes of each step and at the step's end (the nodes and
the series ground's step are _ground.py's):

- the viscous integral int ldot^2 dt (Gauss-Legendre, order 2 N_FRICTION);
- the Coulomb path int |ldot| dt = sum |l(b) - l(a)| between the stance's ends and the roots of
  ldot, which are located on the continuous extension: exact, no kink to integrate across; the
  shortest leg is the smallest l there;
- the series ground (tau_g g' + g = F, F = r (1 - l), g = 0 at touchdown, deflection g / r_g;
  loss (1 / r_g) int F g' dt), per step with F replaced by its interpolant of degree 7 through
  its values at the nodes and ends and its rates F' = -r ldot at the ends (as accurate as the
  continuous extension): on steps shorter than Z_EXACT tau_g by Gauss-Legendre collocation
  (N_GAUSS stages, order 16, A-stable), on longer ones exactly, as g = g_p + (g0 - g_p(0))
  exp(-t / tau_g) with the polynomial g_p = sum_k (-tau_g)^k F^(k). The ground is linear, so
  its stiffness costs no body steps, no sub-intervals and no extra nodes;
- the largest hip speed |phidot|: the largest value at the nodes and ends, refined by successive
  parabolic interpolation on the continuous extension (across step ends: phidot is smooth over a
  phase change); the hip angle phi = gamma - theta and ldot at touchdown and liftoff.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..gait import _kernel as k
from ..gait._trig import trig
from ..model import dynamics as dyn
from ..model.layout import STEP_H, STEP_ROWS, STEP_X_END, unpack_step
from ..numerics import FAST, LEAF, illinois
from ..status import stage_codes
from ._ground import (
    FRICTION_B,
    FRICTION_C,
    GAUSS_C,
    GROUND_FIT,
    N_GAUSS,
    Z_EXACT,
    _ground_collocation,
    _ground_exact,
    _ground_factor,
)

PEAK_ITERATIONS = 16
PEAK_TOLERANCE = 1e-6  # of the first bracket: the vertex's value is then exact to ~1e-13
ROOT_ITERATIONS = 40
ROOT_TOLERANCE = 1e-9  # |ldot| at the root: l is stationary there, off by ~ldot^2 / lddot < 1e-18


# The compiled helpers below neither allocate nor return arrays: no reference counting of the
# arrays and views they take (numba's _nrt=False); those only compiled code calls have no
# Python wrapper either (numerics.LEAF).

# per-leg outputs of stance_integrals
(
    OUT_VISC,
    OUT_PATH,
    OUT_GROUND,
    OUT_LMIN,
    OUT_SPEED,
    OUT_PHI_TD,
    OUT_PHI_LO,
    OUT_LDOT_TD,
    OUT_LDOT_LO,
    OUT_L_LO,
) = range(10)
N_OUT = 10

# per-leg running values of stance_integrals (columns of its ``legs`` array); peak bookkeeping:
# the point before the largest |phidot| so far (LEFT), the largest (BEST), the one after (RIGHT)
(
    L_STARTED,
    L_G,
    L_ANCHOR,
    L_LDOT,
    L_X,
    L_PREV_T,
    L_PREV_F,
    L_LEFT_T,
    L_LEFT_F,
    L_BEST_T,
    L_BEST_F,
    L_RIGHT_T,
    L_RIGHT_F,
    L_BEST_ROW,
    L_DX,
    L_DY,
    L_TH,
    L_F,
    L_FDOT,
) = range(19)
N_LEG = 19  # (at the last step's end: L_DX, L_DY, L_TH toe-to-hip vector and pitch, L_F and
# L_FDOT the spring force r (1 - l) and its rate)


@njit(cache=True, error_model="numpy", **LEAF)
def _state_at(s0, F, x, c0, sn0, tmp):
    """The body state at fraction x of the step into tmp; (cos, sin) of its pitch from those
    (c0, sn0) of the step's start."""
    k._interpolate(s0, F, x, dyn.N_BODY, tmp)
    return trig(c0, sn0, s0[dyn.TH], tmp[dyn.TH])


@njit(cache=True, error_model="numpy", **LEAF)
def _leg_at(s0, F, x, c0, sn0, par, i, toe, tmp):
    """leg_terms of leg i at fraction x of the step (the state left in tmp)."""
    c, sn = _state_at(s0, F, x, c0, sn0, tmp)
    return dyn.leg_terms(tmp, par, i, toe, c, sn)


@njit(cache=True, error_model="numpy", **LEAF)
def _ldot_root(s0, F, c0, sn0, a, b, fa, fb, par, i, toe, tmp):
    """l at the root of ldot in (a, b), where it changes sign from fa to fb: Illinois."""
    side = 0
    x = a
    for _ in range(ROOT_ITERATIONS):
        x = (a * fb - b * fa) / (fb - fa)
        f = _leg_at(s0, F, x, c0, sn0, par, i, toe, tmp)[3]
        if abs(f) < ROOT_TOLERANCE or b - a < 1e-15:
            break
        a, fa, b, fb, side = illinois(x, f, a, fa, b, fb, side)
    return _leg_at(s0, F, x, c0, sn0, par, i, toe, tmp)[2]


@njit(cache=True, error_model="numpy", fastmath=FAST, **LEAF)
def _ground_step(legs, out, phase, z, force, lu, ground_work):
    """Advance the ground of the legs in contact over a step of z = length / tau_g, from the
    force data force[i] of leg i (in GROUND_FIT's order)."""
    stage, coef, at_nodes, signed, plain, series = ground_work
    exact = z >= Z_EXACT
    decay = 0.0
    if exact:
        e = 2.0 / z
        signed[0] = plain[0] = 1.0
        for q in range(1, N_GAUSS):
            plain[q] = plain[q - 1] * e
            signed[q] = -signed[q - 1] * e
        decay = math.exp(-z)
    else:
        _ground_factor(z, lu)
    for i in range(2):
        if not (phase >> i) & 1:
            continue
        for m in range(N_GAUSS):
            acc = 0.0
            for q in range(N_GAUSS):
                acc += GROUND_FIT[m, q] * force[i, q]
            coef[m] = acc
        if exact:
            g, w = _ground_exact(legs[i, L_G], coef, signed, plain, decay, series)
        else:
            for j in range(N_GAUSS):  # F at the collocation nodes
                v, acc = 2.0 * GAUSS_C[j] - 1.0, 0.0
                for m in range(N_GAUSS - 1, -1, -1):
                    acc = acc * v + coef[m]
                at_nodes[j] = acc
            g, w = _ground_collocation(lu, z, legs[i, L_G], at_nodes, stage)
        legs[i, L_G] = g
        out[i, OUT_GROUND] += w


@njit(cache=True, error_model="numpy", **LEAF)
def _speed_at(rec_t, rec_s, count, t, par, i, toe, s0, F, tmp, memo):
    """|phidot| of leg i at time t, on the recorded step containing t, searched from the step
    memo[0] (whose start state, coefficients and pitch cos, sin memo[1:3] are in s0 and F)."""
    row = int(memo[0])
    while row > 0 and t < rec_t[row]:
        row -= STEP_ROWS
    while row + STEP_ROWS < count and t >= rec_t[row + STEP_ROWS]:
        row += STEP_ROWS
    if row != memo[0] or math.isnan(memo[1]):
        unpack_step(rec_s, row, s0, F)
        memo[0], memo[1], memo[2] = row, math.cos(s0[dyn.TH]), math.sin(s0[dyn.TH])
    h, x_end = rec_s[row, STEP_H], rec_s[row, STEP_X_END]
    x = min(max((t - rec_t[row]) / h, 0.0), x_end)
    return abs(_leg_at(s0, F, x, memo[1], memo[2], par, i, toe, tmp)[5])


@njit(cache=True, error_model="numpy", **LEAF)
def _parabolic_peak(rec_t, rec_s, count, a, fa, b, fb, c, fc, par, i, toe, s0, F, tmp, memo):
    """The largest |phidot| in the bracket a < b < c (fb >= fa, fc): successive parabolic
    interpolation, a bisection of the longer side where a vertex falls outside."""
    if not a < b < c:
        return fb
    tol = PEAK_TOLERANCE * (c - a)
    for _ in range(PEAK_ITERATIONS):
        p, q = (b - a) * (fb - fc), (b - c) * (fb - fa)
        den = p - q
        v = b - 0.5 * ((b - a) * p - (b - c) * q) / den if den != 0.0 else b
        if not a < v < c or v == b:
            v = 0.5 * (a + b) if b - a > c - b else 0.5 * (b + c)
        if abs(v - b) < tol:
            break
        fv = _speed_at(rec_t, rec_s, count, v, par, i, toe, s0, F, tmp, memo)
        if fv >= fb:
            if v > b:
                a, fa = b, fb
            else:
                c, fc = b, fb
            b, fb = v, fv
        elif v > b:
            c, fc = v, fv
        else:
            a, fa = v, fv
    return fb


@njit(cache=True, error_model="numpy", **LEAF)
def _peak_speed(rec_t, rec_s, count, leg, par, i, toe, s0, F, tmp, memo):
    """The largest |phidot| of leg i near the largest value found at the points (leg: its
    running values). Where that is a stance end, the end's own value unless the speed still
    rises from it: tried a quarter of the way to the next point, then at a parabola's vertex.
    ``memo``: 3 values of scratch (see _speed_at)."""
    memo[0], memo[1] = leg[L_BEST_ROW], math.nan
    b, fb = leg[L_BEST_T], leg[L_BEST_F]
    a, fa, c, fc = leg[L_LEFT_T], leg[L_LEFT_F], leg[L_RIGHT_T], leg[L_RIGHT_F]
    if not (math.isnan(a) or math.isnan(c)):
        return _parabolic_peak(
            rec_t, rec_s, count, a, fa, b, fb, c, fc, par, i, toe, s0, F, tmp, memo
        )
    n, fn = (c, fc) if math.isnan(a) else (a, fa)  # the end's neighbour
    if math.isnan(n) or n == b:
        return fb
    q = b + 0.25 * (n - b)
    fq = _speed_at(rec_t, rec_s, count, q, par, i, toe, s0, F, tmp, memo)
    if fq <= fb:
        d1, d2 = (fq - fb) / (q - b), (fn - fb) / (n - b)
        curv = (d2 - d1) / (n - q)  # the parabola through the three: fb + d1 s + curv s (s - dq)
        if curv >= 0.0:
            return fb
        v = b + 0.5 * ((q - b) - d1 / curv)
        if not min(b, q) < v < max(b, q):
            return fb
        fv = _speed_at(rec_t, rec_s, count, v, par, i, toe, s0, F, tmp, memo)
        if fv <= fb:
            return fb
        q, fq, n, fn = v, fv, q, fq
    lo, flo, hi, fhi = (b, fb, n, fn) if b < n else (n, fn, b, fb)
    return _parabolic_peak(
        rec_t, rec_s, count, lo, flo, q, fq, hi, fhi, par, i, toe, s0, F, tmp, memo
    )


@njit(cache=True, error_model="numpy", **LEAF)
def _track_peak(legs, i, t, f, row):
    """Keep leg i's largest |phidot| f so far and its neighbours in time (see L_LEFT_T)."""
    if f > legs[i, L_BEST_F]:
        legs[i, L_LEFT_T], legs[i, L_LEFT_F] = legs[i, L_PREV_T], legs[i, L_PREV_F]
        legs[i, L_BEST_T], legs[i, L_BEST_F], legs[i, L_BEST_ROW] = t, f, row
        legs[i, L_RIGHT_T] = math.nan
    elif math.isnan(legs[i, L_RIGHT_T]):
        legs[i, L_RIGHT_T], legs[i, L_RIGHT_F] = t, f
    legs[i, L_PREV_T], legs[i, L_PREV_F] = t, f


@njit(cache=True, error_model="numpy")
def scratch():
    """Work arrays of stance_integrals (allocated once per batch)."""
    return (
        np.empty(dyn.N_BODY),
        np.empty((7, dyn.N_BODY)),
        np.empty(dyn.N_FULL),
        np.empty(dyn.N_FULL),
        np.empty((N_GAUSS, N_GAUSS)),
        np.empty((6, N_GAUSS)),
        np.empty((2, N_GAUSS)),
        np.empty((2, N_LEG)),
        np.empty(3),
    )


@njit(cache=True, error_model="numpy", **LEAF)
def _touchdown(legs, out, i, s0, c0, sn0, par, toe, t, row):
    """Start leg i's running values at its touchdown, the state s0 at time t."""
    dx, dy, l, ldot, _, phid = dyn.leg_terms(s0, par, i, toe, c0, sn0)
    legs[i, :] = 0.0
    legs[i, L_STARTED], legs[i, L_ANCHOR], legs[i, L_LDOT] = 1.0, l, ldot
    legs[i, L_LEFT_T] = legs[i, L_RIGHT_T] = math.nan
    legs[i, L_PREV_T], legs[i, L_PREV_F] = t, abs(phid)
    legs[i, L_BEST_T], legs[i, L_BEST_F], legs[i, L_BEST_ROW] = t, abs(phid), row
    legs[i, L_F], legs[i, L_FDOT] = par[dyn.P_R] * (1.0 - l), -par[dyn.P_R] * ldot
    out[i, OUT_PHI_TD] = math.atan2(-dx, dy) - s0[dyn.TH]  # gamma - theta
    out[i, OUT_LDOT_TD], out[i, OUT_LMIN] = ldot, l
    out[i, OUT_VISC] = out[i, OUT_PATH] = out[i, OUT_GROUND] = 0.0


@njit(cache=True, error_model="numpy", _nrt=False)
def stance_integrals(rec_t, rec_s, rec_phase, count, par, toes, tau_g, out, work):
    """Fill ``out`` (2, N_OUT) per leg (columns OUT_*) from the steps recorded in rec_*[:count].

    ``par``: the model (the passive one for the loss integrals; the ground carries its spring
    force F = r (1 - l)); ``tau_g``: ground time constant (0: no ground integral). The ground
    column holds int F g' dt; the loss is that over r_g. Each state is interpolated once for
    both legs.
    ``work``: from scratch(). Returns False if a leg is in contact in no step.
    """
    s0, F, tmp, tmp_root, lu, ground_work, force, legs, memo = work
    legs[:, L_STARTED] = 0.0
    r = par[dyn.P_R]
    n_nodes = FRICTION_C.shape[0]
    c, sn, th = 1.0, 0.0, 0.0  # cos, sin of the pitch th of the last point
    for row in range(0, count, STEP_ROWS):
        phase = rec_phase[row]
        h, x_end = unpack_step(rec_s, row, s0, F)
        length, t0 = h * x_end, rec_t[row]
        c0, sn0 = trig(c, sn, th, s0[dyn.TH])  # (the last point is usually this step's start)
        for i in range(2):
            if (phase >> i) & 1:
                if legs[i, L_STARTED] == 0.0:
                    _touchdown(legs, out, i, s0, c0, sn0, par, toes[i], t0, row)
                legs[i, L_X] = 0.0  # the last point, the previous step's end, is this one's start
                force[i, 0], force[i, N_GAUSS - 2] = legs[i, L_F], 0.5 * length * legs[i, L_FDOT]
        for q in range(n_nodes + 1):  # the nodes, then the step's end
            x = FRICTION_C[q] * x_end if q < n_nodes else x_end
            c, sn = _state_at(s0, F, x, c0, sn0, tmp)
            for i in range(2):
                if not (phase >> i) & 1:
                    continue
                dx, dy, l, ldot, _, phid = dyn.leg_terms(tmp, par, i, toes[i], c, sn)
                force[i, 1 + q] = r * (1.0 - l)
                if q < n_nodes:
                    out[i, OUT_VISC] += FRICTION_B[q] * length * ldot * ldot
                _track_peak(legs, i, t0 + x * h, abs(phid), row)
                ldot_prev = legs[i, L_LDOT]
                if (ldot > 0.0) != (ldot_prev > 0.0) and ldot != 0.0 and ldot_prev != 0.0:
                    l_root = _ldot_root(
                        s0, F, c0, sn0, legs[i, L_X], x, ldot_prev, ldot, par, i, toes[i], tmp_root
                    )
                    out[i, OUT_PATH] += abs(l_root - legs[i, L_ANCHOR])
                    legs[i, L_ANCHOR] = l_root
                    out[i, OUT_LMIN] = min(out[i, OUT_LMIN], l_root)
                legs[i, L_X], legs[i, L_LDOT] = x, ldot
                if q == n_nodes:  # liftoff, unless a later step continues the stance
                    legs[i, L_DX], legs[i, L_DY], legs[i, L_TH] = dx, dy, tmp[dyn.TH]
                    legs[i, L_F], legs[i, L_FDOT] = r * (1.0 - l), -r * ldot
                    force[i, N_GAUSS - 1] = 0.5 * length * legs[i, L_FDOT]
                    out[i, OUT_LDOT_LO], out[i, OUT_L_LO] = ldot, l
                    out[i, OUT_LMIN] = min(out[i, OUT_LMIN], l)
        th = tmp[dyn.TH]
        if tau_g > 0.0:
            _ground_step(legs, out, phase, length / tau_g, force, lu, ground_work)
    for i in range(2):
        if legs[i, L_STARTED] == 0.0:
            return False
        out[i, OUT_PHI_LO] = math.atan2(-legs[i, L_DX], legs[i, L_DY]) - legs[i, L_TH]
        out[i, OUT_PATH] += abs(out[i, OUT_L_LO] - legs[i, L_ANCHOR])
        out[i, OUT_SPEED] = _peak_speed(
            rec_t, rec_s, count, legs[i], par, i, toes[i], s0, F, tmp, memo
        )
    return True


@njit(cache=True, error_model="numpy")
def stance_integrals_rows(rec_t, rec_s, rec_phase, bounds, par, toes, tau_g, out, ok):
    """stance_integrals for the strides recorded in rows bounds[e, 0]:bounds[e, 1] of the
    record, with model par[e], toes[e] and tau_g[e], into out[e]; ok[e] False where a leg had
    no stance (rows with ok[e] False on entry are skipped)."""
    work = scratch()
    for e in range(bounds.shape[0]):
        if ok[e]:
            a, b = bounds[e, 0], bounds[e, 1]
            ok[e] = stance_integrals(
                rec_t[a:b],
                rec_s[a:b],
                rec_phase[a:b],
                b - a,
                par[e],
                toes[e],
                tau_g[e],
                out[e],
                work,
            )


STEPS_GUESS = 64  # recorded steps per stride the first buffer holds (grown where full)
NO_STANCE = stage_codes("energetics")["no_stance"]  # status: a leg had no stance in the stride
NAMES = {
    "viscous_integral": OUT_VISC,
    "path_integral": OUT_PATH,
    "ground_integral": OUT_GROUND,
    "min_leg_length": OUT_LMIN,
    "hip_speed_stance": OUT_SPEED,
    "hip_angle_touchdown": OUT_PHI_TD,
    "hip_angle_liftoff": OUT_PHI_LO,
    "ldot_touchdown": OUT_LDOT_TD,
    "ldot_liftoff": OUT_LDOT_LO,
    "length_liftoff": OUT_L_LO,
}


CHUNK = 32  # strides recorded, then evaluated, together: their record stays in the cache


def _record_buffer(steps: int):
    """A record (rec_t, rec_s, rec_phase, rec_n) with room for ``steps`` steps."""
    rows = STEP_ROWS * steps
    return (
        np.empty(rows),
        np.empty((rows, dyn.N_FULL)),
        np.empty(rows, np.int8),
        np.zeros(1, np.int64),
    )


def _record_strides(par, apex, gtd, rec, rtol, atol):
    """One stride per row, all recorded into ``rec`` from its start: (status, info, next
    apex)."""
    m = len(apex)
    out_apex = np.full((m, 4), np.nan)
    info = np.full((m, k.N_INFO), np.nan)
    status, done = np.zeros(m, np.int64), np.zeros(m, np.int64)
    phases, nph = np.zeros((m, k.MAX_PHASES), np.int8), np.zeros(m, np.int64)
    rec[3][0] = 0
    k.run_strides(
        par,
        apex,
        gtd,
        dyn.N_BODY,
        1,
        float(rtol),
        float(atol),
        -1.0,
        rec,
        out_apex,
        info,
        np.empty((m, 0)),
        status,
        done,
        phases,
        nph,
    )
    return status, info, out_apex


def stance_rows(par, apex, gtd, tau_g, *, rtol, atol, steps=STEPS_GUESS, table=False) -> dict:
    """Per-leg stance integrals and hip kinematics of m strides (see the module docstring):
    rows of packed parameters ``par`` (m, N_PAR), apex states (m, 4), touchdown angles (m, 2)
    and ground time constants ``tau_g`` (m,) (0: no ground integral). CHUNK strides at a time
    are recorded in one batch call of the kernel (room for ``steps`` steps per stride; rows
    that find it full are done again with four times the room) and evaluated in one compiled
    call.

    Returns a dict of (m, 2) arrays (back, front): viscous_integral (int ldot^2 dt),
    path_integral (int |ldot| dt), ground_integral (int F g' dt; the ground loss is that over
    r_g), min_leg_length, hip_speed_stance (largest |phidot|), hip_angle_touchdown / _liftoff
    (phi = gamma - theta), ldot_touchdown / _liftoff, length_liftoff; and the kernel's
    "status" (NO_STANCE where a leg had none), the strides' "info" rows and next "apex".
    With ``table``, the (m, 2, N_OUT) array of all of them (columns OUT_*) as "table" instead
    of the named arrays.
    """
    par, apex, gtd = (np.require(a, float, ("C", "W")) for a in (par, apex, gtd))
    m = len(apex)
    tau = np.ascontiguousarray(np.broadcast_to(np.asarray(tau_g, float), (m,)))
    status, info = np.empty(m, np.int64), np.empty((m, k.N_INFO))
    out_apex, out = np.empty((m, 4)), np.full((m, 2, N_OUT), np.nan)
    rec = _record_buffer(min(m, CHUNK) * steps)
    for a in range(0, m, CHUNK):
        b = min(m, a + CHUNK)
        status[a:b], info[a:b], out_apex[a:b] = _record_strides(
            par[a:b], apex[a:b], gtd[a:b], rec, rtol, atol
        )
        start = info[a:b, k.I_RECORD]
        bounds = np.stack([start, np.append(start[1:], rec[3][0])], axis=1).astype(np.int64)
        ok = status[a:b] == k.OK
        toes = np.ascontiguousarray(info[a:b, k.I_TOE : k.I_TOE + 2])
        stance_integrals_rows(*rec[:3], bounds, par[a:b], toes, tau[a:b], out[a:b], ok)
        status[a:b][(status[a:b] == k.OK) & ~ok] = NO_STANCE
    result: dict[str, np.ndarray] = (
        {"table": out} if table else {name: out[:, :, c] for name, c in NAMES.items()}
    )
    result.update(status=status, info=info, apex=out_apex)
    full = np.flatnonzero(status == k.RECORD_FULL)
    if full.size and steps < k.MAX_STEPS:
        again = stance_rows(
            par[full],
            apex[full],
            gtd[full],
            tau[full],
            rtol=rtol,
            atol=atol,
            steps=4 * steps,
            table=table,
        )
        for name, v in again.items():
            result[name][full] = v
    return result


def stance_quantities(par, apex, gtd, *, tau_g=0.0, rtol, atol) -> dict:
    """stance_rows for one stride: (2,) arrays, an int "status", the "info" row and "apex"."""
    rows = stance_rows(
        np.asarray(par)[None],
        np.asarray(apex)[None],
        np.asarray(gtd)[None],
        np.array([tau_g], float),
        rtol=rtol,
        atol=atol,
    )
    return {name: (int(v[0]) if name == "status" else v[0]) for name, v in rows.items()}
