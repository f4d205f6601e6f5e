"""The 3-D robot (robot3d.xml, mjcf.py's ``_three_d``) in MuJoCo as the runner sees it.

State and conventions: the torso on a free joint (qpos x, y, z, quaternion w, x, y, z; qvel the
world-frame velocity and the BODY-frame angular velocity), four legs bl, br, fl, fr (mjcf.LEGS_3D)
each a hip hinge (axis -y, phi) and a leg slide (s), in that order. The legs come in pairs, back
(bl, br) and front (fl, fr): the planar robot's two virtual legs. The sagittal state is the
planar model's (model.py): height y of the torso frame, pitch theta = asin(R_zx) (nose up > 0,
the body's x axis out of the horizontal), pitch rate = -omega_y (body frame), forward speed along
the heading; roll = atan2(R_zy, R_zz), yaw = atan2(R_yx, R_xx) and the lateral position y are
the lateral state. An apex is read as the planar model's (the half-step velocity, ballistic
extrapolation).
"""

from __future__ import annotations

import math

import numpy as np

from .mjcf import LEGS_3D
from .model import MachineModel

NAMES_3D = tuple(name for name, _, _ in LEGS_3D)
PAIRS_3D = (0, 0, 1, 1)  # each leg's pair: back, front


def pitch_quaternion(theta: float) -> tuple[float, float, float, float]:
    """The torso's orientation pitched by theta (nose up) about the world's -y axis."""
    return (math.cos(0.5 * theta), 0.0, -math.sin(0.5 * theta), 0.0)


def euler_quaternion(roll: float, theta: float, yaw: float) -> np.ndarray:
    """The orientation of yaw, pitch theta (nose up) and roll, in that order from the world
    (attitude's inverse)."""
    halves = (0.5 * yaw, -0.5 * theta, 0.5 * roll)
    (cz, sz), (cy, sy), (cx, sx) = ((math.cos(a), math.sin(a)) for a in halves)
    return np.array(
        [
            cz * cy * cx + sz * sy * sx,
            cz * cy * sx - sz * sy * cx,
            cz * sy * cx + sz * cy * sx,
            sz * cy * cx - cz * sy * sx,
        ]
    )


def attitude(quat) -> tuple[float, float, float]:
    """(roll, pitch, yaw) of a unit quaternion (w, x, y, z), the conventions above."""
    w, x, y, z = (float(a) for a in quat)
    r_zx, r_zy, r_zz = 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)
    r_xx, r_yx = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z)
    return (math.atan2(r_zy, r_zz), math.asin(max(-1.0, min(1.0, r_zx))), math.atan2(r_yx, r_xx))


class Machine3D(MachineModel):
    """robot3d.xml compiled, with the planar Machine's scales and the legs' layout."""

    kind = "3d"
    legs = NAMES_3D
    pair = PAIRS_3D
    hips_per_leg = 1  # physical hips per leg (a virtual leg of the planar model has two)

    def __init__(self, model, gravity: float | None = None):
        super().__init__(model, gravity)
        thighs = [model.body(f"thigh_{n}").id for n in self.legs]
        self.hy = tuple(float(model.body_pos[b][1]) for b in thighs)
        self.hip_q = tuple(int(model.jnt_qposadr[model.joint(f"hip_{n}").id]) for n in self.legs)
        self.hip_v = tuple(int(model.jnt_dofadr[model.joint(f"hip_{n}").id]) for n in self.legs)
        joints = {model.joint(j).name for j in range(model.njnt)}
        self.abduction = all(f"abd_{n}" in joints for n in self.legs)  # robot3d.xml's option
        self.ground = _ground_heights(model, self.legs)

    source = b""  # the MJCF text it was read from (from_xml)

    @classmethod
    def from_xml(cls, path) -> Machine3D:
        from pathlib import Path

        import mujoco

        machine = cls(mujoco.MjModel.from_xml_path(str(path)))
        machine.source = Path(path).read_bytes()
        return machine

    def reader(self):
        return Reader3D(self)

    def set_apex(self, apex, gammas, hip_angles=None) -> None:
        """Reset to a level apex (dimensionless, no roll, yaw or lateral motion) with each pair's
        legs at rest length at the pair's absolute angle ``gammas[p]``, or at rest on the body at
        the pair's hip angle ``hip_angles[p]`` when given (model.Machine.set_apex's)."""
        mj, d = self.mujoco, self.d
        mj.mj_resetData(self.m, d)
        y, th, xd, thd = (float(a) for a in apex)
        d.qpos[2] = y * self.l0
        d.qpos[3:7] = pitch_quaternion(th)
        d.qvel[0] = xd * self.vs
        d.qvel[2] = 0.5 * self.g * self.dt
        d.qvel[4] = -thd / self.ts
        for i, p in enumerate(self.pair):
            if hip_angles is None:
                d.qpos[self.hip_q[i]] = gammas[p] - th
                d.qvel[self.hip_v[i]] = -thd / self.ts
            else:
                d.qpos[self.hip_q[i]] = hip_angles[p]
        mj.mj_forward(self.m, d)

    def overwrite_apex(self, apex) -> None:
        """The torso's sagittal state set to an apex (dimensionless), its roll, yaw, their
        rates and its sideways speed kept, the legs as they are (a run resumed from a
        snapshot)."""
        y, th, xd, thd = (float(a) for a in apex)
        q, v = self.d.qpos, self.d.qvel
        roll, _, yaw = attitude(q[3:7])
        cy, sy = math.cos(yaw), math.sin(yaw)
        sideways = -float(v[0]) * sy + float(v[1]) * cy
        q[2] = y * self.l0
        q[3:7] = euler_quaternion(roll, th, yaw)
        forward = xd * self.vs
        v[0], v[1] = forward * cy - sideways * sy, forward * sy + sideways * cy
        v[2], v[4] = 0.5 * self.g * self.dt, -thd / self.ts

    def hip_angles(self) -> list[float]:
        return [float(self.d.qpos[a]) for a in self.hip_q]

    def planar_view(self) -> tuple[list[float], list[float], tuple[int, int]]:
        """(qpos, qvel) of the planar robot this one stands for (model.Machine's layout: x, z,
        pitch, then per pair the hip angle and slide; pitch rate = -omega_y), each pair's legs
        averaged, and the first leg of each pair (its flags and servo stand for the pair's)."""
        q, v = self.d.qpos, self.d.qvel
        _, th, _ = attitude(q[3:7])
        pos, vel = [float(q[0]), float(q[2]), th], [float(v[0]), float(v[2]), -float(v[4])]
        for pair in range(2):
            legs = [i for i, p in enumerate(self.pair) if p == pair]
            for src, out, at in ((q, pos, self.hip_q), (v, vel, self.hip_v)):
                out += [
                    float(np.mean([src[at[i]] for i in legs])),
                    float(np.mean([src[at[i] + 1] for i in legs])),
                ]
        first = tuple(self.pair.index(p) for p in range(2))
        return pos, vel, first  # type: ignore[return-value]

    def vz(self) -> float:
        return float(self.d.qvel[2]) - 0.5 * self.g * self.dt

    def apex(self) -> np.ndarray:
        """The flight's apex (dimensionless): height, pitch, speed along the heading, pitch
        rate, extrapolated ballistically from now."""
        q, v = self.d.qpos, self.d.qvel
        _, th, yaw = attitude(q[3:7])
        vz = self.vz()
        y = q[2] + vz * vz / (2.0 * self.g)
        thd = -float(v[4])
        forward = float(v[0]) * math.cos(yaw) + float(v[1]) * math.sin(yaw)
        return np.array([y / self.l0, th + thd * vz / self.g, forward / self.vs, thd * self.ts])

    def lateral(self) -> tuple[float, float, float]:
        """(roll rad, yaw rad, lateral position m) now."""
        roll, _, yaw = attitude(self.d.qpos[3:7])
        return roll, yaw, float(self.d.qpos[1])

    def fallen(self) -> str:
        q = self.d.qpos
        roll, th, _ = attitude(q[3:7])
        if q[2] < 0.4 * self.l0:
            return f"the body fell: height {q[2] / self.l0:.3g} l0"
        if abs(th) > 1.0 or abs(roll) > 1.0:
            return (
                f"the body tipped over: pitch {math.degrees(th):.3g} deg, roll "
                f"{math.degrees(roll):.3g} deg"
            )
        low = max(abs(h) for h in self.hx) * abs(math.sin(th))
        low += max(abs(h) for h in self.hy) * abs(math.sin(roll))
        if q[2] - low < 0.05 * self.l0:
            return "the body hit the ground"
        return ""


def _ground_heights(model, legs) -> tuple[float, ...]:
    """Each leg's ground height (m): the plane its toe's contact pair is on (the floor at 0, or
    mjcf.add_step's raised one)."""
    heights = []
    for n in legs:
        p = model.pair(f"ground_{n}").id
        plane = [
            int(g) for g in (model.pair_geom1[p], model.pair_geom2[p]) if model.geom_type[g] == 0
        ]  # mjGEOM_PLANE
        heights.append(float(model.geom_pos[plane[0], 2]))
    return tuple(heights)


class Reader3D:
    """The runner's view of the 3-D robot's state as Python floats (run.py's PlanarReader's
    interface): the sagittal state, each leg's hip angle, speed and slide, toe heights."""

    def __init__(self, machine: Machine3D):
        self.q, self.v, self.qacc = machine.d.qpos, machine.d.qvel, machine.d.qacc
        self.hip_q, self.hip_v = machine.hip_q, machine.hip_v
        self.hx, self.hy = machine.hx, machine.hy
        self.lc0, self.rho = machine.l_center, machine.rho
        self.n = len(machine.legs)
        self.row = (0.0, 0.0, 1.0)  # the rotation's z row (R_zx, R_zy, R_zz)
        self.omega = (0.0, 0.0, 0.0)
        self.ground = machine.ground  # each toe's ground height (mjcf.add_step's step)

    def read(self):
        """(y, vz, theta, thetadot, phi, w, s) now; phi, w, s per leg."""
        q, v = self.q.tolist(), self.v.tolist()
        qw, qx, qy, qz = q[3:7]
        r_zx = 2.0 * (qx * qz - qw * qy)
        self.row = (r_zx, 2.0 * (qy * qz + qw * qx), 1.0 - 2.0 * (qx * qx + qy * qy))
        self.omega = (v[3], v[4], v[5])
        th = math.asin(max(-1.0, min(1.0, r_zx)))
        phi = [q[a] for a in self.hip_q]
        slide = [q[a + 1] for a in self.hip_q]  # each leg's slide follows its hip
        return q[2], v[2], th, -v[4], phi, [v[a] for a in self.hip_v], slide

    def heights(self, y, th, phi, s):
        """Each toe's lowest point above its ground (< 0: penetrating)."""
        r_zx, r_zy, r_zz = self.row
        lc0, rho, hx, hy, ground = self.lc0, self.rho, self.hx, self.hy, self.ground
        sin, cos = math.sin, math.cos
        return [
            y
            + r_zx * hx[i]
            + r_zy * hy[i]
            + (lc0 + s[i]) * (r_zx * sin(phi[i]) - r_zz * cos(phi[i]))
            - rho
            - ground[i]
            for i in range(self.n)
        ]

    def hip_height(self, i, y, st):
        r_zx, r_zy, _ = self.row
        return y + r_zx * self.hx[i] + r_zy * self.hy[i]

    def hip_climb(self, i, vz, ct, thd):
        """Hip i's vertical speed given the torso's vz: vz + R_z . (omega x r_hip)."""
        r_zx, r_zy, r_zz = self.row
        wx, wy, wz = self.omega
        hx, hy = self.hx[i], self.hy[i]
        return vz - r_zx * wz * hy + r_zy * wz * hx + r_zz * (wx * hy - wy * hx)

    def yaw(self):
        """(yaw, world yaw rate) now (the last read's rotation row and angular velocity)."""
        qw, qx, qy, qz = self.q[3:7].tolist()
        yaw = math.atan2(2.0 * (qx * qy + qw * qz), 1.0 - 2.0 * (qy * qy + qz * qz))
        r_zx, r_zy, r_zz = self.row
        wx, wy, wz = self.omega
        return yaw, r_zx * wx + r_zy * wy + r_zz * wz

    def roll(self):
        """(roll, body roll rate) now (the last read's rotation row and angular velocity)."""
        _, r_zy, r_zz = self.row
        return math.atan2(r_zy, r_zz), self.omega[0]

    def acceleration(self):
        """(xdd, zdd, thetadd) of the torso (world x and z, pitch)."""
        qa = self.qacc.tolist()
        return qa[0], qa[2], -qa[4]


def snapshot_from_planar(planar, snapshot: dict, machine: Machine3D) -> dict:
    """A planar run's snapshot (run.Run.snapshot) as the 3-D robot's: each pair's legs in the
    virtual leg's state, the servos and contact states copied per leg; no lateral motion."""
    mj = machine.mujoco
    mj.mj_setState(planar.m, planar.d, snapshot["state"], mj.mjtState.mjSTATE_INTEGRATION)
    pq, pv, pw = planar.d.qpos, planar.d.qvel, planar.d.qacc_warmstart
    m, d = machine.m, machine.d
    mj.mj_resetData(m, d)
    d.time = planar.d.time
    for target, src in ((d.qpos, pq), (d.qvel, pv), (d.qacc_warmstart, pw)):
        pose = target is d.qpos
        target[0], target[2] = src[0], src[1]
        if pose:
            target[3:7] = pitch_quaternion(float(src[2]))
        else:
            target[4] = -src[2]
        hips = machine.hip_q if pose else machine.hip_v
        for i, p in enumerate(machine.pair):  # a leg's slide follows its hip
            target[hips[i]] = src[3 + 2 * p]
            target[hips[i] + 1] = src[4 + 2 * p]
    mj.mj_forward(m, d)
    state = _state(machine)
    per_leg = [snapshot[k] for k in ("stance", "loaded", "armed", "ballistic")]
    stance, loaded, armed, ballistic = ([v[p] for p in machine.pair] for v in per_leg)
    return {
        "state": state,
        "pair_margin": np.array([snapshot["pair_margin"][p] for p in machine.pair]),
        "stance": tuple(stance),
        "loaded": tuple(loaded),
        "armed": tuple(armed),
        "ballistic": tuple(ballistic),
        "servos": [dict(snapshot["servos"][p]) for p in machine.pair],  # the motion only: run
        # sets each servo's inertia and gains from its own leg
        "acceleration": tuple(snapshot["acceleration"]),
    }


def _state(machine: Machine3D) -> np.ndarray:
    mj = machine.mujoco
    state = np.empty(mj.mj_stateSize(machine.m, mj.mjtState.mjSTATE_INTEGRATION))
    mj.mj_getState(machine.m, machine.d, state, mj.mjtState.mjSTATE_INTEGRATION)
    return state


def perturbed(
    machine: Machine3D,
    snapshot: dict,
    *,
    roll: float = 0.0,
    yaw_rate: float = 0.0,
    lateral_speed: float = 0.0,
) -> dict:
    """A 3-D snapshot with the torso rolled by ``roll`` (deg, about its own x axis), turning at
    ``yaw_rate`` (rad/s, about its z axis) and pushed sideways at ``lateral_speed`` (m/s)."""
    mj, m, d = machine.mujoco, machine.m, machine.d
    mj.mj_setState(m, d, snapshot["state"], mj.mjtState.mjSTATE_INTEGRATION)
    if roll:
        half = 0.5 * math.radians(roll)
        mj.mju_mulQuat(
            d.qpos[3:7], d.qpos[3:7].copy(), np.array([math.cos(half), math.sin(half), 0.0, 0.0])
        )
    d.qvel[5] += yaw_rate
    d.qvel[1] += lateral_speed
    mj.mj_forward(m, d)
    return {**snapshot, "state": _state(machine)}


class RollLaw:
    """The 3-D robot's roll law on its abduction drives (robot3d.xml with ``abduction``): in
    stance the legs on the ground share the moment -(stiffness roll + damping roll rate) on the
    torso (the abduction hinge is between torso and thigh: the torso gets minus the drive's
    torque); in flight each abduction hinge is held at 0 by a PD (swing_stiffness, swing_damping),
    every torque clipped at the drive's peak."""

    def __init__(
        self,
        machine: Machine3D,
        stiffness: float,
        damping: float,
        swing_stiffness: float,
        swing_damping: float,
        peak: float,
    ):
        m = machine.m
        self.d = machine.d
        joints = [m.joint(f"abd_{n}") for n in machine.legs]
        self.q_adr = [int(j.qposadr[0]) for j in joints]
        self.v_adr = [int(j.dofadr[0]) for j in joints]
        self.act = [m.actuator(f"abd_{n}").id for n in machine.legs]
        self.gear = [float(m.actuator_gear[a, 0]) for a in self.act]
        self.k, self.b, self.ks, self.bs, self.peak = (
            stiffness,
            damping,
            swing_stiffness,
            swing_damping,
            peak,
        )

    def __call__(self, stance) -> None:
        q, v, ctrl = self.d.qpos, self.d.qvel, self.d.ctrl
        qw, qx, qy, qz = q[3:7].tolist()
        roll = math.atan2(2.0 * (qy * qz + qw * qx), 1.0 - 2.0 * (qx * qx + qy * qy))
        moment = self.k * roll + self.b * float(v[3])
        on_ground = sum(1 for s in stance if s)
        for i, a in enumerate(self.act):
            if stance[i]:
                tau = moment / on_ground
            else:
                tau = -self.ks * float(q[self.q_adr[i]]) - self.bs * float(v[self.v_adr[i]])
            ctrl[a] = min(max(tau, -self.peak), self.peak) / self.gear[i]
