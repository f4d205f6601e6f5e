"""The machine's periodic bound: a fixed point of the compiled model's stride map on its whole
apex state (robot/orbit.py: the map, its solvers and linearisation), found from the template's
active gait (at the leg mass asked, else by continuation in leg mass).

The start and the continuation. From the template's active gait (its inputs, apex pitch and
swing timing, as verify runs the MuJoCo robot), one stride of the machine gives the legs' state
and the mode flags at an apex; Newton starts there at the leg mass asked (first from a
neighbouring robot's orbit where one is given, ``guess``, or one extrapolated along a line of
robots: :func:`extrapolated`). Where it fails, the same start at light legs begins a
continuation in leg mass, each leg mass from the last orbit, a failed step halved; the path
ends where Newton still fails: the gait's leg mass is then the last reached, with its status
saying so (``path`` holds every try). The design's screen (``screen``): Newton-Picard alone to
a ranking's precision.

The law. :func:`full_state_lqr`: the discrete LQR of the whole map's linearisation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..control._law import lqr_solution
from . import _layout as lay
from .description import RobotDescription
from .dynamics import MachineStride, machine_stride, parameters, start_state, stride_inputs
from .full_state import FullStateLaw
from .orbit import (
    AT_APEX_ZERO,
    COARSE_TOL,
    FREE,
    HALVINGS,
    INPUTS,
    RESIDUAL,
    SCREEN_RESIDUAL,
    STATE,
    TOL,
    TORSO,
    linearisation,
    periodic_gait,
)
from .template import TemplateLaw, TemplateSwing, template_law, template_swing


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

    def start_record(self) -> dict:
        """The orbit as a start for another solve of the same robot (design.json's
        ``machine_orbit_start``, verify's Newton: :func:`orbit_from_record`): its leg mass, apex
        state, input row and Newton-Picard's last Jacobian (None without one)."""
        return {
            "leg_mass": self.leg_mass,
            "state": self.state.tolist(),
            "inputs": self.inputs.tolist(),
            "jacobian": None if self.jacobian is None else self.jacobian.tolist(),
        }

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


ORBIT_KEY = "machine_orbit_start"  # design.json: the design's orbit (start_record), verify's start


def orbit_from_record(record) -> MachineGait | None:
    """A start for :func:`machine_gait` (its ``guess``) from ``record``
    (:meth:`MachineGait.start_record`), or None where it does not fit this model's layout (a
    design.json written by another version): the solve then starts from the template."""
    if not isinstance(record, dict):
        return None
    try:
        state = np.asarray(record["state"], float)
        inputs = np.asarray(record["inputs"], float)
        jacobian = record.get("jacobian")
        jacobian = None if jacobian is None else np.asarray(jacobian, float)
        leg_mass = math.nan if record.get("leg_mass") is None else float(record["leg_mass"])
    except (KeyError, TypeError, ValueError):
        return None
    fits = state.shape == (lay.N_S,) and inputs.shape == (lay.N_I,)
    if jacobian is not None and jacobian.shape != (1 + INPUTS.size, lay.N_S):
        jacobian = None
    if not fits or not (np.all(np.isfinite(state)) and np.all(np.isfinite(inputs))):
        return None
    empty = np.zeros((0, 0))
    return MachineGait("ok", leg_mass, state, inputs, None, math.nan, empty, empty, (), 0, jacobian)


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
    law's apex: the legs, servos and mode flags are then those of an apex of a run (a start:
    its stride at COARSE_TOL, under half a stride's cost at 1e-10 (1.7 against 3.8 ms at 3 %
    legs); measured over 25 robots from the template, no more strides in Newton's solve, and
    at FAR_TOL more)."""
    s0 = start_state(law.apex, law.inputs, swing.theta_touchdown, swing.apex_to_touchdown)
    u = stride_inputs(law.inputs, law.torque_sign, swing.swing_time, swing.theta_touchdown)
    first = machine_stride(p, s0, u, COARSE_TOL)
    s = first.state.copy() if first.status == 0 else s0
    s[TORSO] = law.apex
    s[AT_APEX_ZERO] = 0.0
    return s, u


def extrapolated(line: Sequence[tuple[float, MachineGait]], at: float) -> MachineGait:
    """A guess for the robot at ``at`` on a line of robots (e.g. a grid's row) from orbits
    ``line`` [(position, orbit)] of it: the unknowns (FREE and INPUTS) by the polynomial through
    them (linear through two, quadratic through three), the rest (the mode flags, the Jacobian)
    the last orbit's."""
    xs = [float(x) for x, _ in line]
    near = line[-1][1]
    s, u = np.zeros_like(near.state[FREE]), np.zeros_like(near.inputs[INPUTS])
    for i, (xi, orbit) in enumerate(line):
        w = math.prod((at - xj) / (xi - xj) for j, xj in enumerate(xs) if j != i)
        s += w * orbit.state[FREE]
        u += w * orbit.inputs[INPUTS]
    state, inputs = near.state.copy(), near.inputs.copy()
    state[FREE], inputs[INPUTS] = s, u
    return replace(near, state=state, inputs=inputs)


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
    at 3 % legs: ~28-33 strides from the template's start, 7-28 from a neighbouring shape's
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
    sign = (float(gait.inputs[lay.I_SB]), float(gait.inputs[lay.I_SF]))
    return FullStateLaw(gait.state, gait.law_inputs, K, tuple(STATE), radius, sign)
