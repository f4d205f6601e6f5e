"""The exact Jacobian of the passive stride map, from the compiled stride with sensitivities.

``stride_jacobians`` maps a batch of apex states through one passive stride each and returns,
per row, the Jacobian of (next apex y, theta, xdot, thetadot, stride time, distance) with
respect to (apex y, theta, xdot, thetadot, gamma_b, gamma_f) (layout J_*): the derivative of
the computed map (variational equations on the integrator's own steps, the event jumps;
gait/_sensitivity.py). Its 4 x 4 apex block at fixed touchdown angles is the monodromy matrix
of the apex map, whose eigenvalues are the gait's multipliers. ``monodromy_rows`` gives the
gait's stride and that 4 x 4 block in one call, optionally at a tighter tolerance from the point
one Newton step nearer the tighter map's fixed point (the multipliers of fixedpoint.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import ParameterError
from ..model.layout import (
    A_TH,
    A_THD,
    A_XD,
    A_Y,
    APEX_STATE,
    J_DIST,
    J_GAMMA,
    J_TIME,
    N_APEX,
    N_BODY,
    N_FULL,
    N_INFO,
    N_IWORK,
    N_JAC_IN,
    N_JAC_OUT,
    N_LEGS,
    N_SENS,
    N_SWORK,
    N_WORK,
    P_B,
    P_FAX,
    P_FC,
    P_TAU,
    SN_GAMMA,
    SN_TIME,
    TH,
    THD,
    XD,
    X,
    Y,
)
from ..numerics import FAST as _FAST
from ._kernel import MAX_PHASES, OK, STRIDE_TOL, initial_step, run_passive_stride
from ._linear3 import _solve3

POLISH_LIMIT = 1e-6  # rad: a polishing step beyond this finds no fixed point near the row's


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def stride_jacobians(par, apex, gtd, rtol, atol, out_apex, jac, status):
    """Rows of passive ``par`` (m, N_PAR), ``apex`` (m, 4), ``gtd`` (m, 2): the next apex into
    out_apex (m, 4), the Jacobian into jac (m, N_JAC_OUT, N_JAC_IN), the stride's status."""
    ws = stride_workspace()
    s = ws[0]
    sens = np.zeros((N_SENS, N_JAC_IN))
    sw = np.empty((N_SWORK, N_BODY, N_JAC_IN))
    for e in range(apex.shape[0]):
        s[:] = 0.0
        s[Y], s[TH], s[XD], s[THD] = apex[e, A_Y], apex[e, A_TH], apex[e, A_XD], apex[e, A_THD]
        sens[:] = 0.0
        for q in range(N_APEX):
            sens[APEX_STATE[q], q] = 1.0
        for i in range(N_LEGS):
            sens[SN_GAMMA + i, J_GAMMA + i] = 1.0
        g = gtd[e]
        status[e] = _workspace_stride(par[e], g, rtol, atol, ws, (sens, sw, g))
        for q in range(N_APEX):
            out_apex[e, q] = s[APEX_STATE[q]]
        for c in range(N_JAC_IN):
            for q in range(N_APEX):
                jac[e, q, c] = sens[APEX_STATE[q], c]
            jac[e, J_TIME, c] = sens[SN_TIME, c]
            jac[e, J_DIST, c] = sens[X, c]


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def stride_workspace():
    """Scratch of one plain or sensitive stride: (state, work, iwork, info, phases, record)."""
    rec = (np.empty(0), np.empty((0, N_FULL)), np.empty(0, np.int8), np.zeros(1, np.int64))
    return (
        np.zeros(N_FULL),
        np.empty((N_WORK, N_FULL)),
        np.zeros(N_IWORK, np.int64),
        np.empty(N_INFO),
        np.zeros(MAX_PHASES, np.int8),
        rec,
    )


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _workspace_stride(par, gtd, rtol, atol, ws, var):
    """One passive stride from ws's state (stride_workspace()) at touchdown angles gtd; ``var``:
    the sensitivities it carries (run_stride's (sens, swork, gtd)) or None; its status."""
    s, work, iwork, info, phases, rec = ws
    st, _, _ = run_passive_stride(
        s, par, gtd, rtol, atol, initial_step(par), 0.0, 0.0, rec, work, iwork, info, phases, var
    )
    return st


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def apex_residuals(par, targets, u, tol, ws, r, var):
    """The gait solver's residuals r (next apex theta, xdot, thetadot minus theta, Froude
    number, pitch rate) of one passive stride at rtol = atol = tol from the apex at ``targets``
    with unknowns u = (theta, gamma_b, gamma_f); ``var``: its sensitivities (run_stride's) or
    None; the stride's status. ``ws``: stride_workspace()."""
    s = ws[0]
    s[:] = 0.0
    s[Y], s[TH], s[XD], s[THD] = targets[0], u[0], targets[1], targets[2]
    st = _workspace_stride(par, u[1:3], tol, tol, ws, var)
    r[0] = s[TH] - u[0]
    r[1] = s[XD] - targets[1]
    r[2] = s[THD] - targets[2]
    return st


# inlined at numba's IR level (into the multipliers' polish and the exact Jacobian's callers):
# a compiled function of its own is one level more of the tree, whose whole linked code (the
# stride with sensitivities, ~1.3 MB of IR) LLVM optimises and emits again there; inlined, the
# multipliers' child compiles ~1.2 CPU s less (bench_compile --commands gait), bit for bit
@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def residual_sensitivities(par, targets, u, ws, r, jac, tol):
    """The gait solver's residuals r (apex_residuals) and their exact Jacobian dr/du from one
    stride with sensitivities at rtol = atol = tol; the stride's status."""
    sens = np.zeros((N_SENS, 3))
    sens[TH, 0] = 1.0
    sens[SN_GAMMA, 1] = 1.0
    sens[SN_GAMMA + 1, 2] = 1.0
    sw = np.empty((N_SWORK, N_BODY, 3))
    st = apex_residuals(par, targets, u, tol, ws, r, (sens, sw, u[1:3]))
    for q in range(3):
        jac[0, q] = sens[TH, q] - (1.0 if q == 0 else 0.0)
        jac[1, q] = sens[XD, q]
        jac[2, q] = sens[THD, q]
    return st


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def exact_residual_jacobian(par, targets, u, ws, r, jac):
    """residual_sensitivities at the stride's STRIDE_TOL (as _newton._residual)."""
    return residual_sensitivities(par, targets, u, ws, r, jac, STRIDE_TOL)


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _polish(par, z, tol, ws):
    """One Newton step of the three apex equations at rtol = atol = tol from z = (apex,
    gamma_b, gamma_f) (theta and the angles updated in place); False where its stride fails
    or the step exceeds POLISH_LIMIT (no fixed point of that map this near: z kept)."""
    targets = np.array([z[A_Y], z[A_XD], z[A_THD]])
    u = np.array([z[A_TH], z[N_APEX], z[N_APEX + 1]])
    r = np.empty(3)
    jac = np.empty((3, 3))
    step = np.empty(3)
    if residual_sensitivities(par, targets, u, ws, r, jac, tol) != OK:
        return False
    _solve3(jac, r, np.empty((3, 3)), step)
    if not max(abs(step[0]), abs(step[1]), abs(step[2])) <= POLISH_LIMIT:
        return False
    z[A_TH] -= step[0]
    z[N_APEX] -= step[1]
    z[N_APEX + 1] -= step[2]
    return True


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _apex_monodromy(par, z, tol, ws, jac):
    """The 4 x 4 monodromy matrix at z = (apex, gamma_b, gamma_f) into jac, from a stride with
    the apex sensitivities at rtol = atol = tol; the stride's status."""
    s = ws[0]
    sens = np.zeros((N_SENS, N_APEX))
    s[:] = 0.0
    for q in range(N_APEX):
        s[APEX_STATE[q]] = z[q]
        sens[APEX_STATE[q], q] = 1.0
    sw = np.empty((N_SWORK, N_BODY, N_APEX))
    gtd = z[N_APEX:]
    st = _workspace_stride(par, gtd, tol, tol, ws, (sens, sw, gtd))
    for q in range(N_APEX):
        for c in range(N_APEX):
            jac[q, c] = sens[APEX_STATE[q], c] if st == OK else math.nan
    return st


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def monodromy_rows(
    par, apex, gtd, rtol, atol, tol, polish, out_apex, info, phases, nph, status, jac, polished
):
    """Rows of passive ``par``, ``apex``, ``gtd``: the stride at rtol, atol (next apex, info,
    phase codes and count, status; as the batch map) and the monodromy matrix
    (jac, (m, 4, 4); NaN where its stride fails) from the stride with sensitivities at rtol =
    atol = tol, with ``polish`` at the point one Newton step nearer that map's fixed point
    (_polish; the row's own point where that step fails). ``polished`` (m,) says which: 1 at
    the polished point, 0 at the row's own (the polish failed, or ``polish`` is off)."""
    ws = stride_workspace()
    s, work, iwork, _, _, rec = ws
    z = np.empty(N_APEX + N_LEGS)
    # no columns: the plain stride, state for state, from the stride with sensitivities (one
    # compiled stride in this tree, not two; _sensitivity.py)
    no_sens = np.zeros((N_SENS, 0))
    no_sw = np.empty((N_SWORK, N_BODY, 0))
    for e in range(apex.shape[0]):
        pe = par[e]
        s[:] = 0.0
        for q in range(N_APEX):
            s[APEX_STATE[q]] = apex[e, q]
        status[e], nph[e], _ = run_passive_stride(
            s,
            pe,
            gtd[e],
            rtol,
            atol,
            initial_step(pe),
            0.0,
            0.0,
            rec,
            work,
            iwork,
            info[e],
            phases[e],
            (no_sens, no_sw, gtd[e]),
        )
        for q in range(N_APEX):
            out_apex[e, q] = s[APEX_STATE[q]]
            z[q] = apex[e, q]
        z[N_APEX], z[N_APEX + 1] = gtd[e, 0], gtd[e, 1]
        polished[e] = 1 if polish and _polish(pe, z, tol, ws) else 0
        _apex_monodromy(pe, z, tol, ws, jac[e])


def stride_jacobian_rows(par, apex, gtd, rtol, atol):
    """Python entry of stride_jacobians: (next apex (m, 4), Jacobians (m, 6, 6), status (m,)),
    NaN where a stride failed. ``par`` rows must be passive (no losses or actuation)."""
    if not np.all(passive_rows(par)):
        raise ParameterError(
            "par is invalid: the exact stride Jacobian is of the passive model only (leg friction,"
            " hip torques and axial forces must be zero)"
        )
    par = np.require(par, float, "CW")
    apex = np.require(apex, float, "CW")
    gtd = np.require(gtd, float, "CW")
    m = len(apex)
    out = np.empty((m, N_APEX))
    jac = np.empty((m, N_JAC_OUT, N_JAC_IN))
    status = np.empty(m, np.int64)
    stride_jacobians(par, apex, gtd, float(rtol), float(atol), out, jac, status)
    bad = status != OK
    out[bad] = np.nan
    jac[bad] = np.nan
    return out, jac, status


def passive_rows(par) -> np.ndarray:
    """Rows of packed parameters with no losses or actuation (as dynamics.is_passive)."""
    return np.logical_not(np.atleast_2d(par)[:, _ACTIVE].any(axis=1))


_ACTIVE = np.array([P_B, P_FC, P_TAU, P_TAU + 1, P_FAX, P_FAX + 1])  # passive_rows' columns
