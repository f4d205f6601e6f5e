"""Every packed layout of the compiled code, written once: the slots of each packed array.

The kernel (gait/_kernel.py), the solver (gait/_solver.py), the post-processing (energetics/),
the sweeps (study/) and the tests import the slots from here; no other module numbers them.

- the state vector ``s`` (X ... THD, the extra loss states LG ... HIPWORK);
- the model parameters ``par`` (P_*);
- an apex state, the start and end of a stride (A_*: y, theta, xdot, thetadot; apex y is
  column A_Y = 0 while the state's Y is slot 1: ``APEX_STATE`` maps one onto the other);
- the per-stride results ``info`` (I_*);
- the stance events, index ``N_EV_KINDS * leg + kind`` (EV_*);
- the kernel's float work array ``work`` (W_*, rows of N_FULL) and int work array ``iwork``
  (IW_*);
- the stride's sensitivities ``sens`` (SN_*), their work array ``swork`` (SW_*) and the
  stride Jacobian's rows and columns (J_*);
- the recorded step (``dt_rec < 0``): STEP_ROWS rows of the record per accepted stance step,
  written by ``pack_step`` and read by ``unpack_step``.

A slot name with a leg offset (LG, P_TAU, I_TD, ...) is the first of two: leg i at slot + i.
"""

from __future__ import annotations

from numba import njit

from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF

N_LEGS = 2
BACK, FRONT = 0, 1

# --- state vector ``s`` --------------------------------------------------------------------------
X, Y, TH, XD, YD, THD = 0, 1, 2, 3, 4, 5
N_BODY = 6
N_POSITION = 3  # the positions X, Y, TH lead the state
LG = 6  # ground deflection of leg i at LG + i (b_g lg' + r_g lg = F, lg = 0 at touchdown)
VISC = 8  # integral of ldot^2 (viscous leg-friction loss = b* times this)
PATH = 10  # integral of |ldot| (Coulomb loss = f_c* times this)
GROUND = 12  # integral of F lg' (ground loss)
HIPWORK = 14  # integral of tau_i phidot_i (work of hip torque i)
N_FULL = 16

# --- model parameters ``par`` --------------------------------------------------------------------
P_R, P_P, P_J = 0, 1, 2  # relative stiffness (virtual leg), half hip separation, inertia
P_B, P_FC = 3, 4  # leg viscous and Coulomb friction b*, f_c*
P_TAU = 5  # hip torques tau*_b, tau*_f at P_TAU + i (torque of the body on leg i, + ccw)
P_FAX = 7  # axial leg actuator forces f*_b, f*_f at P_FAX + i
P_RG, P_TAUG = 9, 10  # ground relative stiffness r_g and time constant tau_g* (b_g = tau_g r_g)
N_PAR = 11

# --- apex state (rows of ``apex`` and ``out_apex``) -----------------------------------------------
A_Y, A_TH, A_XD, A_THD = 0, 1, 2, 3
N_APEX = 4
APEX_STATE = (Y, TH, XD, THD)  # the state slot of each apex column

# --- per-stride results ``info`` -----------------------------------------------------------------
I_TIME = 0  # stride time
I_DIST = 1  # distance travelled
I_TD = 2  # touchdown time of leg i at I_TD + i
I_LO = 4  # liftoff time
I_GLO = 6  # absolute leg angle at liftoff
I_TOE = 8  # toe position
I_STEPS = 10  # accepted integration steps
I_RECORD = 11  # rows of the record at the stride's start
N_INFO = 12

# --- stance events: index N_EV_KINDS * leg + kind (all "falling" crossings) ----------------------
EV_LIFTOFF, EV_TOUCHDOWN, EV_HIP_GROUND, EV_COLLAPSE = 0, 1, 2, 3
N_EV_KINDS = 4
N_EVENTS = N_LEGS * N_EV_KINDS

# --- float work array ``work``: N_WORK rows of N_FULL ---------------------------------------------
N_K = 16  # DOP853 stages (12), the stage of f(ynew) and 3 of the dense output
W_K = 0  # rows W_K : W_K + N_K: the stage derivatives K
N_DENSE = 7  # coefficients of the 7th-order continuous extension
W_F = W_K + N_K  # rows W_F : W_F + N_DENSE: its coefficients F
W_YNEW = W_F + N_DENSE  # the step's result
W_YTMP = W_YNEW + 1  # a scratch state
W_F0 = W_YTMP + 1  # f(s) at the step's start (one row, as a 2-d block W_F0 : W_F0 + 1)
W_G_OLD = W_F0 + 1  # event values at the step's start (N_EVENTS)
W_G_NEW = W_G_OLD + 1  # at its end
W_G_TMP = W_G_NEW + 1  # while an event is located
W_LEGS = W_G_TMP + 1  # per-leg floats, by column:
WL_TOE = 0  # toe position of leg i at column WL_TOE + i
WL_CTD = 2  # cos of its touchdown angle (its hip height at touchdown)
WL_T_LEG = 4  # flight: time of its next event
N_WL = 6
N_WORK = W_LEGS + 1

# --- int work array ``iwork`` --------------------------------------------------------------------
IW_LEGS = 0  # progress of leg i through the stride (PENDING, IN_STANCE, DONE) at IW_LEGS + i
IW_CONTACT = 2  # leg i on the ground
IW_EV = 4  # IW_EV : IW_EV + N_EVENTS: events that ended the last stance
N_IWORK = IW_EV + N_EVENTS

# --- stride sensitivities ``sens``: N_SENS rows, one column per input seeded --------------------
# Rows X ... THD: derivatives of the body state; SN_TOE + i: of the toe of leg i (fixed at its
# touchdown); SN_TIME: of the elapsed stride time; SN_GAMMA + i: of the touchdown angle of leg i
# (the seed, read only). See gait/_sensitivity.py.
SN_TOE = N_BODY
SN_TIME = SN_TOE + N_LEGS
SN_GAMMA = SN_TIME + 1
N_SENS = SN_GAMMA + N_LEGS

# --- sensitivity work ``swork``: (N_SWORK, N_BODY, columns) -------------------------------------
SW_K = 0  # SW_K : SW_K + N_K: the stage derivatives of the body rows of ``sens``
SW_F = SW_K + N_K  # SW_F : SW_F + N_DENSE: their continuous extension's coefficients
SW_STAGE = SW_F + N_DENSE  # a stage's sensitivities
N_SWORK = SW_STAGE + 1

# --- stride Jacobian (stride_jacobians): rows d(next apex, stride time, distance), columns
# d(apex y, theta, xdot, thetadot, touchdown angle gamma_b, gamma_f) ----------------------------
J_TIME, J_DIST = N_APEX, N_APEX + 1  # rows after the apex state A_*
N_JAC_OUT = N_APEX + 2
J_GAMMA = N_APEX  # column of gamma_b; gamma_f at J_GAMMA + 1 (apex columns A_*)
N_JAC_IN = N_APEX + N_LEGS

# --- recorded step (``dt_rec < 0``): STEP_ROWS rows of the record (N_FULL columns) per step -------
# The first row holds the body state at the step's start (columns 0 : N_BODY), h and the
# fraction x_end of the step taken (1, or the located event); the N_DENSE x N_BODY coefficients
# of its continuous extension follow row-major from the second row on. The record's time of
# each row is the step's start, its phase the step's phase.
STEP_H, STEP_X_END = N_BODY, N_BODY + 1
STEP_COEF = N_FULL  # flat index (row * N_FULL + column) of coefficient [0, 0]
STEP_ROWS = -(-(STEP_COEF + N_DENSE * N_BODY) // N_FULL)  # 4


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def step_slot(r, i):
    """(row offset, column) of the coefficient F[r, i] in a recorded step."""
    q = STEP_COEF + r * N_BODY + i
    return q // N_FULL, q % N_FULL


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def pack_step(rec_s, row, s, F, h, x_end):
    """Write the step (start state s, coefficients F, size h, fraction x_end) at ``row``."""
    for i in range(N_BODY):
        rec_s[row, i] = s[i]
    rec_s[row, STEP_H] = h
    rec_s[row, STEP_X_END] = x_end
    for r in range(N_DENSE):
        for i in range(N_BODY):
            dr, c = step_slot(r, i)
            rec_s[row + dr, c] = F[r, i]


@njit(cache=True, error_model="numpy", **_LEAF)
def unpack_step(rec_s, row, s0, F):
    """Start state s0 and coefficients F of the step recorded at ``row``; returns (h, x_end)."""
    for i in range(N_BODY):
        s0[i] = rec_s[row, i]
    for r in range(N_DENSE):
        for i in range(N_BODY):
            dr, c = step_slot(r, i)
            F[r, i] = rec_s[row + dr, c]
    return rec_s[row, STEP_H], rec_s[row, STEP_X_END]
