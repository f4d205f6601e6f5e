"""The planar multibody robot of robot.xml, compiled: its equations of motion and its stride map.

The same physics as robot.xml (machine/mjcf.py): a torso (x, y, pitch theta) with, per VIRTUAL
leg, a hip hinge (angle phi relative to the torso, the rotors' armature on it) carrying the
upper leg (mass, centre of mass on the leg, own inertia) and a foot on a slide joint along the
leg (length l = l0 + s, s <= 0; a spring 2k with rest at s = 0 and a damper b), the foot an
unsprung sphere whose lowest point is the toe. qpos = (x, y, theta, phi_b, s_b, phi_f, s_f).

Its equations are Lagrange's, written as M(q) qdd + c(q, qd) = Q + J^T lambda with M and c
assembled from each body's centre-of-mass Jacobian (_multibody.mass_bias; the same as MuJoCo's
mj_fullM and qfrc_bias, tests/robot/test_dynamics.py). The constraints:

* the slide limit s <= 0, rigid (MuJoCo's limit is soft with a time constant of 2 dt): while
  the foot rests on it (flight) its force holds s = 0; it releases when that force would pull;
  a foot reaching it again (after liftoff) stops there in a plastic impact;
* the toe on the ground (ground.py): the normal force is the spring-damper k_g, b_g with
  MuJoCo's added mass, lambda_n = k_g u + b_g u' - m_add J_n qdd (u the penetration of the
  sphere, J_n qdd MuJoCo's row acceleration); m_add = d / ((1 - d) Ahat), Ahat the foot's
  body_invweight0 (computed here from M at qpos0, as MuJoCo does); on a rigid ground the toe
  is held at the surface instead. Friction is Coulomb's with the description's coefficient
  (friction, 2) at the toe's tip (the point of the foot rho below its centre on the leg, as
  robot.xml's toe pin, machine/toe.py): the tip slides against mu f_n until its horizontal
  velocity is zero, then sticks (a hard row) until |f_t| reaches mu f_n. A touchdown on the
  soft ground is then not impulsive (the toe slides to rest); with an infinite coefficient
  (p[P_FRIC] = inf) or a rigid ground the toe is stopped impulsively. An impact (a foot on its
  limit, a toe stopped) is plastic and unilateral (_impact.impulse: the slide limits and the
  ground's normal rows by enumeration; a slipping toe has no stop in it), and its velocity
  change enters the swing servo's low-passed acceleration (Delta v / the filter's time, as
  run.py's filter on MuJoCo's qacc sees an impact). The largest |f_t| / f_n of a stride is reported
  (``friction``). MuJoCo's runner does the same (tests/robot/test_agreement.py).
* liftoff where the ground force reaches zero; a penetrating toe off the ground is back on it
  where MuJoCo's row would push again. On a rigid ground a toe's height on it is the solver's
  drift: the runner's liftoff is at the force's zero (the leg within P_EXT), the toe counts as
  above it from RIGID_CLEAR, and a toe that at touchdown would pull (the leg's inertia against
  a spring at rest) but, released, sink is held until its force turns (there is no recontact
  law to catch it).

The hips: in stance (run.py's stance: from touchdown until the toe is above the ground with the
leg within P_EXT of its rest length, after it was compressed by P_CMP) the stance torque
sign_i tau; in flight the swing servo of run.py/servo.py in continuous time (SwingServo: the
minimum-jerk reference re-aimed at the ballistic touchdown, its progress s with ds/dt =
(1 - s) / (t_td - t), feedforward on the torso's acceleration low-passed with run.py's
ACCELERATION_FILTER time constant, PD), both clipped by HipLimits.clip; the swinging leg's toe
cannot touch the ground until it is within CLEARANCE_ANGLE of its touchdown angle with the toe
above the ground (run.py's pair_margin). An apex is where the torso's vertical velocity falls
through zero in flight after both legs had a stance.

The template's swing (``parameters(placed_swing=True)``, the massless-leg limit's): at liftoff
the leg is placed at its touchdown angle (a jump of the leg alone) and its hip holds the absolute
angle (a constraint row, in the impacts too) until touchdown. With a rigid ground, infinite
friction, no leg damping, a point toe, no armature, the stance torque off and legs of mass m -> 0
the stride is the template's to first order in m (tests/robot/test_massless.py).

Units: the parameter array and the states are dimensionless (m, l0, sqrt(l0/g)).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..pending import await_compiles
from . import _layout as lay
from . import _multibody as mb
from . import _stride
from .description import RobotDescription
from .machine import (
    ACCELERATION_FILTER,
    CLEARANCE_ANGLE,
    COMPRESSED,
    EXTENDED,
    IMPEDANCE,
    LEAST_INERTIA,
    SWING_BANDWIDTH,
)

TOL = 1e-10


def _foot_invweight(p: np.ndarray) -> float:
    """MuJoCo's body_invweight0 of a foot (dimensionless): the mean of the diagonal of
    J M^-1 J^T of its centre of mass at qpos0 (the y row of this planar model is zero)."""
    y = np.zeros(lay.NY)
    M, bias = np.empty((7, 7)), np.empty(7)
    Jx, Jz, vp = np.empty((2, 7)), np.empty((2, 7)), np.empty((2, 2))
    mb.mass_bias(p, y, M, bias, Jx, Jz, vp)
    Minv = np.linalg.inv(M)
    return float((Jx[0] @ Minv @ Jx[0] + Jz[0] @ Minv @ Jz[0]) / 3.0)


def parameters(
    desc: RobotDescription,
    stride_time: float = 3.0,
    limits=None,
    hip_torque_on: bool = True,
    placed_swing: bool = False,
) -> np.ndarray:
    """The flat dimensionless parameter array of ``desc`` (its robot.xml, mjcf.mjcf_spec);
    ``stride_time`` (dimensionless) sets the swing servo's bandwidth as run.py's; ``limits``
    a description.HipLimits (per virtual leg, SI) or None (unlimited); ``placed_swing`` the
    template's swing instead of the servo (module docstring)."""
    m, l0, g = desc.mass, desc.leg_length, desc.gravity
    ts = math.sqrt(l0 / g)
    leg = desc.virtual_leg()
    floor = LEAST_INERTIA * leg.mass * l0 * l0
    mi = m * l0 * l0
    p = np.zeros(lay.N_P)
    p[lay.P_MT], p[lay.P_JT] = desc.torso_mass / m, desc.torso_inertia / mi
    p[lay.P_D], p[lay.P_L0], p[lay.P_G] = desc.half_hip_separation / l0, 1.0, 1.0
    upper_i = max(leg.upper_inertia, floor)
    foot_i = max(leg.foot_own_inertia, floor)
    p[lay.P_MU], p[lay.P_CU], p[lay.P_IU] = leg.upper_mass / m, leg.upper_com / l0, upper_i / mi
    p[lay.P_MF], p[lay.P_RHO], p[lay.P_IF] = leg.foot_mass / m, leg.foot_radius / l0, foot_i / mi
    p[lay.P_IA] = 2.0 * desc.drive.armature / mi
    p[lay.P_K] = desc.virtual_leg_stiffness * l0 / (m * g)
    p[lay.P_B] = desc.virtual_leg_damping * ts / m
    k_g, b_g = desc.virtual_ground
    if math.isinf(k_g):
        p[lay.P_RIGID] = 1.0
    else:
        p[lay.P_KG], p[lay.P_BG] = k_g * l0 / (m * g), b_g * ts / m
        p[lay.P_MADD] = IMPEDANCE / ((1.0 - IMPEDANCE) * _foot_invweight(p))
    # the swing servo's leg (model.leg_parts: thigh and foot about the hip, foot at l0)
    lc = (l0 - leg.foot_radius) / l0
    p[lay.P_SVI] = (
        p[lay.P_MU] * p[lay.P_CU] ** 2 + p[lay.P_IU] + p[lay.P_MF] * lc * lc + p[lay.P_IF]
    )
    p[lay.P_SVA] = p[lay.P_IA]
    p[lay.P_SVM] = p[lay.P_MU] * p[lay.P_CU] + p[lay.P_MF] * lc
    p[lay.P_WSW] = SWING_BANDWIDTH / stride_time
    if limits is None:
        p[lay.P_STALL], p[lay.P_W0], p[lay.P_PEAK] = math.inf, math.inf, math.inf
    else:
        scale = m * g * l0
        p[lay.P_STALL] = limits.stall_torque / scale
        p[lay.P_W0] = limits.no_load_speed * ts
        p[lay.P_PEAK] = limits.peak_torque / scale
    p[lay.P_EXT], p[lay.P_CMP], p[lay.P_CLR] = EXTENDED, COMPRESSED, CLEARANCE_ANGLE
    p[lay.P_TF] = ACCELERATION_FILTER / ts
    p[lay.P_HIPON] = 1.0 if hip_torque_on else 0.0
    p[lay.P_FRIC] = desc.friction
    p[lay.P_PLACE] = 1.0 if placed_swing else 0.0
    return p


def with_ground(p: np.ndarray, stiffness=None, damping=None, added_mass=None, rigid=None):
    """A copy of ``p`` with other ground values (dimensionless)."""
    q = p.copy()
    for idx, v in (
        (lay.P_KG, stiffness),
        (lay.P_BG, damping),
        (lay.P_MADD, added_mass),
        (lay.P_RIGID, rigid),
    ):
        if v is not None:
            q[idx] = float(v)
    return q


def mass_matrix(p, q, qd=None):
    """(M, bias) at q, qd (dimensionless); bias = MuJoCo's qfrc_bias (Coriolis + gravity)."""
    y = np.zeros(lay.NY)
    y[:7] = q
    if qd is not None:
        y[7:14] = qd
    M, bias = np.empty((7, 7)), np.empty(7)
    Jx, Jz, vp = np.empty((2, 7)), np.empty((2, 7)), np.empty((2, 2))
    mb.mass_bias(np.asarray(p, float), y, M, bias, Jx, Jz, vp)
    return M, bias


def start_state(apex, inputs, theta_touchdown, apex_to_touchdown) -> np.ndarray:
    """run.py's start from an apex (resume None, swing "profile"): the legs at rest on the body
    at the touchdown hip angles gamma_td - theta_td, at rest length, their servos starting;
    ``theta_touchdown`` (rad) and ``apex_to_touchdown`` (dimensionless) per leg (Timing)."""
    s = np.zeros(lay.N_S)
    y, th, xd, thd = (float(a) for a in apex)
    s[1], s[2], s[7], s[9] = y, th, xd, thd
    for i in range(2):
        phi = float(inputs[i]) - float(theta_touchdown[i])
        s[3 + 2 * i] = phi
        s[lay.S_PHILO + i] = phi
        s[lay.S_TNOM + i] = float(apex_to_touchdown[i])
        s[lay.S_MODE + lay.M_LOCK + i] = 1
        s[lay.S_MODE + lay.M_ARMED + i] = 1
        s[lay.S_MODE + lay.M_BALL + i] = 1
    s[lay.Y_AF + 1] = -1.0
    return s


STATUS_REASONS = {
    lay.ST_OK: "ok",
    lay.ST_FELL: (
        "the machine fell (torso below 0.4 l0, |pitch| over 1 rad, or a hip at the ground)"
    ),
    lay.ST_TIMEOUT: "no apex within the stride's time budget",
    lay.ST_STEP: "the integrator's step fell below 1e-14",
    lay.ST_STEPS: "more than 200000 integration steps",
    lay.ST_SINGULAR: "a singular constraint matrix (the contacts' and limits' rows dependent)",
    lay.ST_RAISED: "the stride's arithmetic failed (a division by zero in the compiled model)",
}


def stride_inputs(inputs, torque_sign, swing_time, theta_touchdown, max_time=30.0):
    """The stride's input row: (gamma_b, gamma_f, tau) (tau in m g l0, the virtual leg pair's),
    the stance torque's sign per leg, Timing's swing time (dimensionless) and pitch at
    touchdown per leg."""
    u = np.zeros(lay.N_I)
    u[lay.I_UB], u[lay.I_UF], u[lay.I_UT] = (float(a) for a in inputs)
    u[lay.I_SB], u[lay.I_SF] = (float(a) for a in torque_sign)
    u[lay.I_TSWB], u[lay.I_TSWF] = (float(a) for a in swing_time)
    u[lay.I_THB], u[lay.I_THF] = (float(a) for a in theta_touchdown)
    u[lay.I_TMAX] = max_time
    return u


@dataclass(frozen=True)
class MachineStride:
    """One stride of the machine model (dimensionless; per VIRTUAL leg unless said)."""

    status: int
    state: np.ndarray  # the next apex's machine state (N_S)
    time: float
    touchdown: np.ndarray  # (back, front) times
    liftoff: np.ndarray  # run.py's liftoff (the stance torque's end)
    hip_work: np.ndarray
    torque_rms: np.ndarray
    torque_peak: np.ndarray
    speed_peak: np.ndarray
    speed_rms: np.ndarray  # the hip angle's rate (relative to the torso)
    leg_damping_loss: float
    ground_work: np.ndarray  # the robot's work on the ground (its loss with the added mass)
    impact_loss_toe: float
    impact_loss_limit: float
    energy: tuple  # mechanical energy (start, end)
    friction: np.ndarray  # the largest |f_t| / f_n in stance
    steps: int
    events: int
    rejected: int = 0  # rejected steps
    evaluations: int = 0  # right-hand sides evaluated: the stride's cost, host-independent

    @classmethod
    def from_rows(cls, s1, o) -> MachineStride:
        """The stride of a next state row ``s1`` (N_S) and a raw output row ``o`` (N_O), as
        machine_strides gives them."""
        T = o[lay.O_TIME]
        I = o[lay.O_INT : lay.O_INT + lay.N_INT]
        return cls(
            status=int(o[lay.O_STATUS]),
            state=s1.copy(),
            time=float(T),
            touchdown=o[lay.O_TD : lay.O_TD + 2].copy(),
            liftoff=o[lay.O_LO : lay.O_LO + 2].copy(),
            hip_work=I[0:2].copy(),
            torque_rms=np.sqrt(I[2:4] / T) if T > 0 else np.full(2, np.nan),
            torque_peak=o[lay.O_PEAK_TAU : lay.O_PEAK_TAU + 2].copy(),
            speed_peak=o[lay.O_PEAK_W : lay.O_PEAK_W + 2].copy(),
            speed_rms=np.sqrt(I[7:9] / T) if T > 0 else np.full(2, np.nan),
            leg_damping_loss=float(I[4]),
            ground_work=I[5:7].copy(),
            impact_loss_toe=float(o[lay.O_LOSS_TD]),
            impact_loss_limit=float(o[lay.O_LOSS_LOCK]),
            energy=(float(o[lay.O_E0]), float(o[lay.O_E1])),
            friction=o[lay.O_FRIC : lay.O_FRIC + 2].copy(),
            steps=int(o[lay.O_STEPS]),
            events=int(o[lay.O_EVENTS]),
            rejected=int(o[lay.O_REJECTED]),
            evaluations=int(o[lay.O_EVALUATIONS]),
        )

    @property
    def apex(self) -> np.ndarray:
        """(y, theta, xdot, thetadot) of the torso at the next apex."""
        s = self.state
        return np.array([s[1], s[2], s[7], s[9]])

    @property
    def balance(self) -> float:
        """Energy balance residual: E1 - E0 - (hip work - losses)."""
        return float(
            self.energy[1]
            - self.energy[0]
            - (
                self.hip_work.sum()
                - self.leg_damping_loss
                - self.ground_work.sum()
                - self.impact_loss_toe
                - self.impact_loss_limit
            )
        )


def machine_stride(p, state, inputs, tol: float = TOL, record: int = 0):
    """One stride from the machine state ``state`` under the input row ``inputs``; with
    ``record`` > 0 also the accepted steps (t, y) (at most ``record``)."""
    await_compiles("machine")  # a warm-up child compiling them
    s1, out = np.empty(lay.N_S), np.empty(lay.N_O)
    rt, ry = np.empty(record), np.empty((record, lay.NY))
    elog = np.empty((200 if record else 0, 2))
    try:
        n = _stride.stride(
            np.asarray(p, float),
            np.asarray(state, float),
            np.asarray(inputs, float),
            float(tol),
            s1,
            out,
            rt,
            ry,
            elog,
        )
    except ZeroDivisionError:  # as _stride.strides: a status
        n, s1[:] = 0, math.nan
        out[:] = 0.0
        out[lay.O_STATUS] = lay.ST_RAISED
    res = MachineStride.from_rows(s1, out)
    return (res, rt[:n], ry[:n], elog[: res.events]) if record else res


def machine_strides(p, states, inputs, tol: float = TOL):
    """A batch of strides (rows of ``states`` and ``inputs``; ``p`` one row or one per
    stride): the next states (n, N_S) and the raw output rows (n, N_O)."""
    states = np.atleast_2d(np.asarray(states, float))
    inputs = np.atleast_2d(np.asarray(inputs, float))
    p = np.atleast_2d(np.asarray(p, float))
    n = max(states.shape[0], inputs.shape[0])
    states = np.broadcast_to(states, (n, lay.N_S)).copy()
    inputs = np.broadcast_to(inputs, (n, lay.N_I)).copy()
    s1, out = np.empty((n, lay.N_S)), np.empty((n, lay.N_O))
    await_compiles("machine")
    _stride.strides(p, states, inputs, float(tol), s1, out)
    return s1, out


__all__ = [
    "MachineStride",
    "machine_stride",
    "machine_strides",
    "mass_matrix",
    "parameters",
    "start_state",
    "stride_inputs",
    "compile_machine_model",
    "warm_machine_model",
    "with_ground",
]


def compile_machine_model() -> None:
    """One stride (single and batch) of a made-up robot (:func:`made_up_stride`): compiles
    (or loads) the machine model's kernels; the numbers are thrown away."""
    p, s, u = made_up_stride()
    machine_stride(p, s, u, 1e-4)
    machine_strides(p, s, u, 1e-4)


def made_up_stride() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(parameters, start state, inputs) of a made-up robot's stride, the default-like shape
    at 10 kg (not a gait): what a warm-up runs."""
    from ..energetics import Losses
    from ..model import Shape
    from .description import DriveRatings, LegModel

    mass, l0 = 10.0, 0.36
    robot = Shape(25.0, 0.25, 1.0).robot(mass, l0)
    desc = RobotDescription(
        mass=mass,
        inertia=robot.inertia,
        half_hip_separation=robot.half_hip_separation,
        leg_length=l0,
        leg_stiffness=robot.leg_stiffness,
        leg=LegModel.of_robot(mass, l0),
        drive=DriveRatings(reduction=60.0, rotor_inertia=1e-6),
        losses=Losses(0.1, 0.0, 100.0, 0.01),
        gravity=9.81,
    )
    p = parameters(desc, 2.0)
    s = start_state((1.2, 0.0, 1.5, 0.0), (0.35, 0.35, 0.0), (0.0, 0.0), (0.3, 1.2))
    u = stride_inputs((0.35, 0.35, 0.0), (1.0, -1.0), (1.0, 1.0), (0.0, 0.0), max_time=3.0)
    return p, s, u


def warm_machine_model() -> Callable[[], int | None]:
    """Start compiling the machine model's kernels in a forked process (quadbound.jit); returns
    its ``join()``, also registered in pending.PENDING["machine"] (awaited by this process's first
    machine stride; the design and verify fork it at their start: the compile then runs beside
    the template's). Nothing is started where the cache holds them."""
    from ..jit import cached, fork
    from ..pending import PENDING

    if cached(_stride.strides):
        return lambda: None
    join = fork(compile_machine_model)
    PENDING["machine"].append(join)
    return join
