"""Loss integrals and hip kinematics of each stance, from one recorded stride.

The kernel records every accepted stance step of the stride with its 7th-order continuous
extension (``dt_rec < 0``, see gait._kernel.STEP_ROWS), so the body state is known everywhere
in stance to the integrator's accuracy, and no step crosses an event. Per leg and stance, over
each step (split into sub-intervals where the ground needs it), at the N_GAUSS Gauss-Legendre
nodes of each sub-interval (N_FRICTION without a ground):

- the viscous integral int ldot^2 dt (Gauss-Legendre, order 2 N_GAUSS);
- the Coulomb path int |ldot| dt = sum |l(b) - l(a)| between the stance's ends and the roots of
  ldot, which are located on the continuous extension: exact, no kink to integrate across; the
  shortest leg is the smallest l there;
- the series ground (tau_g g' + g = F, F = r (1 - l), g = 0 at touchdown, deflection g / r_g;
  loss (1 / r_g) int F g' dt): Gauss-Legendre Runge-Kutta (collocation at the same nodes, order
  2 N_GAUSS, A-stable) on the pair (g, loss), on sub-intervals no longer than GROUND_STEP tau_g,
  where its error is ~ 2e-14; the ground is linear, so its stiffness costs no body steps;
- the largest hip speed |phidot| (the largest value at the nodes and ends, refined by parabola
  vertices on the continuous extension), the hip angle phi = gamma - theta and ldot at touchdown
  and liftoff.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..gait import _kernel as k
from ..model import dynamics as dyn
from ..numerics import illinois

N_GAUSS = 8
GROUND_STEP = 2.0  # sub-interval / tau_g: Gauss-Legendre RK error ~ 2e-19 z^17 per sub-interval
PEAK_ROUNDS = 4
REFINE_SPAN = 0.1  # of a step: the first spacing of the peak's refinement
ROOT_ITERATIONS = 40


def _gauss_legendre(m: int):
    """Nodes c, weights b on [0, 1] and the collocation matrix A (a_ij = int_0^c_i l_j)."""
    x, w = np.polynomial.legendre.leggauss(m)
    c, b = 0.5 * (x + 1.0), 0.5 * w
    powers = np.arange(m)
    vander = c[None, :] ** powers[:, None]  # [k, j] = c_j^k
    integrals = c[:, None] ** (powers + 1)[None, :] / (powers + 1)[None, :]  # [i, k]
    return c, b, np.linalg.solve(vander, integrals.T).T


GAUSS_C, GAUSS_B, GAUSS_A = _gauss_legendre(N_GAUSS)
# without a ground: N_FRICTION nodes per step (order 8: ~1e-13 relative for steps of h omega ~ 0.3)
N_FRICTION = 4
FRICTION_C, FRICTION_B, _ = _gauss_legendre(N_FRICTION)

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


@njit(cache=True, error_model="numpy")
def _unpack_step(rec_s, row, s0, F):
    """Start state s0 and continuous-extension coefficients F of the step recorded at ``row``;
    returns (h, x_end)."""
    for i in range(dyn.N_BODY):
        s0[i] = rec_s[row, i]
    for r in range(7):
        for i in range(dyn.N_BODY):
            q = dyn.N_FULL + r * dyn.N_BODY + i
            F[r, i] = rec_s[row + q // dyn.N_FULL, q % dyn.N_FULL]
    return rec_s[row, k.STEP_H], rec_s[row, k.STEP_X_END]


@njit(cache=True, error_model="numpy")
def _leg_at(s0, F, x, par, i, toe, tmp):
    """(l, ldot, F, phidot) of leg i at fraction x of the step (the state left in tmp)."""
    k._interpolate(s0, F, x, dyn.N_BODY, tmp)
    c, sn = math.cos(tmp[dyn.TH]), math.sin(tmp[dyn.TH])
    _, _, l, ldot, force, phidot = dyn.leg_terms(tmp, par, i, toe, c, sn)
    return l, ldot, force, phidot


@njit(cache=True, error_model="numpy")
def _ground_factor(z, lu):
    """LU factors (in place, unit lower) of M = I + z A, the Gauss-Legendre collocation of
    tau_g g' + g = F over a sub-interval of z = length / tau_g. Without pivots: for
    z <= GROUND_STEP the elimination grows M's entries by at most 1.01 (cond M < 2.3)."""
    n = N_GAUSS
    for r in range(n):
        for q in range(n):
            lu[r, q] = z * GAUSS_A[r, q] + (1.0 if r == q else 0.0)
    for c in range(n):
        for r in range(c + 1, n):
            f = lu[r, c] / lu[c, c]
            lu[r, c] = f
            for q in range(c + 1, n):
                lu[r, q] -= f * lu[c, q]


@njit(cache=True, error_model="numpy")
def _ground_stages(lu, z, g, force, stage):
    """Stage values G of the collocation: M G = g + z A F, with M's factors ``lu``."""
    n = N_GAUSS
    for r in range(n):
        acc = 0.0
        for q in range(n):
            acc += GAUSS_A[r, q] * force[q]
        stage[r] = g + z * acc
    for r in range(n):
        for q in range(r):
            stage[r] -= lu[r, q] * stage[q]
    for r in range(n - 1, -1, -1):
        for q in range(r + 1, n):
            stage[r] -= lu[r, q] * stage[q]
        stage[r] /= lu[r, r]


@njit(cache=True, error_model="numpy")
def _ldot_root(s0, F, a, b, fa, fb, par, i, toe, tmp):
    """l at the root of ldot in (a, b), where it changes sign from fa to fb: Illinois."""
    side = 0
    x = a
    for _ in range(ROOT_ITERATIONS):
        x = (a * fb - b * fa) / (fb - fa)
        f = _leg_at(s0, F, x, par, i, toe, tmp)[1]
        if abs(f) < 1e-14 or b - a < 1e-15:
            break
        a, fa, b, fb, side = illinois(x, f, a, fa, b, fb, side)
    return _leg_at(s0, F, x, par, i, toe, tmp)[0]


@njit(cache=True, error_model="numpy")
def _peak_speed(s0, F, x, d, lo, hi, par, i, toe, tmp):
    """max |phidot| of leg i near x in [lo, hi] of the step: vertices of parabolas through
    three values d apart (shifted inside [lo, hi] at its ends), each round centred on the last
    vertex with d / 8."""
    best = abs(_leg_at(s0, F, x, par, i, toe, tmp)[3])
    for _ in range(PEAK_ROUNDS):
        d = min(d, 0.5 * (hi - lo))
        if d <= 0.0:
            break
        xb = min(hi - d, max(lo + d, x))
        xa, xc = xb - d, xb + d
        fa = abs(_leg_at(s0, F, xa, par, i, toe, tmp)[3])
        fb = abs(_leg_at(s0, F, xb, par, i, toe, tmp)[3])
        fc = abs(_leg_at(s0, F, xc, par, i, toe, tmp)[3])
        best = max(best, fa, fb, fc)
        den = fa - 2.0 * fb + fc
        if den >= 0.0:  # not concave: the largest of the three
            x = xa if fa >= max(fb, fc) else (xc if fc >= fb else xb)
        else:
            x = min(hi, max(lo, xb + 0.5 * d * (fa - fc) / den))
        best = max(best, abs(_leg_at(s0, F, x, par, i, toe, tmp)[3]))
        d *= 0.125
    return best


@njit(cache=True, error_model="numpy")
def _refined_peak(rec_s, rec_phase, count, row, x, best, par, i, toe, s0, F, tmp):
    """The largest |phidot| of leg i near node x of the step at ``row`` (value ``best``),
    refined on that step and, from their shared end, on the neighbouring stance step on x's
    side (the peak may lie just past the step's end)."""
    _, x_end = _unpack_step(rec_s, row, s0, F)
    best = max(best, _peak_speed(s0, F, x, REFINE_SPAN * x_end, 0.0, x_end, par, i, toe, tmp))
    nb = row - k.STEP_ROWS if x < 0.5 * x_end else row + k.STEP_ROWS
    if 0 <= nb < count and (rec_phase[nb] >> i) & 1:
        _, nb_end = _unpack_step(rec_s, nb, s0, F)
        x_nb = nb_end if nb < row else 0.0
        d = REFINE_SPAN * nb_end
        best = max(best, _peak_speed(s0, F, x_nb, d, 0.0, nb_end, par, i, toe, tmp))
    return best


@njit(cache=True, error_model="numpy")
def _state_at(s0, F, x, tmp):
    """The body state at fraction x of the step into tmp; (cos, sin) of its pitch."""
    k._interpolate(s0, F, x, dyn.N_BODY, tmp)
    return math.cos(tmp[dyn.TH]), math.sin(tmp[dyn.TH])


@njit(cache=True, error_model="numpy")
def stance_integrals(rec_s, rec_phase, count, par, toes, tau_g, out):
    """Fill ``out`` (2, N_OUT) per leg (columns OUT_*) from the steps recorded in rec_s[:count].

    ``par``: the model whose leg force F the ground carries (the passive model for the loss
    integrals); ``tau_g``: ground time constant (0: no ground integral). The ground column holds
    int F g' dt; the loss is that over r_g. Each state is interpolated once for both legs.
    Returns False if a leg is in contact in no step.
    """
    s0 = np.empty(dyn.N_BODY)
    F = np.empty((7, dyn.N_BODY))
    tmp = np.empty(dyn.N_FULL)
    lu = np.empty((N_GAUSS, N_GAUSS))
    stage = np.empty(N_GAUSS)
    force = np.empty((2, N_GAUSS))
    visc, path, ground, g = np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
    lmin, best, best_x = np.full(2, math.inf), np.full(2, -1.0), np.zeros(2)
    l_anchor, ldot_prev, x_prev = np.zeros(2), np.zeros(2), np.zeros(2)
    best_row = np.full(2, -1)
    started = np.zeros(2, np.bool_)
    ground_on = tau_g > 0.0
    for row in range(0, count, k.STEP_ROWS):
        phase = rec_phase[row]
        h, x_end = _unpack_step(rec_s, row, s0, F)
        n_sub = 1
        if ground_on:
            n_sub = max(1, int(math.ceil(x_end * h / (GROUND_STEP * tau_g))))
            _ground_factor(x_end * h / (n_sub * tau_g), lu)
        width = x_end / n_sub
        nodes, weights = (GAUSS_C, GAUSS_B) if ground_on else (FRICTION_C, FRICTION_B)
        c, sn = _state_at(s0, F, 0.0, tmp)
        for i in range(2):
            if (phase >> i) & 1:
                dx, dy, l, ldot, _, phid = dyn.leg_terms(tmp, par, i, toes[i], c, sn)
                if not started[i]:  # touchdown
                    started[i] = True
                    l_anchor[i], lmin[i] = l, l
                    out[i, OUT_PHI_TD] = math.atan2(-dx, dy) - tmp[dyn.TH]  # gamma - theta
                    out[i, OUT_LDOT_TD] = ldot
                    best[i], best_row[i], best_x[i] = abs(phid), row, 0.0
                x_prev[i], ldot_prev[i] = 0.0, ldot
        for sub in range(n_sub + 1):  # the last round: the step's end
            for q in range(nodes.shape[0] if sub < n_sub else 1):
                x = (sub + nodes[q]) * width if sub < n_sub else x_end
                c, sn = _state_at(s0, F, x, tmp)
                for i in range(2):
                    if not (phase >> i) & 1:
                        continue
                    dx, dy, l, ldot, f, phid = dyn.leg_terms(tmp, par, i, toes[i], c, sn)
                    if sub < n_sub:
                        force[i, q] = f
                        visc[i] += weights[q] * width * h * ldot * ldot
                    if abs(phid) > best[i]:
                        best[i], best_row[i], best_x[i] = abs(phid), row, x
                    if (ldot > 0.0) != (ldot_prev[i] > 0.0) and ldot != 0.0 and ldot_prev[i] != 0.0:
                        l_root = _ldot_root(
                            s0, F, x_prev[i], x, ldot_prev[i], ldot, par, i, toes[i], tmp
                        )
                        path[i] += abs(l_root - l_anchor[i])
                        l_anchor[i], lmin[i] = l_root, min(lmin[i], l_root)
                        c, sn = _state_at(s0, F, x, tmp)  # the root search moved tmp
                    x_prev[i], ldot_prev[i] = x, ldot
                    if sub == n_sub:  # liftoff, unless a later step continues the stance
                        out[i, OUT_PHI_LO] = math.atan2(-dx, dy) - tmp[dyn.TH]
                        out[i, OUT_LDOT_LO], out[i, OUT_L_LO] = ldot, l
                        out[i, OUT_PATH] = path[i] + abs(l - l_anchor[i])
                        out[i, OUT_LMIN] = min(lmin[i], l)
            if ground_on and sub < n_sub:  # (g, int F g') by collocation
                z = width * h / tau_g
                for i in range(2):
                    if not (phase >> i) & 1:
                        continue
                    _ground_stages(lu, z, g[i], force[i], stage)
                    for r in range(N_GAUSS):
                        rate = z * GAUSS_B[r] * (force[i, r] - stage[r])
                        g[i] += rate
                        ground[i] += rate * force[i, r]
    for i in range(2):
        if not started[i]:
            return False
        out[i, OUT_SPEED] = _refined_peak(rec_s, rec_phase, count, best_row[i], best_x[i],
                                          best[i], par, i, toes[i], s0, F, tmp)  # fmt: skip
        out[i, OUT_VISC], out[i, OUT_GROUND] = visc[i], ground[i]
    return True


@njit(cache=True, error_model="numpy")
def stance_integrals_rows(rec_s, rec_phase, bounds, par, toes, tau_g, out, ok):
    """stance_integrals for the strides recorded in rows bounds[e, 0]:bounds[e, 1] of the
    record, with model par[e], toes[e] and tau_g[e], into out[e]; ok[e] False where a leg had
    no stance (rows with ok[e] False on entry are skipped)."""
    for e in range(bounds.shape[0]):
        if ok[e]:
            a, b = bounds[e, 0], bounds[e, 1]
            ok[e] = stance_integrals(
                rec_s[a:b], rec_phase[a:b], b - a, par[e], toes[e], tau_g[e], out[e]
            )


STEPS_GUESS = 64  # recorded steps per stride the first buffer holds (grown where full)
NO_STANCE = -1  # status: a leg had no stance in the stride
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


def _record_strides(par, apex, gtd, capacity, rtol, atol):
    """One stride per row, all recorded into one buffer of ``capacity`` steps: (status,
    info, next apex, rec)."""
    m = len(apex)
    rows = k.STEP_ROWS * capacity
    rec = (np.empty(rows), np.empty((rows, dyn.N_FULL)), np.empty(rows, np.int8),
           np.zeros(1, np.int64))  # fmt: skip
    out_apex = np.full((m, 4), np.nan)
    info = np.full((m, k.N_INFO), np.nan)
    status, done = np.zeros(m, np.int64), np.zeros(m, np.int64)
    phases, nph = np.zeros((m, k.MAX_PHASES), np.int8), np.zeros(m, np.int64)
    k.run_strides(par, apex, gtd, dyn.N_BODY, 1, float(rtol), float(atol), -1.0, rec, out_apex,
                  info, np.empty((m, 0)), status, done, phases, nph)  # fmt: skip
    return status, info, out_apex, rec


def stance_rows(par, apex, gtd, tau_g, *, rtol, atol, steps=STEPS_GUESS) -> dict:
    """Per-leg stance integrals and hip kinematics of m strides (see the module docstring):
    rows of packed parameters ``par`` (m, N_PAR), apex states (m, 4), touchdown angles (m, 2)
    and ground time constants ``tau_g`` (m,) (0: no ground integral). All strides are recorded
    in one batch call of the kernel (room for ``steps`` steps per stride; rows that find it
    full are done again with four times the room) and evaluated in one compiled call.

    Returns a dict of (m, 2) arrays (back, front): viscous_integral (int ldot^2 dt),
    path_integral (int |ldot| dt), ground_integral (int F g' dt; the ground loss is that over
    r_g), min_leg_length, hip_speed_stance (largest |phidot|), hip_angle_touchdown / _liftoff
    (phi = gamma - theta), ldot_touchdown / _liftoff, length_liftoff; and the kernel's
    "status" (NO_STANCE where a leg had none), the strides' "info" rows and next "apex".
    """
    par, apex, gtd = (np.require(a, float, "CW") for a in (par, apex, gtd))
    m = len(apex)
    tau = np.ascontiguousarray(np.broadcast_to(np.asarray(tau_g, float), (m,)))
    status, info, out_apex, rec = _record_strides(par, apex, gtd, m * steps, rtol, atol)
    _, rec_s, rec_phase, count = rec
    start = info[:, k.I_RECORD]
    bounds = np.stack([start, np.append(start[1:], count[0])[:m]], axis=1).astype(np.int64)
    out = np.full((m, 2, N_OUT), np.nan)
    ok = status == k.OK
    toes = np.ascontiguousarray(info[:, k.I_TOE : k.I_TOE + 2])
    stance_integrals_rows(rec_s, rec_phase, bounds, par, toes, tau, out, ok)
    status[(status == k.OK) & ~ok] = NO_STANCE
    result = {name: out[:, :, c] for name, c in NAMES.items()}
    result.update(status=status, info=info, apex=out_apex)
    full = np.flatnonzero(status == k.RECORD_FULL)
    if full.size and steps < k.MAX_STEPS:
        again = stance_rows(par[full], apex[full], gtd[full], tau[full], rtol=rtol, atol=atol,
                            steps=4 * steps)  # fmt: skip
        for name, v in again.items():
            result[name][full] = v
    return result


def stance_quantities(par, apex, gtd, *, tau_g=0.0, rtol, atol) -> dict:
    """stance_rows for one stride: (2,) arrays, an int "status", the "info" row and "apex"."""
    rows = stance_rows(np.asarray(par)[None], np.asarray(apex)[None], np.asarray(gtd)[None],
                       np.array([tau_g], float), rtol=rtol, atol=atol)  # fmt: skip
    return {name: (int(v[0]) if name == "status" else v[0]) for name, v in rows.items()}
