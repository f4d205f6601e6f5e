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
Newton's Jacobian is by forward differences over one batch of strides (dynamics.
machine_strides), kept with Broyden's update while each step cuts the residual to 0.7 of its
last (numerics.newton's ``broyden``); the map is smooth between the events of one event
sequence, and the stride's own tolerance TOL sets the residual's floor (~1e-9 at 1e-10).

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
from dataclasses import dataclass, replace

import numpy as np

from ..control._law import lqr_solution
from ..numerics import newton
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
        return {"torque_rms": self.torque_rms * torque, "torque_peak": self.torque_peak * torque,
                "speed_peak": self.speed_peak * rate, "speed_rms": self.speed_rms * rate,
                "power": self.power * torque * rate,
                "torque_rms_all": self.torque_rms_all * torque}  # fmt: skip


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


def _with(s, u, z):
    """The state and input rows with the unknowns z = (s[FREE], u[INPUTS]) put in."""
    s, u = s.copy(), u.copy()
    s[FREE] = z[: FREE.size]
    u[INPUTS] = z[FREE.size :]
    return s, u


def _residuals(p, s, u, Z):
    """s'[STATE] - s[STATE] for each row of unknowns Z (a batch), NaN where a stride failed;
    and the first failed stride's status (0: none failed)."""
    S, U = np.empty((len(Z), mb.N_S)), np.empty((len(Z), mb.N_I))
    for j, z in enumerate(Z):
        S[j], U[j] = _with(s, u, z)
    s1, out = machine_strides(p, S, U, TOL)
    R = s1[:, STATE] - S[:, STATE]
    status = out[:, mb.O_STATUS].astype(int)
    R[status != 0] = math.nan
    return R, int(status[status != 0][0]) if np.any(status != 0) else 0


def _failed(status: int) -> str:
    return f"a stride of the Newton iteration failed: {STATUS_REASONS.get(status, status)}"


def periodic_gait(p, state, inputs, *, tol: float = RESIDUAL, max_iterations: int = MAX_ITERATIONS):
    """Newton on the whole apex state from ``state`` and ``inputs`` (rows N_S, N_I; the torso's
    y, xdot, thetadot in ``state`` are the targets, its x and ydot 0). Returns (NewtonResult, its
    state and input rows, strides run)."""
    s, u = np.asarray(state, float).copy(), np.asarray(inputs, float).copy()
    s[AT_APEX_ZERO] = 0.0
    z0 = np.concatenate([s[FREE], u[INPUTS]])
    n = z0.size
    count = [0]

    def evaluate(z):
        count[0] += 1
        R, status = _residuals(p, s, u, z[None])
        return _failed(status) if status else (R[0], None)

    def jacobian(z, r):
        h = FD_STEP * np.maximum(1.0, np.abs(z))
        R, status = _residuals(p, s, u, z + np.diag(h))
        count[0] += n
        bad = np.flatnonzero(~np.all(np.isfinite(R), axis=1))
        if bad.size:  # a step that crosses an event's edge: the backward difference there
            h[bad] = -h[bad]
            R[bad], status = _residuals(p, s, u, z + np.diag(h)[bad])
            count[0] += bad.size
        if status:
            return _failed(status)
        return ((R - r) / h[:, None]).T

    res = newton(
        evaluate,
        z0,
        tol=tol,
        max_iterations=max_iterations,
        jacobian=jacobian,
        broyden=BROYDEN_RATE,
    )
    s1, u1 = _with(s, u, res.x)
    return res, s1, u1, count[0]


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
) -> MachineGait:
    """The machine's bound along ``leg_masses`` (increasing, per physical leg), each Newton
    started from the last orbit, a step whose Newton fails halved (at most ``halvings`` times
    in a row; every try is in the path); ``parameters_at(m)`` the parameter row at leg mass
    m; ``state`` and ``inputs`` the start (an apex state of the machine at the first mass);
    ``linearise`` False: no (A, B) (empty; the orbit and its stride only)."""
    s, u = np.asarray(state, float), np.asarray(inputs, float)
    path: list[tuple[float, int, float]] = []
    strides, reached, status = 0, math.nan, "ok"
    p = None
    todo, cut = list(leg_masses)[::-1], 0  # a stack: the next mass last
    while todo:
        m = todo.pop()
        q = parameters_at(m)
        res, s1, u1, k = periodic_gait(q, s, u)
        strides += k
        last = res.history[-1] if res.history else math.nan  # nan: the start fell
        path.append((float(m), max(len(res.history) - 1, 0), last))
        if res.converged:
            s, u, p, reached, cut = s1, u1, q, float(m), 0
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
    if p is None:
        empty = np.zeros((0, 0))
        return MachineGait(
            status, math.nan, s, u, None, math.nan, empty, empty, tuple(path), strides
        )
    stride = machine_stride(p, s, u, TOL)
    residual = float(np.max(np.abs(stride.state[STATE] - s[STATE])))
    strides += 1
    if not linearise:
        empty = np.zeros((0, 0))
        return MachineGait(status, reached, s, u, stride, residual, empty, empty, tuple(path),
                           strides)  # fmt: skip
    A, B = linearisation(p, s, u)
    strides += 2 * (STATE.size + INPUTS.size)
    if status == "ok" and not np.all(np.isfinite(A)):
        status = "the orbit's linearisation failed: a stride of its central differences fell"
    return MachineGait(status, reached, s, u, stride, residual, A, B, tuple(path), strides)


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


def machine_gait(
    desc: RobotDescription,
    fixed_point,
    *,
    start: float = 0.005,
    step: float = CONTINUATION_STEP,
    limits=None,
    linearise: bool = True,
    guess: MachineGait | None = None,
) -> MachineGait:
    """The machine's bound of ``desc`` (its leg mass the target) at the template gait
    ``fixed_point``'s apex targets, with the template's law and swing as the first guess:
    Newton at the target leg mass from there, and where that fails by continuation in leg mass
    from ``start`` (per physical leg, the leg's other ratios kept; the gait's ``path`` holds
    both tries). ``limits`` the hips' (description.HipLimits, SI) or None (unlimited);
    ``linearise`` False: the orbit without its (A, B). ``guess``: an orbit of a neighbouring
    robot (another shape's, found at the same leg mass) Newton starts from first, its torso
    put at this gait's targets; where that fails, the template's start as above.
    (Measured at 3 % legs: ~140 strides directly, ~60 from a neighbouring shape's orbit.)"""
    law = template_law(fixed_point, desc.losses)
    swing = template_swing(desc.shape, law.apex, law.inputs)
    target = desc.leg.mass / desc.mass

    def parameters_at(m: float) -> np.ndarray:
        leg = desc.leg.scaled(m / target) if target > 0 else desc.leg
        return parameters(replace(desc, leg=leg), fixed_point.stride_time, limits)

    def from_template(path) -> MachineGait:
        s, u = machine_start(parameters_at(path[0]), law, swing)
        return continue_in_leg_mass(parameters_at, path, s, u, linearise=linearise)

    tries: list[MachineGait] = []
    if guess is not None and guess.ok:
        s = guess.state.copy()
        held = [0, 2, 3]  # the torso's targets this robot's (y, xdot, thetadot), its pitch the
        s[np.asarray(TORSO)[held]] = law.apex[held]  # guess's; the swing's timing this robot's
        u = stride_inputs(law.inputs, law.torque_sign, swing.swing_time, swing.theta_touchdown)
        u[INPUTS] = guess.inputs[INPUTS]
        tries.append(continue_in_leg_mass(parameters_at, (target,), s, u, linearise=linearise))
    if not tries or not tries[-1].ok:  # Newton at the target from the template's start
        tries.append(from_template((target,)))
    path = leg_mass_path(target, start, step)
    if not tries[-1].ok and len(path) > 1:
        tries.append(from_template(path))
    last = tries[-1]
    return replace(last, path=sum((g.path for g in tries), ()),
                   strides=sum(g.strides for g in tries))  # fmt: skip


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
