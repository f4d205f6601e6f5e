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
  flight a hip servo places each leg at its touchdown angle under the motor's torque-speed line
  and the gearhead's limits; in stance the hip applies the controller's torque (signed as the
  nominal gait's sweep of each leg); at each apex the stride-level law updates the inputs.
  Toe clearance: the template's massless leg is at its touchdown angle the instant it lifts
  off, a swinging prismatic leg sweeps its toe through the ground (the hip is below l0 then).
  A real leg folds (a knee) or retracts; here the swinging toe's contact is off from liftoff
  until the leg is within CLEARANCE_ANGLE of its touchdown angle with the toe above ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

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
    def set_apex(self, apex, gammas) -> None:
        """Reset to an apex (dimensionless) with the legs at rest length at ``gammas``."""
        mj, d = self.mujoco, self.d
        mj.mj_resetData(self.m, d)
        y, th, xd, thd = (float(a) for a in apex)
        d.qpos[Z] = y * self.l0
        d.qpos[TH] = th
        d.qvel[X] = xd * self.vs
        d.qvel[TH] = thd / self.ts
        d.qvel[Z] = 0.5 * self.g * self.dt  # the velocity half a step before (module docstring)
        for i in range(2):
            d.qpos[HIPS[i]] = gammas[i] - th
            d.qvel[HIPS[i]] = -d.qvel[TH]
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


@dataclass
class Run:
    """A MuJoCo run (SI unless said): apexes dimensionless, hip values per PHYSICAL hip."""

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
    fell: bool = False
    reason: str = ""
    steps: int = 0
    wall_time: float = 0.0

    @property
    def strides(self) -> int:
        return max(len(self.apexes) - 1, 0)


CLEARED = -1e3  # m, a contact pair's margin while its toe swings: no contact (toe clearance)
CLEARANCE_ANGLE = 0.02  # rad: the swinging leg's contact is back within this of its angle
SERVO_BANDWIDTH = 120.0  # omega_n of the flight servo x the stride time (outer loop 2 T / 120)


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
) -> Run:
    """``strides`` strides of the physical robot under ``law`` (module docstring)."""
    import time

    mj, m, d = machine.mujoco, machine.m, machine.d
    t0 = time.perf_counter()
    apex = np.asarray(law.nominal_apex if first_apex is None else first_apex, dtype=float)
    u = np.asarray(law.inputs(apex), dtype=float)
    machine.set_apex(apex, u[:2])
    out = Run(apexes=[apex.copy()], apex_times=[0.0])
    energy_scale = machine.mass * machine.g * machine.l0
    T = stride_time if stride_time is not None else 3.0  # dimensionless, a guess
    wn = servo_frequency or SERVO_BANDWIDTH / (T * machine.ts)  # rad/s
    leg_inertia = _leg_inertia(machine)
    kd = 2.0 * leg_inertia * wn
    ratio = wn / 2.0  # kp / kd
    omega_cap = 0.95 * limits.speed
    gear = machine.gear
    stance = [False, False]
    had_stance = [False, False]
    rising = False  # the flight's ascent seen since the last stance (no apex in a foot's bounce)
    extended = -2e-3 * machine.l0
    compressed = -1e-2 * machine.l0
    loaded = [False, False]
    armed = [True, True]
    m.pair_margin[:] = 0.0
    work = pos_work = 0.0
    frame_dt = 1.0 / frame_rate
    next_frame = 0.0
    max_steps = int((strides + 1) * 3.0 * T * machine.ts / machine.dt) + 1000
    last_apex_t = 0.0
    dt = machine.dt
    q, v = d.qpos, d.qvel
    # the loop works on Python floats (numpy scalars cost ~5x more per operation)
    hxb, hxf = machine.hx
    lc0, rho = machine.l_center, machine.rho
    half_gdt = 0.5 * machine.g * dt
    sign_b, sign_f = float(torque_sign[0]), float(torque_sign[1])
    stall, omega0, peak = limits.stall_torque, limits.no_load_speed, limits.peak_torque
    gear_b, gear_f = float(gear[0]), float(gear[1])
    stuck_after = 3.0 * T * machine.ts
    ctrl = d.ctrl
    sin, cos = math.sin, math.cos
    pair_margin = m.pair_margin

    def clip(t_i, w):
        lim = peak
        if t_i * w > 0.0:
            lim = min(lim, max(stall * (1.0 - abs(w) / omega0), 0.0))
        return min(max(t_i, -lim), lim)

    ub, uf, ut = float(u[0]), float(u[1]), float(u[2])
    for n in range(max_steps):
        x, y, th, pb, sb, pf, sf = q.tolist()
        _, _, thd, wb, _, wf, _ = v.tolist()
        if stance[0]:
            tb = sign_b * ut * energy_scale if hip_torque_on else 0.0
        else:
            tb = kd * (min(max(ratio * (ub - th - pb) - thd, -omega_cap), omega_cap) - wb)
        if stance[1]:
            tf = sign_f * ut * energy_scale if hip_torque_on else 0.0
        else:
            tf = kd * (min(max(ratio * (uf - th - pf) - thd, -omega_cap), omega_cap) - wf)
        tb, tf = clip(tb, wb), clip(tf, wf)
        ctrl[:] = (tb / gear_b, tf / gear_f)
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
            elif not loaded[i]:
                loaded[i] = (sb if i == 0 else sf) < compressed
            elif h_toe > 0.0 and (sb if i == 0 else sf) > extended:
                # liftoff: off the ground with the leg back at rest length after it was loaded
                # (a toe bouncing off the ground at touchdown is still in stance)
                stance[i] = False
                armed[i] = False  # toe clearance in the swing (module docstring)
                pair_margin[i] = CLEARED
        flying = not (stance[0] or stance[1])
        vz_now = vz - half_gdt
        if flying and vz_now > 0.0:
            rising = True
        if n % record_every == 0:
            out.t.append(d.time)
            out.torque.append((0.5 * tb, 0.5 * tf))
            out.speed.append((wb, wf))
            out.stance.append((stance[0], stance[1]))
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
    return out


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
