"""The machine's periodic bound: a fixed point of the compiled model's stride map on its whole
apex state, found from the template's active gait (at the leg mass asked, else by
continuation in leg mass).

The map. One stride of the machine model (dynamics.machine_stride) takes the apex state s (the
torso, the legs' hip angles, lengths and rates, the swing servos' internal states) and the
stride inputs u (the touchdown angles and the stance torque; the swing's nominal timing held) to
the next apex state. Its legs' state carries over from stride to stride: a leg still swinging
at the apex ends its swing from there, so the torso's four apex coordinates alone are not a
state of this map (a leg-swing mode they cannot see).

The fixed point. The torso's apex height, forward speed and pitch rate are the design's targets
(the template's apex; x and the vertical speed are 0 at an apex), so the unknowns are the apex
pitch, the legs' and servos' state (FREE) and the three inputs, and the equations are
s'[STATE] = s[STATE] (the torso's four and FREE less the pitch): as many as the unknowns.
Newton-Picard solves them first: Newton on the pitch and the inputs for the torso's four
equations, the legs' state by Picard iteration (the stride's own output at the apex, corrected
to first order for Newton's step), since the whole map contracts strongly in the legs' and
servos' directions once the torso's equations hold (measured 0.04 at 3 % legs): 5 strides per
Jacobian instead of 26, the strides at a coarse tolerance until the residual is small. Where it
fails, Newton on all the unknowns: its Jacobian by forward differences over one batch of
strides (dynamics.machine_strides), kept with Broyden's update while each step cuts the
residual to 0.7 of its last (numerics.newton's ``broyden``). The map is smooth between the
events of one event sequence, and the stride's own tolerance TOL sets the residual's floor
(~1e-9 at 1e-10).

The start and the continuation. From the template's active gait (its inputs, apex pitch and
swing timing, as verify runs the MuJoCo robot), one stride of the machine gives the legs' state
and the mode flags at an apex; Newton starts there at the leg mass asked (first from a
neighbouring robot's orbit where one is given, ``guess``). Where it fails, the same start at
light legs begins a continuation in leg mass, each leg mass from the last orbit, a failed step
halved; the path ends where Newton still fails: the gait's leg mass is then the last reached,
with its status saying so (``path`` holds every try).

The linearisation. A = ds'/ds over STATE at the inputs held, B = ds'/du, by central
differences at the fixed point: the multipliers of the whole map (the leg-swing mode among
them) and the full-state law of :func:`full_state_lqr`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..control._law import lqr_solution
from ..numerics import NewtonResult, newton
from ..serialize import json_safe
from . import _multibody as mb
from .description import RobotDescription
from .dynamics import (
    STATUS_REASONS,
    MachineStride,
    machine_stride,
    machine_strides,
    parameters,
    start_state,
    stride_inputs,
)
from .full_state import APEX, FullStateLaw
from .template import TemplateLaw, TemplateSwing, template_law, template_swing

# the apex state's entries Newton moves: pitch; legs' hip angles and slides; their rates; the
# swing servos' progress, low-passed torso acceleration, start angle, nominal time, carry
FREE = np.array([2, 3, 4, 5, 6, 10, 11, 12, 13, *range(mb.Y_SV, mb.S_MODE)])
TORSO = list(APEX)  # the torso's apex entries (y, theta, xdot, thetadot) in the state
STATE = np.array([*TORSO, *FREE[1:]])  # the map's state: the torso's four + FREE less the pitch
AT_APEX_ZERO = [0, mb.NQ + 1]  # x and the vertical speed, 0 at an apex
INPUTS = np.array([mb.I_UB, mb.I_UF, mb.I_UT])
TOL = 1e-10  # the strides' tolerance
RESIDUAL = 1e-8  # Newton's: max |s'[STATE] - s[STATE]|, two orders above the strides' floor
FD_STEP = 1e-6  # forward differences (relative to max(1, |z|)): truncation ~1e-6, noise ~1e-4
CENTRAL_STEP = 1e-5  # the linearisation's central differences
MAX_ITERATIONS = 20
HALVINGS = 3  # a continuation step whose Newton fails is halved at most this often in a row
# a step that cut the residual to this share of its last keeps the Jacobian with Broyden's
# update (numerics.newton); measured over eight robots from the template's start, 0.5 % to 8 %
# legs: 1504 strides in all at 0.7, 3121 at 0.1, and 0.9999 lost three of the eight
BROYDEN_RATE = 0.7


@dataclass(frozen=True)
class HipDemand:
    """A stride's demand on ONE physical hip (the larger of the back and front hips' each),
    dimensionless: torques in m g l0, speeds in sqrt(g / l0) (a virtual leg's torque is its two
    drives'); ``power`` the four drives' net mean power (m g l0 per sqrt(l0 / g));
    ``torque_rms_all`` the RMS torque over all four drives (their copper loss; ``torque_rms``
    is the larger hip's, the rating's)."""

    torque_rms: float
    torque_peak: float
    speed_peak: float
    speed_rms: float
    power: float
    torque_rms_all: float = math.nan

    @classmethod
    def of_stride(cls, stride: MachineStride) -> HipDemand:
        return cls(
            torque_rms=0.5 * float(np.max(stride.torque_rms)),
            torque_peak=0.5 * float(np.max(stride.torque_peak)),
            speed_peak=float(np.max(stride.speed_peak)),
            speed_rms=float(np.max(stride.speed_rms)),
            power=float(np.sum(stride.hip_work)) / stride.time,
            torque_rms_all=0.5 * float(np.sqrt(np.mean(stride.torque_rms**2))),
        )

    def si(self, mass: float, leg_length: float, gravity: float) -> dict[str, float]:
        """N m, rad/s and W for a robot of ``mass`` kg, legs ``leg_length`` m."""
        torque, rate = mass * gravity * leg_length, math.sqrt(gravity / leg_length)
        return {
            "torque_rms": self.torque_rms * torque,
            "torque_peak": self.torque_peak * torque,
            "speed_peak": self.speed_peak * rate,
            "speed_rms": self.speed_rms * rate,
            "power": self.power * torque * rate,
            "torque_rms_all": self.torque_rms_all * torque,
        }


@dataclass(frozen=True)
class MachineGait:
    """A periodic bound of the machine model (dimensionless; per virtual leg)."""

    status: str  # "ok", or why the gait is not at the leg mass asked for
    leg_mass: float  # the leg mass (fraction of the robot, per physical leg) it was found at
    state: np.ndarray  # s* (N_S): the apex state
    inputs: np.ndarray  # u* (N_I): the stride's input row
    stride: MachineStride | None  # the stride from s* at u*
    residual: float  # max |s'[STATE] - s[STATE]|
    A: np.ndarray  # ds'/ds over STATE, inputs held
    B: np.ndarray  # ds'/du over STATE x INPUTS
    path: tuple[tuple[float, int, float], ...]  # (leg mass, Newton iterations, residual)
    strides: int  # machine strides run in all
    jacobian: np.ndarray | None = None  # Newton-Picard's last ds'/da (a neighbour's start)
    screened: bool = False  # found to SCREEN_RESIDUAL with strides at COARSE_TOL (a ranking's)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def multipliers(self) -> np.ndarray:
        """The whole map's eigenvalues, largest modulus first."""
        if not self.A.size:  # not linearised
            return np.zeros(0, complex)
        if not np.all(np.isfinite(self.A)):  # no linearisation (the status says why)
            return np.full(len(self.A), complex(math.nan))
        ev = np.linalg.eigvals(self.A)
        return ev[np.argsort(-np.abs(ev))]

    @property
    def apex(self) -> np.ndarray:
        """(y, theta, xdot, thetadot) of the torso at the apex."""
        return self.state[TORSO].copy()

    @property
    def demand(self) -> HipDemand | None:
        """The orbit's stride's demand per physical hip (None without a stride)."""
        return HipDemand.of_stride(self.stride) if self.stride is not None else None

    @property
    def law_inputs(self) -> np.ndarray:
        """(gamma_back, gamma_front, tau) (tau in m g l0, the virtual leg pair's)."""
        return self.inputs[INPUTS].copy()

    def to_dict(self) -> dict:
        st = self.stride
        return {
            "status": self.status,
            "leg_mass": self.leg_mass,
            "apex": self.apex.tolist(),
            "inputs": self.law_inputs.tolist(),
            "residual": self.residual,
            "spectral_radius": float(np.max(np.abs(self.multipliers))) if self.A.size else None,
            "multipliers": [[v.real, v.imag] for v in self.multipliers] if self.A.size else [],
            "path": [list(p) for p in self.path],
            "strides": self.strides,
            "stride_time": st.time if st else None,
            "torque_rms": st.torque_rms.tolist() if st else None,
            "torque_peak": st.torque_peak.tolist() if st else None,
            "speed_peak": st.speed_peak.tolist() if st else None,
        }


@dataclass(frozen=True)
class OrbitSolve:
    """Where a fixed-point solve stopped: Newton's result, the state and input rows it ended
    at, the strides it ran; the stride from those rows where the solve ran it at the
    tolerance it ended at (None otherwise), and Newton-Picard's last Jacobian ds'/da (rows
    (pitch, INPUTS); a start for a neighbouring robot's solve; None from full Newton)."""

    result: NewtonResult
    state: np.ndarray
    inputs: np.ndarray
    strides: int
    stride: MachineStride | None = None
    jacobian: np.ndarray | None = None

    @property
    def converged(self) -> bool:
        return self.result.converged

    def to_dict(self) -> dict:
        return json_safe(asdict(self))


def _with(s, u, z):
    """The state and input rows with the unknowns z = (s[FREE], u[INPUTS]) put in."""
    s, u = s.copy(), u.copy()
    s[FREE] = z[: FREE.size]
    u[INPUTS] = z[FREE.size :]
    return s, u


def _residuals(p, s, u, Z):
    """s'[STATE] - s[STATE] for each row of unknowns Z (a batch), NaN where a stride failed;
    and each stride's status (0: it ran)."""
    S, U = np.empty((len(Z), mb.N_S)), np.empty((len(Z), mb.N_I))
    for j, z in enumerate(Z):
        S[j], U[j] = _with(s, u, z)
    s1, out = machine_strides(p, S, U, TOL)
    R = s1[:, STATE] - S[:, STATE]
    status = out[:, mb.O_STATUS].astype(int)
    R[status != 0] = math.nan
    return R, status


def _differences(run, base, h):
    """Forward differences of ``run`` (a diagonal of steps -> (values, statuses), a row per
    step) from ``base`` with the steps ``h``, backward where a forward stride fails (a step
    across an event's edge): (the differences (a row per step), strides run), or why a stride
    failed and the strides run."""
    H = np.diag(h)
    values, status = run(H)
    bad = np.flatnonzero(status)
    if bad.size:
        H[bad] *= -1.0
        values[bad], status[bad] = run(H[bad])
    if np.any(status):
        return _failed(int(status[status != 0][0])), len(h) + bad.size
    return (values - base) / np.diag(H)[:, None], len(h) + bad.size


def _failed(status: int) -> str:
    return f"a stride of the Newton iteration failed: {STATUS_REASONS.get(status, status)}"


def periodic_gait(
    p,
    state,
    inputs,
    *,
    tol: float = RESIDUAL,
    max_iterations: int = MAX_ITERATIONS,
    screen: bool = False,
    jacobian=None,
) -> OrbitSolve:
    """The fixed point from ``state`` and ``inputs`` (rows N_S, N_I; the torso's y, xdot,
    thetadot in ``state`` are the targets, its x and ydot 0): Newton-Picard first (from
    ``jacobian``, a neighbour's, where given), and where it fails Newton on all the unknowns
    from the same start. ``screen``: Newton-Picard alone, its strides at COARSE_TOL to a
    residual of ``tol`` (SCREEN_RESIDUAL: newton_picard)."""
    solve = newton_picard(
        p, state, inputs, tol=tol, max_iterations=max_iterations, screen=screen, jacobian=jacobian
    )
    if solve.converged or screen:
        return solve
    full = full_newton(p, state, inputs, tol=tol, max_iterations=max_iterations)
    return replace(full, strides=solve.strides + full.strides)


def full_newton(p, state, inputs, *, tol: float = RESIDUAL, max_iterations: int = MAX_ITERATIONS):
    """Newton on the whole apex state (FREE and INPUTS: forward differences of every unknown);
    arguments and result as :func:`periodic_gait`'s."""
    s, u = np.asarray(state, float).copy(), np.asarray(inputs, float).copy()
    s[AT_APEX_ZERO] = 0.0
    z0 = np.concatenate([s[FREE], u[INPUTS]])
    count = [0]

    def evaluate(z):
        count[0] += 1
        R, status = _residuals(p, s, u, z[None])
        return _failed(int(status[0])) if status[0] else (R[0], None)

    def jacobian(z, r):
        h = FD_STEP * np.maximum(1.0, np.abs(z))
        D, k = _differences(lambda H: _residuals(p, s, u, z + H), r, h)
        count[0] += k
        return D if isinstance(D, str) else D.T

    res = newton(
        evaluate,
        z0,
        tol=tol,
        max_iterations=max_iterations,
        jacobian=jacobian,
        broyden=BROYDEN_RATE,
    )
    s1, u1 = _with(s, u, res.x)
    return OrbitSolve(res, s1, u1, count[0])


# Newton-Picard: Newton on the pitch and the inputs (the torso's four equations), Picard on the
# legs' and servos' state (the stride's own output, corrected to first order for Newton's step).
# Its rate is the leg block's spectral radius once the torso's equations are solved: 0.04 on the
# default robot at 3 % legs (whose whole map has 5 multipliers of 25 above 0.001)
LEGS = FREE[1:]
PICARD_UNKNOWNS = 1 + INPUTS.size  # the apex pitch and INPUTS
COARSE_TOL = 1e-7  # the strides' tolerance until the residual is below COARSE_RESIDUAL
COARSE_RESIDUAL = 1e-5
COARSE_FD_STEP = 1e-4  # the forward differences' step there (the strides' noise ~1e-7 / 1e-4)
# a fresh Jacobian's rate (the residual's cut per full step; measured ~0.1 at 3 % legs): a
# Jacobian is refreshed where the strides it would save at this rate outnumber its cost
FRESH_RATE = 0.1
PICARD_GROWTH = 2.0  # a step whose residual grows more than this is halved
# a screen's residual (strides at COARSE_TOL throughout, whose own error is ~3e-7 at the
# default robot): the orbit's demand to ~3e-4, a ranking's precision (measured over r 20-30 at
# 3 % legs, the peak torque's error the largest: a peak is tracked at the strides' steps)
SCREEN_RESIDUAL = 1e-4


def _picard_rows(p, s, u, H, tol):
    """Strides from (s, u) with a = (pitch, INPUTS) moved by each row of H: (s', statuses)."""
    S, U = np.repeat(s[None], len(H), 0), np.repeat(u[None], len(H), 0)
    S[:, 2] += H[:, 0]
    U[:, INPUTS] += H[:, 1:]
    s1, out = machine_strides(p, S, U, tol)
    return s1, out[:, mb.O_STATUS].astype(int)


def _picard_jacobian(p, s, u, s1, tol, step):
    """(ds'/da at (s, u), a row per unknown a = (pitch, INPUTS), or why a stride failed;
    strides run) by one-sided differences (_differences) from the stride s1 there (at
    ``tol``)."""
    h = step * np.maximum(1.0, np.abs(np.concatenate([s[[2]], u[INPUTS]])))
    return _differences(lambda H: _picard_rows(p, s, u, H, tol), s1, h)


def newton_picard(
    p,
    state,
    inputs,
    *,
    tol: float = RESIDUAL,
    max_iterations: int = MAX_ITERATIONS,
    screen: bool = False,
    jacobian=None,
) -> OrbitSolve:
    """The fixed point by Newton on a = (pitch, INPUTS) for the torso's four equations, the legs'
    state by Picard: each stride's legs at the apex are the next iterate's, plus ds'/da times
    Newton's step in a (the forward differences give both). A step whose stride fails or whose
    residual grows PICARD_GROWTH-fold is halved (HALVINGS times at most); the Jacobian is
    refreshed after a halving, or where a full step's rate would take more strides to the
    phase's residual than a fresh Jacobian (_refresh). The strides run at COARSE_TOL
    until the residual is below COARSE_RESIDUAL, then at TOL (a coarse stride that fails, an
    event its longer steps miss, is run again at TOL, and that point's Jacobian is taken at
    TOL); ``screen``: at COARSE_TOL to the end
    (its floor ~1e-6: ``tol`` SCREEN_RESIDUAL, a ranking's precision). ``jacobian``: ds'/da to
    start from (a neighbouring robot's solve's), else forward differences at the start.
    Arguments as :func:`periodic_gait`'s; the residual over STATE."""
    s, u = np.asarray(state, float).copy(), np.asarray(inputs, float).copy()
    s[AT_APEX_ZERO] = 0.0
    count, fine = 0, False
    last, at_tol = None, False  # the raw output row of the stride s1 came from; at TOL?

    def stride(s, u):
        """s' at (s, u), or why it fails (at TOL as well, where a coarse stride fails: that
        point's Jacobian then at TOL too, the next point's strides coarse again)."""
        nonlocal count, last, at_tol
        for tol_ in (COARSE_TOL, TOL)[fine:]:
            s1, out = machine_strides(p, s, u, tol_)
            count += 1
            if out[0, mb.O_STATUS] == 0:
                last, at_tol = out[0], tol_ == TOL
                return s1[0]
        return _failed(int(out[0, mb.O_STATUS]))

    s1, history, r = stride(s, u), [], None
    D = None if jacobian is None else np.array(jacobian, float)
    D_last = D  # the last Jacobian computed (or given): a neighbour's start
    reason = s1 if isinstance(s1, str) else ""
    for _ in range(max_iterations):
        if reason:
            break
        r = s1[STATE] - s[STATE]
        res = float(np.max(np.abs(r)))
        if (fine or screen) and res <= tol:
            history.append(res)
            break
        if not fine and not screen and res < COARSE_RESIDUAL:  # this point at TOL (D kept)
            fine = True
            s1 = stride(s, u)
            reason = s1 if isinstance(s1, str) else ""
            continue
        history.append(res)
        if D is None:
            D, k = _picard_jacobian(
                p, s, u, s1, TOL if at_tol else COARSE_TOL, FD_STEP if at_tol else COARSE_FD_STEP
            )
            count += k
            if isinstance(D, str):
                reason = D
                break
            D_last = D
        torso = D[:, TORSO].T.copy()  # d(s'[TORSO] - s[TORSO])/da: s[theta] is a[0]
        torso[1, 0] -= 1.0
        try:
            da = -np.linalg.solve(torso, r[:4])
        except np.linalg.LinAlgError:
            reason = "Newton-Picard's torso Jacobian is singular"
            break
        d_legs = s1[LEGS] + D[:, LEGS].T @ da - s[LEGS]
        why = ""
        for halving in range(HALVINGS + 1):
            lam = 0.5**halving
            st, ut = s.copy(), u.copy()
            st[LEGS] += lam * d_legs
            st[2] += lam * da[0]
            ut[INPUTS] += lam * da[1:]
            t1 = stride(st, ut)
            why = t1 if isinstance(t1, str) else ""
            if not why and np.max(np.abs(t1[STATE] - st[STATE])) < PICARD_GROWTH * res:
                break
        else:
            reason = f"Newton-Picard's step failed ({why or 'the residual grew'})"
            break
        now = float(np.max(np.abs(t1[STATE] - st[STATE])))
        goal = tol if fine or screen else COARSE_RESIDUAL
        s, u, s1 = st, ut, t1
        if lam < 1.0 or _refresh(res, now, goal):
            D_last, D = D, None  # a fresh Jacobian at the next step
    else:
        reason = f"no convergence in {max_iterations} iterations"
    z = np.concatenate([s[FREE], u[INPUTS]])
    result = NewtonResult(z, r, reason == "", tuple(history), reason)
    ran = MachineStride.from_rows(s1, last) if not reason and (fine or screen) else None
    return OrbitSolve(result, s, u, count, ran, D_last)


def _refresh(before: float, after: float, goal: float) -> bool:
    """Whether a fresh Jacobian (PICARD_UNKNOWNS strides, then FRESH_RATE a step) reaches
    ``goal`` in fewer strides than steps at the rate after / before the last step had."""
    if after <= goal:
        return False
    if after >= before:
        return True
    decades = math.log(after / goal)
    return decades / math.log(before / after) > PICARD_UNKNOWNS + decades / -math.log(FRESH_RATE)


def linearisation(p, state, inputs):
    """(A, B): ds'/ds over STATE, ds'/du over INPUTS, central differences at (state, inputs)."""
    base = np.concatenate([state[STATE], inputs[INPUTS]])
    n, m = STATE.size, INPUTS.size
    h = CENTRAL_STEP * np.maximum(1.0, np.abs(base))
    S = np.repeat(state[None], 2 * (n + m), 0)
    U = np.repeat(inputs[None], 2 * (n + m), 0)
    for k in range(n + m):
        for sign, row in ((1.0, k), (-1.0, n + m + k)):
            if k < n:
                S[row, STATE[k]] += sign * h[k]
            else:
                U[row, INPUTS[k - n]] += sign * h[k]
    s1, out = machine_strides(p, S, U, TOL)
    D = (s1[: n + m, STATE] - s1[n + m :, STATE]).T / (2.0 * h)
    if np.any(out[:, mb.O_STATUS] != 0):
        return np.full((n, n), math.nan), np.full((n, m), math.nan)
    return D[:, :n], D[:, n:]


def continue_in_leg_mass(
    parameters_at: Callable[[float], np.ndarray],
    leg_masses: Sequence[float],
    state,
    inputs,
    halvings: int = HALVINGS,
    linearise: bool = True,
    *,
    screen: bool = False,
    jacobian=None,
    tol: float = RESIDUAL,
) -> MachineGait:
    """The machine's bound along ``leg_masses`` (increasing, per physical leg), each Newton
    started from the last orbit, a step whose Newton fails halved (at most ``halvings`` times
    in a row; every try is in the path); ``parameters_at(m)`` the parameter row at leg mass
    m; ``state`` and ``inputs`` the start (an apex state of the machine at the first mass);
    ``linearise`` False: no (A, B) (empty; the orbit and its stride only); ``tol``,
    ``screen`` and ``jacobian`` (the first Newton's) as :func:`periodic_gait`'s."""
    s, u = np.asarray(state, float), np.asarray(inputs, float)
    path: list[tuple[float, int, float]] = []
    strides, reached, status = 0, math.nan, "ok"
    p, solved = None, None
    todo, cut = list(leg_masses)[::-1], 0  # a stack: the next mass last
    while todo:
        m = todo.pop()
        q = parameters_at(m)
        solve = periodic_gait(q, s, u, tol=tol, screen=screen, jacobian=jacobian)
        res = solve.result
        strides += solve.strides
        last = res.history[-1] if res.history else math.nan  # nan: the start fell
        path.append((float(m), max(len(res.history) - 1, 0), last))
        if res.converged:
            s, u, p, reached, cut, solved = solve.state, solve.inputs, q, float(m), 0, solve
            jacobian = solve.jacobian
            continue
        if math.isfinite(reached) and cut < halvings:
            cut += 1
            todo += [m, 0.5 * (reached + m)]  # the midpoint first, then m again
            continue
        status = (
            f"the gait ends between {reached:g} and {m:g} of the robot per leg: {res.reason}"
            if math.isfinite(reached)
            else f"no gait at {m:g} per leg: {res.reason}"
        )
        break
    if p is None or solved is None:
        empty = np.zeros((0, 0))
        return MachineGait(
            status, math.nan, s, u, None, math.nan, empty, empty, tuple(path), strides
        )
    stride = solved.stride
    if stride is None:  # full Newton's: the stride from its fixed point
        stride = machine_stride(p, s, u, TOL)
        strides += 1
    residual = float(np.max(np.abs(stride.state[STATE] - s[STATE])))
    jacobian = solved.jacobian
    if not linearise:
        empty = np.zeros((0, 0))
        return MachineGait(
            status, reached, s, u, stride, residual, empty, empty, tuple(path), strides, jacobian
        )
    A, B = linearisation(p, s, u)
    strides += 2 * (STATE.size + INPUTS.size)
    if status == "ok" and not np.all(np.isfinite(A)):
        status = "the orbit's linearisation failed: a stride of its central differences fell"
    return MachineGait(
        status, reached, s, u, stride, residual, A, B, tuple(path), strides, jacobian
    )


CONTINUATION_STEP = 0.0125  # leg mass per step (a failed step halved): measured, legs of 8 %
# reached in 685 strides (3646 in steps of 0.005)


def leg_mass_path(
    target: float, start: float = 0.005, step: float = CONTINUATION_STEP
) -> tuple[float, ...]:
    """The continuation's leg masses from ``start`` up to ``target`` (per physical leg)."""
    if target <= start:
        return (float(target),)
    n = max(1, math.ceil((target - start) / step - 1e-9))
    return tuple(float(x) for x in np.linspace(start, target, n + 1))


def machine_start(p, law: TemplateLaw, swing: TemplateSwing):
    """(state, inputs): the machine's apex state after one stride of run.py's start from the
    template's law (the legs at rest at their touchdown angles), its torso put back at the
    law's apex: the legs, servos and mode flags are then those of an apex of a run."""
    s0 = start_state(law.apex, law.inputs, swing.theta_touchdown, swing.apex_to_touchdown)
    u = stride_inputs(law.inputs, law.torque_sign, swing.swing_time, swing.theta_touchdown)
    first = machine_stride(p, s0, u, TOL)
    s = first.state.copy() if first.status == 0 else s0
    s[TORSO] = law.apex
    s[AT_APEX_ZERO] = 0.0
    return s, u


def predicted(near: MachineGait, before: MachineGait, step: float) -> MachineGait:
    """A guess for a robot ``step`` times as far beyond ``near`` as ``near`` lies beyond
    ``before`` (two orbits of one line of robots, e.g. a grid's row): the unknowns (FREE and
    INPUTS) extrapolated linearly, the rest (the mode flags, the Jacobian) ``near``'s."""
    s, u = near.state.copy(), near.inputs.copy()
    s[FREE] += step * (near.state[FREE] - before.state[FREE])
    u[INPUTS] += step * (near.inputs[INPUTS] - before.inputs[INPUTS])
    return replace(near, state=s, inputs=u)


def machine_gait(
    desc: RobotDescription,
    fixed_point,
    *,
    start: float = 0.005,
    step: float = CONTINUATION_STEP,
    limits=None,
    linearise: bool = True,
    guess: MachineGait | None = None,
    screen: bool = False,
) -> MachineGait:
    """The machine's bound of ``desc`` (its leg mass the target) at the template gait
    ``fixed_point``'s apex targets, with the template's law and swing as the first guess:
    Newton at the target leg mass from there, and where that fails by continuation in leg mass
    from ``start`` (per physical leg, the leg's other ratios kept; the gait's ``path`` holds
    both tries). ``limits`` the hips' (description.HipLimits, SI) or None (unlimited);
    ``linearise`` False: the orbit without its (A, B). ``guess``: an orbit of a neighbouring
    robot (another shape's, found at the same leg mass; or a prediction from two) Newton
    starts from first, its torso put at this gait's targets, its Jacobian Newton-Picard's
    first; where that fails, the template's start as above. ``screen``: a ranking's orbit
    (newton_picard's screen: strides at COARSE_TOL, residual SCREEN_RESIDUAL; no full Newton,
    no continuation, no linearisation; from ``guess`` alone where one is given). (Measured
    at 3 % legs: ~31 strides from the template's start, 7-28 from a neighbouring shape's
    orbit, 4-7 screened from a row's prediction.)"""
    law = template_law(fixed_point, desc.losses)
    swing = template_swing(desc.shape, law.apex, law.inputs)
    target = desc.leg.mass / desc.mass
    tol = SCREEN_RESIDUAL if screen else RESIDUAL
    linearise = linearise and not screen

    def parameters_at(m: float) -> np.ndarray:
        leg = desc.leg.scaled(m / target) if target > 0 else desc.leg
        return parameters(replace(desc, leg=leg), fixed_point.stride_time, limits)

    def solve(path, s, u, jacobian=None) -> MachineGait:
        return continue_in_leg_mass(
            parameters_at,
            path,
            s,
            u,
            linearise=linearise,
            screen=screen,
            jacobian=jacobian,
            tol=tol,
        )

    def from_template(path) -> MachineGait:
        return solve(path, *machine_start(parameters_at(path[0]), law, swing))

    tries: list[MachineGait] = []
    if guess is not None and guess.ok:
        s = guess.state.copy()
        held = [0, 2, 3]  # the torso's targets this robot's (y, xdot, thetadot), its pitch the
        s[np.asarray(TORSO)[held]] = law.apex[held]  # guess's; the swing's timing this robot's
        u = stride_inputs(law.inputs, law.torque_sign, swing.swing_time, swing.theta_touchdown)
        u[INPUTS] = guess.inputs[INPUTS]
        tries.append(solve((target,), s, u, guess.jacobian))
    if not tries or (not tries[-1].ok and not screen):  # Newton from the template's start
        tries.append(from_template((target,)))
    path = leg_mass_path(target, start, step)
    if not tries[-1].ok and len(path) > 1 and not screen:
        tries.append(from_template(path))
    last = tries[-1]
    return replace(
        last,
        path=sum((g.path for g in tries), ()),
        strides=sum(g.strides for g in tries),
        screened=screen,
    )


TORSO_WEIGHTS = (100.0, 10.0, 100.0, 10.0)  # y, theta, xdot, thetadot (as control's LQR)
LEG_WEIGHT = 1.0  # the legs' and servos' entries
INPUT_WEIGHTS = (1.0, 1.0, 1.0)


def full_state_lqr(
    gait: MachineGait,
    torso_weights=TORSO_WEIGHTS,
    leg_weight=LEG_WEIGHT,
    input_weights=INPUT_WEIGHTS,
) -> FullStateLaw:
    """The discrete LQR of the whole map's (A, B) at the gait."""
    Q = np.diag([*torso_weights, *([leg_weight] * (STATE.size - 4))])
    K, _ = lqr_solution(gait.A, gait.B, Q, np.diag(input_weights))
    radius = float(np.max(np.abs(np.linalg.eigvals(gait.A - gait.B @ K))))
    sign = (float(gait.inputs[mb.I_SB]), float(gait.inputs[mb.I_SF]))
    return FullStateLaw(gait.state, gait.law_inputs, K, tuple(STATE), radius, sign)
