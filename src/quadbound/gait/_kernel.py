"""Compiled hybrid simulation of strides: analytic flight, DOP853 stance, events located exactly.

One stride runs from a flight apex through one stance of each leg to the next apex
(docs/conventions.md#stride). Flight is ballistic, so its events are roots of closed-form
functions (_flight.py). Stances are integrated by the explicit 8(5,3) Runge-Kutta pair of
Dormand and Prince (DOP853) with step control (_stance.py); an event is detected on an
accepted step by a sign change and located on the step's 7th-order dense output (_events.py).
The one stance loop takes the passive or the general model (_stance_models.py), the stride's
phases are joined in _stride.py.

This module holds the batch entries; it re-exports the kernel's codes and layouts (_codes.py,
model/layout.py) and the entries other modules call. Everything is numba-compiled; Python
wrappers live in ``stride.py``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..model.dynamics import is_passive
from ..model.layout import (  # noqa: F401 (the packed layouts; I_*, N_WORK, STEP_* re-exported)
    A_TH,
    A_THD,
    A_XD,
    A_Y,
    I_DIST,
    I_GLO,
    I_LO,
    I_RECORD,
    I_STEPS,
    I_TD,
    I_TIME,
    I_TOE,
    N_BODY,
    N_FULL,
    N_INFO,
    N_IWORK,
    N_WORK,
    STEP_ROWS,
    TH,
    THD,
    XD,
    Y,
)
from ..numerics import FAST as _FAST
from ._codes import *  # noqa: F403 (the statuses, phases and limits re-exported)
from ._codes import OK
from ._dop853_general import interpolate as _interpolate  # noqa: F401 (re-exported)
from ._stance import _inverse_eighth_root  # noqa: F401 (re-exported)
from ._stance_models import GENERAL, PASSIVE
from ._stride import initial_step, run_passive_stride, run_stride  # noqa: F401 (re-exported)


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def run_strides(
    par,
    apex,
    gtd,
    n,
    strides,
    rtol,
    atol,
    dt_rec,
    rec,
    out_apex,
    info,
    extra,
    status,
    done,
    phases,
    nph,
):
    """Run ``strides`` consecutive strides from each apex state (rows of ``apex``: y, theta,
    xdot, thetadot), sampling every dt_rec > 0 into ``rec``: the one compiled entry of the kernel.

    Per start e: the final apex in out_apex[e], extra states in extra[e], the status and the
    number of strides completed in status[e], done[e]; per stride q the rows e * strides + q of
    info, phases, nph. A failed stride ends its start's run. Passive rows take the passive
    model's stance loop.
    """
    m = apex.shape[0]
    work = np.empty((N_WORK, N_FULL))
    iwork = np.zeros(N_IWORK, np.int64)
    s = np.zeros(N_FULL)
    for e in range(m):
        s[:] = 0.0
        s[Y], s[TH], s[XD], s[THD] = apex[e, A_Y], apex[e, A_TH], apex[e, A_XD], apex[e, A_THD]
        pe = par[e]
        passive = n == N_BODY and is_passive(pe)
        t0 = 0.0
        st = OK
        q = 0
        while q < strides:
            row = e * strides + q
            h, info_row, phases_row = initial_step(pe), info[row], phases[row]
            stride = (s, n, pe, gtd[e], rtol, atol, h, t0, dt_rec, rec, work, iwork, info_row)
            # a call per model: PASSIVE and GENERAL are of different numba types
            if passive:  # the solver's stride; the passive model's loop (_stance_models.py)
                st, k, _ = run_stride(PASSIVE, *stride, phases_row, None)
            else:
                st, k, _ = run_stride(GENERAL, *stride, phases_row, None)
            nph[row] = k
            if st != OK:
                break
            t0 += info[row, I_TIME]
            q += 1
        status[e] = st
        done[e] = q
        out_apex[e, A_Y], out_apex[e, A_TH], out_apex[e, A_XD], out_apex[e, A_THD] = (
            s[Y],
            s[TH],
            s[XD],
            s[THD],
        )
        for i in range(n - N_BODY):
            extra[e, i] = s[N_BODY + i]


def _no_record():
    return (
        np.empty(0),
        np.empty((0, N_FULL)),
        np.empty(0, np.int8),
        np.zeros(1, np.int64),
    )


def stride_batch(par, apex, gtd, n, rtol, atol, out_apex, out_info, out_extra, status, phases, nph):
    """Map each apex state (rows of ``apex``: y, theta, xdot, thetadot) through one stride.

    C-contiguous float64 / int64 / int8 arrays as map_apex makes them; results in place.
    """
    done = np.empty(len(apex), np.int64)
    run_strides(
        par,
        apex,
        gtd,
        int(n),
        1,
        float(rtol),
        float(atol),
        0.0,
        _no_record(),
        out_apex,
        out_info,
        out_extra,
        status,
        done,
        phases,
        nph,
    )


def simulate_strides(
    par, apex, gtd, strides, rtol, atol, dt_rec, rec, info, phases, nph, out_apex=None
):
    """Run up to ``strides`` strides from an apex, sampling the trajectory every dt_rec > 0
    (or recording every stance step: dt_rec < 0, see STEP_ROWS).

    Returns (status, strides completed); per-stride results in rows of info, phases, nph; the
    last apex reached in ``out_apex`` (1, 4) if given.
    """
    status = np.empty(1, np.int64)
    done = np.empty(1, np.int64)
    run_strides(
        np.require(par, float, "CW")[None],
        np.require(apex, float, "CW")[None],
        np.require(gtd, float, "CW")[None],
        N_BODY,
        int(strides),
        float(rtol),
        float(atol),
        float(dt_rec),
        rec,
        np.empty((1, 4)) if out_apex is None else out_apex,
        info,
        np.empty((1, 0)),
        status,
        done,
        phases,
        nph,
    )
    return int(status[0]), int(done[0])
