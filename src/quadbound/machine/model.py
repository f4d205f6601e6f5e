"""The MJCF robot in MuJoCo as the template sees it, and its passive stride.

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

:func:`passive_stride` is the template's own limit ("massless" legs): in flight the legs are set
kinematically to their touchdown angles (phi = gamma_td - theta, no spring motion); at
touchdown the toe is pinned where it crossed the ground (interpolated within the step) and the
leg joints are given the state the massless leg has there (toe at rest), the torso untouched;
at liftoff (the leg back at l0) the leg is set back to flight. The residual errors are then the
legs' small inertia in stance, the contact's penetration and the integrator. The physical run
is run.py's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

X, Z, TH, HB, LB, HF, LF = range(7)
CLEARED = -1e3  # m, a contact pair's margin while its toe swings: no contact (toe clearance)
HIPS, LEGS = (HB, HF), (LB, LF)


class MachineModel:
    """A compiled MJCF robot's data and scales, its legs (``legs``) named as in the MJCF: gravity,
    time step, toe radius, hip-to-toe-centre length at rest, l0, each leg's hip position along
    the body, the time and speed scales, the mass and the gears (Machine's and Machine3D's)."""

    legs: tuple[str, ...] = ()

    def __init__(self, model, gravity: float | None = None):
        import mujoco

        self.mujoco = mujoco
        self.m = model
        self.d = mujoco.MjData(model)
        self.g = -float(model.opt.gravity[2]) if gravity is None else gravity
        self.dt = float(model.opt.timestep)
        first = self.legs[0]
        self.rho = float(model.geom_size[model.geom(f"toe_{first}").id][0])
        self.l_center = -float(model.body_pos[model.body(f"foot_{first}").id][2])
        self.l0 = self.l_center + self.rho
        self.hx = tuple(float(model.body_pos[model.body(f"thigh_{n}").id][0]) for n in self.legs)
        self.ts = math.sqrt(self.l0 / self.g)
        self.vs = math.sqrt(self.g * self.l0)
        self.mass = float(sum(model.body_mass))
        self.gear = np.array(model.actuator_gear[:, 0], dtype=float)


class Machine(MachineModel):
    """A compiled MJCF robot (mjcf.py's layout) with its scales."""

    kind = "planar"
    legs = ("b", "f")
    pair = (0, 1)  # each leg's pair (a virtual leg is its own pair)
    hips_per_leg = 2  # the physical hips a virtual leg stands for

    @classmethod
    def from_xml(cls, path) -> Machine:
        import mujoco

        return cls(mujoco.MjModel.from_xml_path(str(path)))

    def reader(self) -> PlanarReader:
        return PlanarReader(self)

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

    def overwrite_apex(self, apex) -> None:
        """The torso's state set to an apex (dimensionless), the legs as they are (a run
        resumed from a snapshot)."""
        d = self.d
        y, th, xd, thd = (float(a) for a in apex)
        d.qpos[Z], d.qpos[TH] = y * self.l0, th
        d.qvel[X], d.qvel[TH] = xd * self.vs, thd / self.ts
        d.qvel[Z] = 0.5 * self.g * self.dt

    def hip_angles(self) -> list[float]:
        return [float(self.d.qpos[h]) for h in HIPS]

    def lateral(self) -> tuple:
        """The lateral state (roll, yaw, lateral position): none in the plane."""
        return ()

    def fallen(self) -> str:
        return fallen(self)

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


class PlanarReader:
    """The runner's view of the planar robot's state as Python floats (numpy scalars cost ~5x
    more per operation): the torso's height, vertical speed, pitch and pitch rate, each leg's
    hip angle, speed and slide, the toes' heights and the hips' heights and climb rates."""

    def __init__(self, machine: Machine):
        self.q, self.v, self.qacc = machine.d.qpos, machine.d.qvel, machine.d.qacc
        self.hx = machine.hx
        self.lc0, self.rho = machine.l_center, machine.rho

    def read(self):
        """(y, vz, theta, thetadot, phi, w, s) now; phi, w, s per leg."""
        _, y, th, pb, sb, pf, sf = self.q.tolist()
        _, vz, thd, wb, _, wf, _ = self.v.tolist()
        return y, vz, th, thd, (pb, pf), (wb, wf), (sb, sf)

    def heights(self, y, th, phi, s):
        """Each toe's lowest point above the ground (< 0: penetrating)."""
        st, lc0, rho, (hxb, hxf) = math.sin(th), self.lc0, self.rho, self.hx
        return (
            y + hxb * st - (lc0 + s[0]) * math.cos(phi[0] + th) - rho,
            y + hxf * st - (lc0 + s[1]) * math.cos(phi[1] + th) - rho,
        )

    def hip_height(self, i, y, st):
        return y + self.hx[i] * st

    def yaw(self):
        """(yaw, yaw rate): the planar robot does not turn."""
        return 0.0, 0.0

    def hip_climb(self, i, vz, ct, thd):
        """Hip i's vertical speed given the torso's vz."""
        return vz + self.hx[i] * ct * thd

    def acceleration(self):
        """(xdd, zdd, thetadd) of the torso."""
        qa = self.qacc.tolist()
        return qa[0], qa[1], qa[2]


def relative_error(a, b) -> float:
    """|a - b|_inf / |b|_inf of two apex states."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@dataclass(frozen=True)
class PassiveStride:
    """A passive stride of :func:`passive_stride`: the next apex (dimensionless; NaN where it
    failed), the time it ran (dimensionless), its step count and whether it reached the apex."""

    apex: np.ndarray
    time: float
    steps: int
    ok: bool

    def to_dict(self) -> dict:
        return {"apex": self.apex.tolist(), "time": self.time, "steps": self.steps, "ok": self.ok}


def passive_stride(machine: Machine, apex, gammas, *, max_time: float = 10.0) -> PassiveStride:
    """One passive stride with massless-leg resets (module docstring) from ``apex``."""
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
            return PassiveStride(machine.apex(), d.time / machine.ts, n + 1, True)
        if d.qpos[Z] < 0.3 * machine.l0:
            break
    return PassiveStride(np.full(4, np.nan), d.time / machine.ts, n + 1, False)


def leg_parts(machine: MachineModel) -> tuple[float, float, float]:
    """(the swinging leg's inertia about its hip, foot at its rest length; the hip's armature;
    the leg's first mass moment about the hip, m_leg c) of one leg (a virtual leg of the
    planar model, a physical leg of the 3-D one), from the compiled
    model (thigh and foot bodies, their centres of mass on the leg's axis)."""
    m, leg = machine.m, machine.legs[0]
    inertia = moment = 0.0
    for name in (f"thigh_{leg}", f"foot_{leg}"):
        b = m.body(name).id
        depth = -float(m.body_ipos[b][2]) + (machine.l_center if name[0] == "f" else 0.0)
        mass = float(m.body_mass[b])
        inertia += mass * depth * depth + float(m.body_inertia[b][1])
        moment += mass * depth
    arm = float(m.dof_armature[m.jnt_dofadr[m.joint(f"hip_{leg}").id]])
    return inertia, arm, moment


def swing_inertia(machine: MachineModel) -> float:
    """The swinging leg's inertia about its hip with the hip's armature (foot at l0)."""
    inertia, arm, _ = leg_parts(machine)
    return inertia + arm


def fallen(machine: Machine) -> str:
    """Why the body counts as fallen (too low, tipped over, hit the ground), or "" if not."""
    q = machine.d.qpos
    if q[Z] < 0.4 * machine.l0:
        return f"the body fell: height {q[Z] / machine.l0:.3g} l0"
    if abs(q[TH]) > 1.0:
        return f"the body tipped over: pitch {math.degrees(q[TH]):.3g} deg"
    hx = max(abs(machine.hx[0]), abs(machine.hx[1]))
    if q[Z] - hx * abs(math.sin(q[TH])) < 0.05 * machine.l0:
        return "the body hit the ground"
    return ""
