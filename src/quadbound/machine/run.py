"""Strides of the MJCF robot in MuJoCo, apex to apex.

State and conventions (mjcf.py): qpos = (x, y, theta, phi_b, s_b, phi_f, s_f), leg angle
gamma_i = phi_i + theta (absolute, from the downward vertical), leg length l_i = l0 + s_i; the
apex state (y, theta, xdot, thetadot) is dimensionless as in the template (the torso's frame,
the hips' midpoint, is the template's body).

Timing. MuJoCo's Euler / implicitfast integrators are semi-implicit: v_{n+1} = v_n + a_n dt,
q_{n+1} = q_n + v_{n+1} dt, so with q_n exact the stored velocity is the one at t_n - dt/2. A
run therefore starts from the apex with the vertical velocity of half a step earlier (+g dt/2),
and an apex is read as vz(t) = qvel_z - g dt/2 and extrapolated back along the ballistic flight
(y_apex = y + vz^2 / (2 g), theta_apex = theta + thetadot vz / g). Uncorrected, this half-step
lag is a touchdown dt/2 early, an error of order g dt / sqrt(g l0) in the apex.

Two ways to run a stride:

* :func:`passive_stride`, the template's own limit ("massless" legs): in flight the legs are set
  kinematically to their touchdown angles (phi = gamma_td - theta, no spring motion); at
  touchdown the toe is pinned where it crossed the ground (interpolated within the step) and the
  leg joints are given the state the massless leg has there (toe at rest), the torso untouched;
  at liftoff (the leg back at l0) the leg is set back to flight. The residual errors are then the
  legs' small inertia in stance, the contact's penetration and the integrator.
* :func:`run`, the physical robot: no resets; the legs have their mass, the hips their motors. In
  flight the swing servo (SwingServo, ``swing="profile"``, the default) swings each leg from its
  liftoff hip angle to the commanded touchdown's on the design's minimum-jerk profile over the
  predicted swing time: the touchdown time and the body's pitch then are the nominal swing's
  (Timing) until the flight to that touchdown is ballistic (after the other leg's liftoff), then
  the ballistic prediction, re-aimed every step; ``swing="hold"`` is the earlier stiff servo
  holding the leg's absolute touchdown angle through the flight. Both are clipped by the
  motor's torque-speed line and the gearhead's limits. In stance the hip applies the
  controller's torque (signed as the nominal gait's sweep of each leg); at each apex the
  stride-level law updates the inputs. A run can resume from a snapshot taken at an apex
  (``Run.snapshot``: MuJoCo's state, the contacts' and servos' states), the torso's apex
  overwritten: the MuJoCo stride map of calibrate.py.
  Toe clearance: the template's massless leg is at its touchdown angle the instant it lifts
  off, a swinging prismatic leg sweeps its toe through the ground (the hip is below l0 then).
  A real leg folds (a knee) or retracts; here the swinging toe's contact is off from liftoff
  until the leg is within CLEARANCE_ANGLE of its touchdown angle with the toe above ground.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from types import SimpleNamespace
from typing import Protocol

import numpy as np

from ..energetics._profile import _minimum_jerk

X, Z, TH, HB, LB, HF, LF = range(7)
HIPS, LEGS = (HB, HF), (LB, LF)


class StrideLaw(Protocol):
    """What ``quadbound.control.stride_controller`` provides (see verify.py)."""

    nominal_inputs: np.ndarray  # (gamma_back, gamma_front, virtual-leg hip torque m g l0)
    nominal_apex: np.ndarray  # (y, theta, xdot, thetadot)
    spectral_radius: float

    def inputs(self, apex) -> np.ndarray: ...


@dataclass
class OpenLoop:
    """The open-loop stand-in: the nominal inputs at every apex."""

    nominal_inputs: np.ndarray
    nominal_apex: np.ndarray
    spectral_radius: float = math.nan
    torque_sign: tuple | None = None  # the stance torque's sign per leg, (back, front)
    source: str = ""

    def inputs(self, apex) -> np.ndarray:
        return np.asarray(self.nominal_inputs, dtype=float).copy()


class Machine:
    """A compiled MJCF robot (mjcf.py's layout) with its scales."""

    def __init__(self, model, gravity: float | None = None):
        import mujoco

        self.mujoco = mujoco
        self.m = model
        self.d = mujoco.MjData(model)
        self.g = -float(model.opt.gravity[2]) if gravity is None else gravity
        self.dt = float(model.opt.timestep)
        self.rho = float(model.geom_size[model.geom("toe_b").id][0])
        foot = model.body("foot_b").id
        self.l_center = -float(model.body_pos[foot][2])  # hip to toe centre at rest
        self.l0 = self.l_center + self.rho
        self.hx = (float(model.body_pos[model.body("thigh_b").id][0]),
                   float(model.body_pos[model.body("thigh_f").id][0]))  # fmt: skip
        self.ts = math.sqrt(self.l0 / self.g)
        self.vs = math.sqrt(self.g * self.l0)
        self.mass = float(sum(model.body_mass))
        self.gear = np.array(model.actuator_gear[:, 0], dtype=float)

    @classmethod
    def from_xml(cls, path) -> Machine:
        import mujoco

        return cls(mujoco.MjModel.from_xml_path(str(path)))

    # -- state ------------------------------------------------------------------------------
    def set_apex(self, apex, gammas, hip_angles=None) -> None:
        """Reset to an apex (dimensionless) with the legs at rest length at the absolute angles
        ``gammas`` (turning with the body: phidot = -thetadot), or at rest on the body at the
        hip angles ``hip_angles`` when given."""
        mj, d = self.mujoco, self.d
        mj.mj_resetData(self.m, d)
        y, th, xd, thd = (float(a) for a in apex)
        d.qpos[Z] = y * self.l0
        d.qpos[TH] = th
        d.qvel[X] = xd * self.vs
        d.qvel[TH] = thd / self.ts
        d.qvel[Z] = 0.5 * self.g * self.dt  # the velocity half a step before (module docstring)
        for i in range(2):
            if hip_angles is None:
                d.qpos[HIPS[i]] = gammas[i] - th
                d.qvel[HIPS[i]] = -d.qvel[TH]
            else:
                d.qpos[HIPS[i]] = hip_angles[i]
        mj.mj_forward(self.m, d)

    def vz(self) -> float:
        """The torso's vertical speed now (the stored one is half a step old)."""
        return float(self.d.qvel[Z]) - 0.5 * self.g * self.dt

    def apex(self) -> np.ndarray:
        """The flight's apex (dimensionless), extrapolated ballistically from now."""
        q, v = self.d.qpos, self.d.qvel
        vz = self.vz()
        y = q[Z] + vz * vz / (2.0 * self.g)
        th = q[TH] + v[TH] * vz / self.g
        return np.array([y / self.l0, th, v[X] / self.vs, v[TH] * self.ts])

    def hip(self, i: int) -> tuple[float, float, float, float]:
        """Hip i's position and velocity (x, z, vx, vz)."""
        q, v = self.d.qpos, self.d.qvel
        c, s = math.cos(q[TH]), math.sin(q[TH])
        h = self.hx[i]
        return q[X] + h * c, q[Z] + h * s, v[X] - h * s * v[TH], v[Z] + h * c * v[TH]

    def toe_height(self, i: int) -> float:
        """Height of toe i's lowest point above the ground (< 0: penetrating)."""
        q = self.d.qpos
        hz = q[Z] + self.hx[i] * math.sin(q[TH])
        gamma = q[HIPS[i]] + q[TH]
        return hz - (self.l_center + q[LEGS[i]]) * math.cos(gamma) - self.rho

    def toe_x(self, i: int) -> float:
        q = self.d.qpos
        hx = q[X] + self.hx[i] * math.cos(q[TH])
        return hx + (self.l_center + q[LEGS[i]]) * math.sin(q[HIPS[i]] + q[TH])

    # -- massless-leg resets ---------------------------------------------------------------
    def hold(self, i: int, gamma: float) -> None:
        """Leg i in flight as a massless leg: at rest length, at the absolute angle gamma."""
        q, v = self.d.qpos, self.d.qvel
        q[HIPS[i]] = gamma - q[TH]
        v[HIPS[i]] = -v[TH]
        q[LEGS[i]] = 0.0
        v[LEGS[i]] = 0.0

    def pin(self, i: int) -> None:
        """Touchdown of leg i as a massless leg: the toe pinned where it crossed the ground."""
        q, v = self.d.qpos, self.d.qvel
        depth = -self.toe_height(i)
        hx, hz, hvx, hvz = self.hip(i)
        lag = depth / max(-hvz, 1e-9)  # time since the crossing (the toe moves with the hip)
        x_pin = self.toe_x(i) - hvx * lag
        cx, cz = x_pin - hx, self.rho - hz  # hip to the toe's centre
        lc = math.hypot(cx, cz)
        gamma = math.atan2(cx, -cz)
        sg, cg = math.sin(gamma), math.cos(gamma)
        q[HIPS[i]] = gamma - q[TH]
        q[LEGS[i]] = lc - self.l_center
        v[LEGS[i]] = -(hvx * sg - hvz * cg)  # toe at rest: ldot = -v_hip . e_leg
        v[HIPS[i]] = -(hvx * cg + hvz * sg) / lc - v[TH]


def relative_error(a, b) -> float:
    """|a - b|_inf / |b|_inf of two apex states."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def passive_stride(machine: Machine, apex, gammas, *, max_time: float = 10.0) -> dict:
    """One passive stride with massless-leg resets (module docstring) from ``apex``; returns
    the next apex (dimensionless), the stride time (dimensionless) and the step count."""
    mj, m, d = machine.mujoco, machine.m, machine.d
    machine.set_apex(apex, gammas)
    flight = [True, True]
    landed = [False, False]
    steps = int(max_time * machine.ts / machine.dt)
    for n in range(steps):
        for i in range(2):
            if flight[i]:
                machine.hold(i, gammas[i])
        mj.mj_step(m, d)
        for i in range(2):
            if flight[i]:
                machine.hold(i, gammas[i])
                if not landed[i] and machine.toe_height(i) < 0.0:
                    machine.pin(i)
                    flight[i], landed[i] = False, True
            elif d.qpos[LEGS[i]] >= 0.0 and d.qvel[LEGS[i]] > 0.0:
                flight[i] = True
                machine.hold(i, gammas[i])
        if all(landed) and all(flight) and machine.vz() < 0.0:
            return {"apex": machine.apex(), "time": d.time / machine.ts, "steps": n + 1,
                    "ok": True}  # fmt: skip
        if d.qpos[Z] < 0.3 * machine.l0:
            break
    return {"apex": np.full(4, np.nan), "time": d.time / machine.ts, "steps": n + 1, "ok": False}


# -- the physical run ------------------------------------------------------------------------
@dataclass(frozen=True)
class HipLimits:
    """Per VIRTUAL leg (two drives) at the hip: the torque-speed line and the gearhead."""

    stall_torque: float  # N m at the hip (2 x stall x g_p x n_g), inf when unknown
    no_load_speed: float  # rad/s at the hip (motor no-load speed / g_p), inf when unknown
    peak_torque: float  # N m at the hip (2 x gearhead intermittent output), or stall
    speed: float  # rad/s at the hip, the gearhead's max input speed / g_p

    def clip(self, tau: float, omega: float) -> float:
        """tau limited by the peak torque and, when motoring, tau_stall (1 - |omega| / omega_0)."""
        lim = self.peak_torque
        if tau * omega > 0.0 and math.isfinite(self.no_load_speed):
            lim = min(lim, max(self.stall_torque * (1.0 - abs(omega) / self.no_load_speed), 0.0))
        return min(max(tau, -lim), lim)


class SwingServo:
    """The swing servo of one leg: from its liftoff, a minimum-jerk hip-angle reference (the
    design's profile, energetics/_profile.py) from the liftoff hip angle phi_lo to the touchdown
    hip angle phi_td = gamma_td - theta_td, over the predicted swing time; tracked with the
    leg's inverse dynamics as feedforward and a PD around it.

    Re-aiming: the target phi_td and the touchdown time t_td may change in the swing (the law's
    angle at the apex, the body's predicted pitch at touchdown); the reference is then
    phi_lo + (phi_td - phi_lo) q(s), with the progress s advanced at the rate (1 - s) /
    (t_td - t), so a new t_td changes the reference's speed, not its position (s = (t - t_lo) /
    (t_td - t_lo) while t_td holds), and a new phi_td moves it by dphi_td q(s).

    Feedforward, per virtual leg, the moment balance about the accelerating hip (as the
    profile's): tau = I_leg gammadd + I_arm phidd + m_f l_f (sin gamma (a_z + g) + cos gamma a_x)
    with gamma = phi + theta, gammadd = phidd_ref + thetadd, (a_x, a_z) the hip's acceleration
    (the last step's, from MuJoCo's qacc), I_leg the leg's inertia about the hip, I_arm the
    rotors' (armature), m_f l_f the foot's moment arm; PD: kp = I omega_n^2, kd = 2 I omega_n.
    """

    __slots__ = ("inertia", "armature", "moment", "kp", "kd", "t_lo", "phi_lo", "s", "t_td",
                 "t_nominal", "phi_td", "ref", "ref_speed")  # fmt: skip

    def __init__(self, inertia, armature, moment, omega_n):
        total = inertia + armature
        self.inertia, self.armature, self.moment = inertia, armature, moment
        self.kp, self.kd = total * omega_n**2, 2.0 * total * omega_n
        self.t_lo = self.t_td = self.t_nominal = 0.0
        self.phi_lo = self.phi_td = self.ref = self.ref_speed = 0.0
        self.s = 1.0

    def start(self, t, phi, t_td, phi_td):
        """A swing from time t at hip angle phi (a liftoff, or the run's start in flight), its
        touchdown expected at t_td (the nominal time, until re-aimed) at hip angle phi_td."""
        self.t_lo, self.phi_lo, self.s = t, phi, 0.0
        self.t_td = self.t_nominal = t_td
        self.phi_td = phi_td

    def torque(self, t, dt, phi, w, gamma, thdd, ax, az, g):
        """Hip torque (virtual leg) at time t for hip angle phi and speed w."""
        s = self.s
        left = self.t_td - t
        rate = (1.0 - s) / left if left > dt and s < 1.0 else 0.0
        s = min(s + rate * dt, 1.0) if rate > 0.0 else 1.0
        self.s = s
        q, qd, qdd = _minimum_jerk(s)
        rise = self.phi_td - self.phi_lo
        ref = self.phi_lo + rise * q
        speed = rise * qd * rate
        acc = rise * qdd * rate * rate
        self.ref, self.ref_speed = ref, speed
        ff = (self.inertia * (acc + thdd) + self.armature * acc
              + self.moment * (math.sin(gamma) * (az + g) + math.cos(gamma) * ax))  # fmt: skip
        return ff + self.kp * (ref - phi) + self.kd * (speed - w)


@dataclass(frozen=True)
class Run:
    """A MuJoCo run (SI unless said): apexes dimensionless, hip values per PHYSICAL hip. The
    runner records into a mutable copy (:func:`_recording`) and freezes it at the end."""

    apexes: list = field(default_factory=list)  # dimensionless, the first is the start
    inputs: list = field(default_factory=list)  # per stride (gamma_b, gamma_f, tau*) applied
    apex_times: list = field(default_factory=list)
    work: list = field(default_factory=list)  # J, net hip work per stride (both virtual legs)
    positive_work: list = field(default_factory=list)
    t: list = field(default_factory=list)
    torque: list = field(default_factory=list)  # (back, front) N m per physical hip
    speed: list = field(default_factory=list)  # (back, front) rad/s
    stance: list = field(default_factory=list)
    frames: list = field(default_factory=list)  # (t, qpos) for drawing
    reference: list = field(default_factory=list)  # (ref_b, ref_f, phi_b, phi_f) swing servo
    events: list = field(default_factory=list)  # (leg, "touchdown" | "liftoff", t, theta)
    snapshot: dict | None = None  # the state at the last apex (run's ``resume``)
    fell: bool = False
    reason: str = ""
    steps: int = 0
    wall_time: float = 0.0
    cpu_time: float = 0.0  # this process's CPU time (the one-core figure on a shared machine)

    @property
    def strides(self) -> int:
        return max(len(self.apexes) - 1, 0)

    def to_dict(self) -> dict:
        """The per-stride and per-step records as lists (frames and snapshot left out)."""
        skip = ("frames", "snapshot")
        return {k: np.asarray(v).tolist() if isinstance(v, list) else v
                for k, v in vars(self).items() if k not in skip}  # fmt: skip


def _recording(**values) -> SimpleNamespace:
    """A run's record as it fills: Run's fields as mutable attributes."""
    return SimpleNamespace(**{**vars(Run()), **values})


CLEARED = -1e3  # m, a contact pair's margin while its toe swings: no contact (toe clearance)
CLEARANCE_ANGLE = 0.02  # rad: the swinging leg's contact is back within this of its angle
SERVO_BANDWIDTH = 120.0  # omega_n of the flight servo x the stride time (outer loop 2 T / 120)


SWING_BANDWIDTH = 25.0  # omega_n of the swing servo's PD x the stride time (feedforward does most)
SWINGS = ("profile", "hold")
ACCELERATION_FILTER = 3e-3  # s, the feedforward's low-pass on the body's acceleration


@dataclass(frozen=True)
class Timing:
    """The nominal swing of each leg (back, front), SI: swing time (liftoff to touchdown, s)
    and the body's pitch at touchdown (rad); the swing servo's prediction while the body's
    flight to the touchdown is not yet ballistic (the other leg lands first)."""

    swing_time: tuple[float, float]
    theta_touchdown: tuple[float, float]
    apex_to_touchdown: tuple[float, float]  # s, from the apex (the run's start)

    def to_dict(self) -> dict:
        return asdict(self)


def run(
    machine: Machine,
    law,
    strides: int,
    limits: HipLimits,
    torque_sign=(1.0, -1.0),
    *,
    first_apex=None,
    servo_frequency: float | None = None,
    record_every: int = 10,
    frame_rate: float = 30.0,
    stride_time: float | None = None,
    hip_torque_on: bool = True,
    clearance_angle: float = CLEARANCE_ANGLE,
    swing: str = "profile",
    swing_frequency: float | None = None,
    timing: Timing | None = None,
    resume: dict | None = None,
) -> Run:
    """``strides`` strides of the physical robot under ``law`` (module docstring).

    ``swing``: "profile" (SwingServo: the design's minimum-jerk swing with feedforward) or
    "hold" (a stiff servo holding the leg's absolute touchdown angle through the flight, with
    its speed capped at 0.95 of the limit). ``timing``: the nominal swing (default: 0.6 of the
    stride, level body). ``resume``: a snapshot (``Run.snapshot`` of an earlier run, taken at
    its last apex) to start from, the torso's apex then overwritten with ``first_apex`` when
    given; the legs, contacts and servos continue as they were.
    """
    import time

    if swing not in SWINGS:
        raise ValueError(f"swing = {swing!r}: it must be one of {SWINGS}")
    mj, m, d = machine.mujoco, machine.m, machine.d
    t0, c0 = time.perf_counter(), time.process_time()
    T = stride_time if stride_time is not None else 3.0  # dimensionless, a guess
    ts = machine.ts
    if timing is None:
        timing = Timing((0.6 * T * ts,) * 2, (0.0, 0.0), (0.25 * T * ts, 0.5 * T * ts))
    leg_inertia, armature, moment = _leg_parts(machine)
    omega_sw = swing_frequency or SWING_BANDWIDTH / (T * ts)
    servos = [SwingServo(leg_inertia, armature, moment, omega_sw) for _ in range(2)]
    stance = [False, False]
    loaded = [False, False]
    armed = [True, True]
    ballistic = [True, True]
    profile = swing == "profile"
    if resume is None:
        apex = np.asarray(law.nominal_apex if first_apex is None else first_apex, dtype=float)
        u = np.asarray(law.inputs(apex), dtype=float)
        if profile:  # the legs at their touchdown hip angles (the swing's end), at rest
            machine.set_apex(apex, u[:2], [u[i] - timing.theta_touchdown[i] for i in range(2)])
        else:
            machine.set_apex(apex, u[:2])
        m.pair_margin[:] = 0.0
        for i, sv in enumerate(servos):  # a swing from the start, ending at the touchdown
            sv.start(0.0, float(d.qpos[HIPS[i]]), float(timing.apex_to_touchdown[i]),
                     float(u[i]) - float(timing.theta_touchdown[i]))  # fmt: skip
    else:
        mj.mj_setState(m, d, resume["state"], mj.mjtState.mjSTATE_INTEGRATION)
        m.pair_margin[:] = resume["pair_margin"]
        stance, loaded, armed, ballistic = (list(resume[k]) for k in
                                            ("stance", "loaded", "armed", "ballistic"))  # fmt: skip
        for sv, st in zip(servos, resume["servos"], strict=True):
            for k, v in st.items():
                setattr(sv, k, v)
        if first_apex is not None:
            y, th, xd, thd = (float(a) for a in first_apex)
            d.qpos[Z], d.qpos[TH] = y * machine.l0, th
            d.qvel[X], d.qvel[TH] = xd * machine.vs, thd / ts
            d.qvel[Z] = 0.5 * machine.g * machine.dt
        mj.mj_forward(m, d)
        apex = machine.apex()
        u = np.asarray(law.inputs(apex), dtype=float)
    out = _recording(apexes=[apex.copy()], apex_times=[float(d.time)])
    energy_scale = machine.mass * machine.g * machine.l0
    wn = servo_frequency or SERVO_BANDWIDTH / (T * ts)  # rad/s, the "hold" servo
    kd = 2.0 * _leg_inertia(machine) * wn
    ratio = wn / 2.0  # kp / kd
    omega_cap = 0.95 * limits.speed
    gear = machine.gear
    had_stance = [False, False]
    rising = resume is not None
    extended = -2e-3 * machine.l0
    compressed = -1e-2 * machine.l0
    work = pos_work = 0.0
    frame_dt = 1.0 / frame_rate
    next_frame = float(d.time)
    max_steps = int((strides + 1) * 3.0 * T * ts / machine.dt) + 1000
    last_apex_t = float(d.time)
    dt = machine.dt
    q, v, qacc = d.qpos, d.qvel, d.qacc
    # the loop works on Python floats (numpy scalars cost ~5x more per operation)
    hxb, hxf = machine.hx
    hxs = machine.hx
    lc0, rho = machine.l_center, machine.rho
    grav = machine.g
    half_gdt = 0.5 * grav * dt
    sign_b, sign_f = float(torque_sign[0]), float(torque_sign[1])
    stall, omega0, peak = limits.stall_torque, limits.no_load_speed, limits.peak_torque
    gear_b, gear_f = float(gear[0]), float(gear[1])
    stuck_after = 3.0 * T * ts
    ctrl = d.ctrl
    sin, cos, sqrt = math.sin, math.cos, math.sqrt
    pair_margin = m.pair_margin
    profile = swing == "profile"
    t_sw = tuple(float(a) for a in timing.swing_time)
    th_nom = tuple(float(a) for a in timing.theta_touchdown)
    events = out.events

    def clip(t_i, w):
        lim = peak
        if t_i * w > 0.0:
            lim = min(lim, max(stall * (1.0 - abs(w) / omega0), 0.0))
        return min(max(t_i, -lim), lim)

    ub, uf, ut = float(u[0]), float(u[1]), float(u[2])
    tb = tf = 0.0
    acc_f = [0.0, -grav, 0.0] if resume is None else list(resume["acceleration"])
    smooth = min(dt / ACCELERATION_FILTER, 1.0)
    x, y, th, pb, sb, pf, sf = q.tolist()
    _, vz, thd, wb, _, wf, _ = v.tolist()
    for n in range(max_steps):  # the state read after each step serves the next one
        t_now = d.time
        if profile and not (stance[0] and stance[1]):
            # the body's accelerations, low-passed (a touchdown's impact lasts a few steps)
            qa = qacc.tolist()  # Python floats: numpy scalars would make all below ~5x slower
            acc_f[0] += (qa[0] - acc_f[0]) * smooth
            acc_f[1] += (qa[1] - acc_f[1]) * smooth
            acc_f[2] += (qa[2] - acc_f[2]) * smooth
            xdd, zdd, thdd = acc_f
            st, ct = sin(th), cos(th)
            cmd = (ub, uf)
            flying = not (stance[0] or stance[1])
            torques = [0.0, 0.0]
            for i in range(2):
                if stance[i]:
                    continue
                sv = servos[i]
                land = math.inf
                if flying and ballistic[i]:  # the flight to this toe's touchdown is ballistic
                    c = y + hxs[i] * st - lc0 * cos(cmd[i]) - rho
                    if c > 0.0:  # else the toe is below the ground there now: no estimate
                        b = vz - half_gdt + hxs[i] * ct * thd
                        land = (b + sqrt(b * b + 2.0 * grav * c)) / grav
                if land < math.inf:
                    sv.t_td = t_now + land
                    th_td = th + thd * land
                else:
                    sv.t_td = sv.t_nominal
                    th_td = th_nom[i]
                sv.phi_td = cmd[i] - th_td
                phi, w = (pb, wb) if i == 0 else (pf, wf)
                gam = phi + th
                h = hxs[i]
                ax = xdd - thdd * h * st - thd * thd * h * ct
                az = zdd + thdd * h * ct - thd * thd * h * st
                torques[i] = sv.torque(t_now, dt, phi, w, gam, thdd, ax, az, grav)
            tb, tf = torques
        if stance[0]:
            tb = sign_b * ut * energy_scale if hip_torque_on else 0.0
        elif not profile:
            tb = kd * (min(max(ratio * (ub - th - pb) - thd, -omega_cap), omega_cap) - wb)
        if stance[1]:
            tf = sign_f * ut * energy_scale if hip_torque_on else 0.0
        elif not profile:
            tf = kd * (min(max(ratio * (uf - th - pf) - thd, -omega_cap), omega_cap) - wf)
        tb, tf = clip(tb, wb), clip(tf, wf)
        ctrl[0] = tb / gear_b
        ctrl[1] = tf / gear_f
        mj.mj_step(m, d)
        x, y, th, pb, sb, pf, sf = q.tolist()
        _, vz, thd, wb, _, wf, _ = v.tolist()
        pwb, pwf = tb * wb * dt, tf * wf * dt
        work += pwb + pwf
        pos_work += max(pwb, 0.0) + max(pwf, 0.0)
        st = sin(th)
        heights = (
            y + hxb * st - (lc0 + sb) * cos(pb + th) - rho,
            y + hxf * st - (lc0 + sf) * cos(pf + th) - rho,
        )
        for i in range(2):
            h_toe = heights[i]
            if not armed[i]:
                angle = (pb if i == 0 else pf) + th
                if h_toe > 0.0 and abs(angle - (ub if i == 0 else uf)) < clearance_angle:
                    armed[i] = True
                    pair_margin[i] = 0.0
            elif not stance[i]:
                if h_toe < 0.0:
                    stance[i] = had_stance[i] = True
                    loaded[i] = False
                    rising = False
                    events.append((i, "touchdown", d.time, th))
            elif not loaded[i]:
                loaded[i] = (sb if i == 0 else sf) < compressed
            elif h_toe > 0.0 and (sb if i == 0 else sf) > extended:
                # liftoff: off the ground with the leg back at rest length after it was loaded
                # (a toe bouncing off the ground at touchdown is still in stance)
                stance[i] = False
                armed[i] = False  # toe clearance in the swing (module docstring)
                pair_margin[i] = CLEARED
                phi = pb if i == 0 else pf
                servos[i].start(d.time, phi, d.time + t_sw[i],
                                (ub if i == 0 else uf) - th_nom[i])  # fmt: skip
                ballistic[i] = False  # the other leg's stance comes first (a bound)
                ballistic[1 - i] = True  # the other's touchdown is next: a ballistic flight
                events.append((i, "liftoff", d.time, th))
        flying = not (stance[0] or stance[1])
        vz_now = vz - half_gdt
        if flying and vz_now > 0.0:
            rising = True
        if n % record_every == 0:
            out.t.append(d.time)
            out.torque.append((0.5 * tb, 0.5 * tf))
            out.speed.append((wb, wf))
            out.stance.append((stance[0], stance[1]))
            out.reference.append((servos[0].ref, servos[1].ref, pb, pf))
            reason = _fallen(machine)
            if reason:
                out.fell, out.reason = True, reason
                break
        if d.time >= next_frame:
            out.frames.append((d.time, q.copy()))
            next_frame += frame_dt
        if flying and rising and had_stance[0] and had_stance[1] and vz_now < 0.0:
            a = machine.apex()
            out.apexes.append(a)
            out.inputs.append(np.array([ub, uf, ut]))
            out.apex_times.append(d.time)
            out.work.append(work)
            out.positive_work.append(pos_work)
            work = pos_work = 0.0
            had_stance = [False, False]
            last_apex_t = d.time
            if out.strides >= strides:
                out.snapshot = _snapshot(machine, stance, loaded, armed, ballistic, servos, acc_f)
                break
            u = np.asarray(law.inputs(a), dtype=float)
            if not np.all(np.isfinite(u)):
                out.fell, out.reason = True, f"the stride law returned {u} at apex {a}"
                break
            ub, uf, ut = float(u[0]), float(u[1]), float(u[2])
        if d.time - last_apex_t > stuck_after:
            out.fell, out.reason = True, "no apex within three stride times (stuck or hopping)"
            break
    else:
        out.fell, out.reason = True, "step budget exhausted"
    out.steps = n + 1
    out.frames.append((d.time, q.copy()))
    out.wall_time = time.perf_counter() - t0
    out.cpu_time = time.process_time() - c0
    return Run(**vars(out))


def _snapshot(machine: Machine, stance, loaded, armed, ballistic, servos, acceleration) -> dict:
    """Everything a run needs to continue from now (run's ``resume``)."""
    mj, m, d = machine.mujoco, machine.m, machine.d
    state = np.empty(mj.mj_stateSize(m, mj.mjtState.mjSTATE_INTEGRATION))
    mj.mj_getState(m, d, state, mj.mjtState.mjSTATE_INTEGRATION)
    return {
        "state": state,
        "pair_margin": m.pair_margin.copy(),
        "stance": tuple(stance),
        "loaded": tuple(loaded),
        "armed": tuple(armed),
        "ballistic": tuple(ballistic),
        "servos": [{k: getattr(s, k) for k in SwingServo.__slots__} for s in servos],
        "acceleration": tuple(acceleration),
    }


def _leg_parts(machine: Machine) -> tuple[float, float, float]:
    """(the swinging leg's inertia about its hip (foot at its rest length), the hip's armature,
    the foot's mass x its distance from the hip)."""
    m = machine.m
    foot = float(m.body_mass[m.body("foot_b").id])
    arm = float(m.dof_armature[m.jnt_dofadr[m.joint("hip_b").id]])
    thigh = float(m.body_inertia[m.body("thigh_b").id][1])
    foot_own = float(m.body_inertia[m.body("foot_b").id][1])
    return foot * machine.l_center**2 + thigh + foot_own, arm, foot * machine.l_center


def _leg_inertia(machine: Machine) -> float:
    """The swinging leg's inertia about its hip (foot at l0, the hip's armature)."""
    m = machine.m
    foot = m.body_mass[m.body("foot_b").id]
    arm = m.dof_armature[m.jnt_dofadr[m.joint("hip_b").id]]
    thigh = m.body_inertia[m.body("thigh_b").id][1]
    return float(foot * machine.l_center**2 + arm + thigh)


def _fallen(machine: Machine) -> str:
    q = machine.d.qpos
    if q[Z] < 0.4 * machine.l0:
        return f"the body fell: height {q[Z] / machine.l0:.3g} l0"
    if abs(q[TH]) > 1.0:
        return f"the body tipped over: pitch {math.degrees(q[TH]):.3g} deg"
    hx = max(abs(machine.hx[0]), abs(machine.hx[1]))
    if q[Z] - hx * abs(math.sin(q[TH])) < 0.05 * machine.l0:
        return "the body hit the ground"
    return ""
