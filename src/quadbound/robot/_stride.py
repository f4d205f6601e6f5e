"""The machine model's stride, compiled: DOP853 (scipy's tableau, its 7th-order dense output)
over the hybrid modes, events located on the dense output, from one apex to the next; and a
batch of strides. The right-hand side is _multibody.py's, the events' _hybrid.py's."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..gait._dop853_arrays import E3 as _E3
from ..gait._dop853_arrays import E5 as _E5
from ..gait._dop853_arrays import N_STAGES
from ..gait._dop853_arrays import A as _A
from ..gait._dop853_arrays import B as _B
from ..gait._dop853_arrays import C as _C
from ..gait._dop853_dense import dense_coefficients
from ..model.layout import N_K
from ..numerics import LEAF as _LEAF
from ._hybrid import _fire, _place, _settle, _track, event_values, reads_evaluation
from ._layout import (
    A_SINGULAR,
    A_TTD,
    I_TMAX,
    M_HAD,
    M_RST,
    N_AUX,
    N_CONTROLLED,
    N_E,
    N_INT,
    N_MODE,
    N_O,
    N_S,
    NQ,
    NY,
    O_E0,
    O_E1,
    O_EVALUATIONS,
    O_EVENTS,
    O_FRIC,
    O_INT,
    O_LOSS_LOCK,
    O_LOSS_TD,
    O_PEAK_TAU,
    O_PEAK_W,
    O_REJECTED,
    O_STATUS,
    O_STEPS,
    O_TD,
    O_TIME,
    S_CARRY,
    S_MODE,
    S_PHILO,
    S_SWITCH,
    S_TNOM,
    ST_FELL,
    ST_OK,
    ST_RAISED,
    ST_SINGULAR,
    ST_STEP,
    ST_STEPS,
    ST_TIMEOUT,
    Y_SV,
    Y_W,
)
from ._multibody import (
    _evaluate,
    _placed,
    energy,
    evaluate,
    workspace,
)


@njit(cache=True, **_LEAF)
def _step(t, y, h, p, md, fs, inp, K, ys, ynew, aux, ws, iw, A, lam):
    """DOP853's stages 1..N_STAGES of the step h from (t, y) (K[0] given) into K, its result
    into ynew (K[N_STAGES] the right-hand side there). One call per step: each stage calls the
    right-hand side (_evaluate) into its row of K, a function without reference counts
    (numerics.LEAF), which numba would otherwise take for every array and view passed
    (measured: ~40 % of a stride's time)."""
    n = y.shape[0]
    for st in range(1, N_STAGES + 1):
        last = st == N_STAGES
        # the integrals (Y_W..) feed back nowhere: only the step's result needs them
        m = n if last else Y_W
        for a in range(m):
            ys[a] = 0.0
        # a stage's sum a row of K at a time (the rows contiguous: vector instructions), in
        # the tableau's order (the sums as a column at a time would give, bit for bit), its
        # zeros skipped
        for q in range(N_STAGES if last else st):
            c = _B[q] if last else _A[st, q]
            if c != 0.0:
                for a in range(m):
                    ys[a] += c * K[q, a]
        for a in range(m):
            ys[a] = y[a] + h * ys[a]
        _evaluate(t + (h if last else _C[st] * h), ys, p, md, fs, inp, K[st], aux, ws, iw, A, lam)
    for a in range(n):
        ynew[a] = ys[a]


@njit(cache=True, **_LEAF)
def _dense_coeffs(t, y, ynew, h, p, md, fs, inp, K, F, aux, ys, dy, ws, iw, A, lam):
    """DOP853's 7th-order continuous extension of the step (scipy's Dop853DenseOutput)."""
    n = y.shape[0]
    for st in range(N_STAGES + 1, N_K):
        for a in range(Y_W):  # (the integrals feed back nowhere)
            s = 0.0
            for q in range(st):
                s += _A[st, q] * K[q, a]
            ys[a] = y[a] + h * s
        _evaluate(t + _C[st] * h, ys, p, md, fs, inp, K[st], aux, ws, iw, A, lam)
    dense_coefficients(y, ynew, h, n, K, F)


@njit(cache=True, **_LEAF)
def _dense(y, F, x, out):
    n = y.shape[0]
    for a in range(n):
        v = 0.0
        for r in range(6, -1, -1):
            v += F[r, a]
            v *= x if (6 - r) % 2 == 0 else 1.0 - x
        out[a] = y[a] + v


# an event's search (Illinois on the dense output, in units of the step) ends with its bracket
# within 3 XTOL; a point nearer an end than XTOL is moved XTOL inside, so that the bracket closes
# from both sides (a root the values meet near-tangentially, a slide's lock, was crept up to
# from one side: 16-27 points, against 5-8 for the others)
XTOL = 1e-14


@njit(cache=True)
def stride(p, s0, inp, tol, s1, out, rec_t, rec_y, elog):
    """One stride from the machine state s0 (an apex) to the next apex: s1 (N_S), out (N_O).
    Steps are recorded into rec_t/rec_y while room (rec_t.size 0: none); returns the count."""
    n = NY
    y = np.zeros(n)
    for a in range(Y_W):
        y[a] = s0[a]
    y[0] = 0.0
    fs = np.empty(S_MODE - S_PHILO)
    for a in range(S_MODE - S_PHILO):
        fs[a] = s0[S_PHILO + a]
    md = np.empty(N_MODE, np.int64)
    for a in range(N_MODE):
        md[a] = int(s0[S_MODE + a])
    for a in range(N_O):
        out[a] = 0.0
    for a in range(N_S):
        s1[a] = math.nan
    aux = np.empty(N_AUX)
    K = np.empty((N_K, n))
    F = np.empty((7, n))
    ynew = np.empty(n)
    ys = np.empty(n)
    yt = np.empty(n)
    g0 = np.empty(N_E)
    g1 = np.empty(N_E)
    gt = np.empty(N_E)
    dyt = np.empty(n)
    rec = np.zeros(6)
    ws, iw, A6, lam = workspace()
    rec[0:4] = math.nan
    peaks = np.zeros(6)
    t = 0.0
    for i in range(2):
        if _placed(p, md, i):
            _place(y, inp, i)
    out[O_E0] = energy(p, y)
    evaluations = _settle(t, y, p, md, fs, inp, K[0], aux)
    event_values(t, y, p, md, inp, aux, g0)
    _track(y, aux, peaks)
    h = 1e-2
    status = -2
    steps = 0
    nev = 0
    nrec = 0
    rejected = False
    n_rejected = 0
    tmax = inp[I_TMAX]
    while status == -2:
        if steps > 200000:
            status = ST_STEPS
            break
        if t >= tmax:
            status = ST_TIMEOUT
            break
        h = min(h, tmax - t + 1e-12)
        _step(t, y, h, p, md, fs, inp, K, ys, ynew, aux, ws, iw, A6, lam)
        evaluations += N_STAGES
        # the error estimates' sums into yt and dyt (free here), a row of K at a time (as
        # _step's stages)
        for a in range(N_CONTROLLED):
            yt[a] = 0.0
            dyt[a] = 0.0
        for q in range(N_STAGES + 1):
            if _E5[q] != 0.0:
                for a in range(N_CONTROLLED):
                    yt[a] += _E5[q] * K[q, a]
            if _E3[q] != 0.0:
                for a in range(N_CONTROLLED):
                    dyt[a] += _E3[q] * K[q, a]
        e5 = 0.0
        e3 = 0.0
        for a in range(N_CONTROLLED):
            sc = tol + tol * max(abs(y[a]), abs(ynew[a]))
            e5 += (yt[a] / sc) ** 2
            e3 += (dyt[a] / sc) ** 2
        den = e5 + 0.01 * e3
        # (stages that overflowed make den NaN: err NaN then, a rejected step, not an exact one)
        err = 0.0 if den == 0.0 else abs(h) * e5 / math.sqrt(den * N_CONTROLLED)
        if not (err <= 1.0):
            fac = 0.2 if not math.isfinite(err) else max(0.2, 0.9 * err ** (-1.0 / 8.0))
            rejected = True
            n_rejected += 1
            h *= fac
            if h < 1e-14:
                status = ST_SINGULAR if aux[A_SINGULAR] != 0.0 else ST_STEP
            continue
        steps += 1
        event_values(t + h, ynew, p, md, inp, aux, g1)
        first = -1
        for k in range(N_E):
            if g0[k] > 0.0 and g1[k] <= 0.0:
                first = k
                break
        if first >= 0:
            _dense_coeffs(t, y, ynew, h, p, md, fs, inp, K, F, aux, ys, dyt, ws, iw, A6, lam)
            evaluations += N_K - N_STAGES - 1
            tbest = 2.0
            kbest = -1
            for k in range(N_E):
                if not (g0[k] > 0.0 and g1[k] <= 0.0):
                    continue
                a_, fa, b_, fb, side = 0.0, g0[k], 1.0, g1[k], 0
                for _it in range(80):
                    if b_ - a_ < 3 * XTOL or a_ >= tbest:  # (its bracket after the earliest)
                        break
                    x = (a_ * fb - b_ * fa) / (fb - fa) if fb != fa else 0.5 * (a_ + b_)
                    if not (a_ < x < b_):
                        x = 0.5 * (a_ + b_)
                    x = min(max(x, a_ + XTOL), b_ - XTOL)
                    _dense(y, F, x, yt)
                    if reads_evaluation(k):  # (the slides' values are the state's alone)
                        _evaluate(t + x * h, yt, p, md, fs, inp, dyt, aux, ws, iw, A6, lam)
                        evaluations += 1
                    event_values(t + x * h, yt, p, md, inp, aux, gt)
                    f = gt[k]
                    if f > 0.0:
                        a_, fa = x, f
                        if side == 1:
                            fb *= 0.5
                        side = 1
                    else:
                        b_, fb = x, f
                        if side == -1:
                            fa *= 0.5
                        side = -1
                if b_ < tbest:
                    tbest, kbest = b_, k
            x = tbest
            _dense(y, F, x, yt)
            t = t + x * h
            for a in range(n):
                y[a] = yt[a]
            evaluate(t, y, p, md, fs, inp, dyt, aux)
            evaluations += 1
            event_values(t, y, p, md, inp, aux, gt)
            _track(y, aux, peaks)
            for k in range(N_E):  # the others at the same instant fire with it
                g1[k] = gt[k]
            fired = 0
            for k in range(N_E):
                if k == kbest or (g0[k] > 0.0 and g1[k] <= 0.0):
                    if nev < elog.shape[0]:
                        elog[nev, 0] = t
                        elog[nev, 1] = k
                    r = _fire(k, t, y, p, md, fs, inp, rec)
                    nev += 1
                    if r != 0:
                        fired = r
            if fired == 1:
                status = ST_OK
            elif fired == -1:
                status = ST_FELL
            if not math.isfinite(y[NQ]):  # an impact's constraint matrix was singular
                status = ST_SINGULAR
            evaluations += _settle(t, y, p, md, fs, inp, K[0], aux)
            event_values(t, y, p, md, inp, aux, g0)
            for i in range(2):  # a servo whose touchdown time passed is at its end
                if md[M_RST + i] == 0 and y[Y_SV + i] < 1.0 and aux[A_TTD + i] <= t:
                    y[Y_SV + i] = 1.0
            _track(y, aux, peaks)
        else:
            t += h
            for a in range(n):
                y[a] = ynew[a]
                K[0, a] = K[N_STAGES, a]
            for k in range(N_E):
                g0[k] = g1[k]
            _track(y, aux, peaks)
        if nrec < rec_t.size:
            rec_t[nrec] = t
            for a in range(n):
                rec_y[nrec, a] = y[a]
            nrec += 1
        fac = 10.0 if err == 0.0 else min(10.0, max(0.2, 0.9 * err ** (-1.0 / 8.0)))
        # a step after a rejected one does not grow (scipy's rule; over bench_orbit_robots'
        # 25 solves 6 % fewer right-hand sides)
        if rejected:
            fac = min(fac, 1.0)
        rejected = False
        h *= fac
    out[O_STATUS] = status
    out[O_TIME] = t
    out[O_STEPS] = steps
    out[O_EVENTS] = nev
    out[O_REJECTED] = n_rejected
    out[O_EVALUATIONS] = evaluations
    for a in range(4):
        out[O_TD + a] = rec[a]
    out[O_LOSS_TD] = rec[4]
    out[O_LOSS_LOCK] = rec[5]
    for a in range(2):
        out[O_PEAK_TAU + a] = peaks[a]
        out[O_PEAK_W + a] = peaks[2 + a]
        out[O_FRIC + a] = peaks[4 + a]
    for a in range(N_INT):
        out[O_INT + a] = y[Y_W + a]
    out[O_E1] = energy(p, y)
    for a in range(Y_W):
        s1[a] = y[a]
    for a in range(2):
        s1[S_PHILO + a] = fs[a]
        s1[S_TNOM + a] = fs[2 + a] - t
        s1[S_CARRY + a] = fs[4 + a]
        s1[S_SWITCH + a] = fs[6 + a] - t
    for a in range(N_MODE):
        s1[S_MODE + a] = md[a]
    # the next stride starts at this apex: the legs' stance history is reset there
    s1[S_MODE + M_HAD] = 0.0
    s1[S_MODE + M_HAD + 1] = 0.0
    return nrec


@njit(cache=True)
def strides(p, s0, inp, tol, s1, out):
    """A batch: rows of s0 (N_S) and inp (N_I), one parameter row per stride or one for all."""
    rec_t = np.empty(0)
    rec_y = np.empty((0, NY))
    elog = np.empty((0, 2))
    for j in range(s0.shape[0]):
        try:
            stride(
                p[j if p.shape[0] > 1 else 0], s0[j], inp[j], tol, s1[j], out[j], rec_t, rec_y, elog
            )
        except Exception:  # noqa: BLE001 - numba's try: any error is this stride's status
            s1[j, :] = math.nan
            out[j, O_STATUS] = ST_RAISED
