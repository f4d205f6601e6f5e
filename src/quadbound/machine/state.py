"""The planar robot's apex in MuJoCo (run.py's ``resume`` snapshot) and the compiled model's
apex state (robot/dynamics.py, a vector of lay.N_S) as one another.

The map, entry by entry (l0, g, t_s = sqrt(l0 / g), v_s = sqrt(g l0): the compiled model's
units; qpos, qvel robot.xml's, mjcf.py; both have theta > 0 nose up, phi = gamma - theta and the
slide l = l0 + s, so no offsets and no signs):

=====================  =========================================================================
s[0:7] qpos            (x / l0, z / l0, theta, phi_b, s_b / l0, phi_f, s_f / l0)
s[7:14] qvel           (xdot, zdot, slides') / v_s, (thetadot, phi') t_s; MuJoCo's stored zdot is
                       half a step old: + g dt / 2 (model.py's Timing)
s[Y_SV + i]            SwingServo.s, the swing's progress
s[Y_AF:+3]             the snapshot's ``acceleration`` (run.py's low-passed torso acceleration)
                       (xdd / g, zdd / g, thetadd t_s^2)
s[S_PHILO + i]         SwingServo.phi_lo (rad)
s[S_TNOM + i]          (SwingServo.t_nominal - t) / t_s, t the apex's time
s[S_CARRY + i]         SwingServo.carry (rad: the liftoff speed x the nominal swing time)
s[S_SWITCH + i]        (SwingServo.t_switch - t) / t_s: when its flight turned ballistic
M_GROUND, M_RST        0: the toes off the ground, no stance (at an apex; the snapshot's
                       ``stance``)
M_LOCK                 the foot on its slide limit: MuJoCo's s >= -LOCKED l0 (its soft limit
                       lets the foot in by ~1e-6 l0; the compiled rigid one holds it at s = 0
                       with s' = 0, so a MuJoCo foot in it reads as s = 0, s' = 0)
M_LOADED, M_ARMED,     the snapshot's ``loaded``, ``armed``, ``ballistic``; ``pair_margin`` is
M_BALL                 0 armed, CLEARED not
M_HAD, M_SLIP          0 (the apex resets the stance history; no slip in flight)
M_RISING               1 (run.py resumes rising; the compiled apex needs it)
=====================  =========================================================================

SwingServo's other entries are not in the compiled state: t_td, phi_td, ref and ref_speed are
recomputed at every step of the swing (run.py, from the law's touchdown angle and the torso's
ballistic flight) before they are used; t_lo is never read (NaN from a compiled state); the
servos' inertia and gains are the leg's and the stride time's (:func:`swing_servos`).

The apex: run.py's snapshot is taken at the first step after the torso's vertical speed fell
through zero, tau = -vz / g after the apex (vz = qvel_z - g dt / 2, tau < a step). The state
read from it is the apex's: the torso's height and pitch extrapolated as Machine.apex does
(the ballistic flight), every other position back along its velocity (q - qdot tau), the
servos' progress back at its rate, their nominal touchdowns counted from the apex; the
velocities and the filtered acceleration as they are (their change in tau is of order dt).
A state written as a snapshot is at its apex (tau = 0): the round trip is the identity but
for a foot at its slide limit (s = 0, s' = 0) the compiled state had unlocked, which reads back
locked (the compiled model releases a limit that would pull at once, so both give one stride).
"""

from __future__ import annotations

import math

import numpy as np

from ..robot import _layout as lay
from ..robot.machine import SWING_BANDWIDTH
from .model import CLEARED, HIPS, LEGS, TH, Machine, X, Z, leg_parts
from .servo import SwingServo

LOCKED = 1e-9  # of l0: a foot within this of its slide limit (or in it) is on it
APEX_STEPS = 4  # a snapshot's torso is within this many steps' g dt of zero vertical speed


def swing_servos(
    machine, stride_time: float | None = None, swing_frequency: float | None = None
) -> list[SwingServo]:
    """run.py's swing servos of ``machine``'s legs (at rest, before their first swing): the
    leg's inertia, armature and moment, omega_n = ``swing_frequency`` (rad/s) or
    SWING_BANDWIDTH / (stride_time t_s), the stride time dimensionless (default 3)."""
    T = stride_time if stride_time is not None else 3.0
    omega = swing_frequency or SWING_BANDWIDTH / (T * machine.ts)
    inertia, armature, moment = leg_parts(machine)
    return [SwingServo(inertia, armature, moment, omega) for _ in machine.legs]


def _planar(machine) -> None:
    if getattr(machine, "kind", None) != "planar":
        raise ValueError(
            f"machine kind = {getattr(machine, 'kind', None)!r}: the compiled model's state is "
            "the planar robot's (model.Machine, kind 'planar')"
        )


def _flag(s, mode: int, i: int = 0) -> float:
    return float(s[lay.S_MODE + mode + i])


def _check_apex_state(s) -> np.ndarray:
    s = np.asarray(s, dtype=float)
    if s.shape != (lay.N_S,):
        raise ValueError(
            f"state shape = {s.shape}: it must be ({lay.N_S},), the compiled "
            "model's apex state (robot/dynamics.py)"
        )
    if not np.all(np.isfinite(s)):
        raise ValueError(f"state = {s.tolist()}: its entries must be finite")
    for name, mode in (
        ("M_GROUND", lay.M_GROUND),
        ("M_RST", lay.M_RST),
        ("M_SLIP", lay.M_SLIP),
        ("M_HAD", lay.M_HAD),
    ):
        for i in range(2):
            if _flag(s, mode, i) != 0.0:
                raise ValueError(
                    f"state[S_MODE + {name} + {i}] = {_flag(s, mode, i):g}: it must be 0 at an "
                    "apex (both toes in the air, the stance history reset)"
                )
    return s


def snapshot_from_state(
    machine: Machine,
    s,
    *,
    stride_time: float | None = None,
    swing_frequency: float | None = None,
    time: float = 0.0,
) -> dict:
    """run.py's ``resume`` snapshot (run._snapshot's dict) putting the planar ``machine`` in the
    compiled model's apex state ``s`` (module docstring) at MuJoCo time ``time`` (s); the servos'
    gains as run.py's with ``stride_time`` (dimensionless) and ``swing_frequency``. The
    machine's own data is not touched."""
    _planar(machine)
    s = _check_apex_state(s)
    mj, m = machine.mujoco, machine.m
    l0, vs, ts, g = machine.l0, machine.vs, machine.ts, machine.g
    d = mj.MjData(m)
    d.time = time
    q, v = s[0 : lay.NQ], s[lay.NQ : 2 * lay.NQ]
    d.qpos[:] = [q[0] * l0, q[1] * l0, q[2], q[3], q[4] * l0, q[5], q[6] * l0]
    d.qvel[:] = [
        v[0] * vs,
        v[1] * vs + 0.5 * g * machine.dt,
        v[2] / ts,
        v[3] / ts,
        v[4] * vs,
        v[5] / ts,
        v[6] * vs,
    ]
    state = np.empty(mj.mj_stateSize(m, mj.mjtState.mjSTATE_INTEGRATION))
    mj.mj_getState(m, d, state, mj.mjtState.mjSTATE_INTEGRATION)
    servos = swing_servos(machine, stride_time, swing_frequency)
    for i, sv in enumerate(servos):
        sv.t_lo, sv.phi_lo, sv.s = math.nan, float(s[lay.S_PHILO + i]), float(s[lay.Y_SV + i])
        sv.t_nominal = sv.t_td = time + float(s[lay.S_TNOM + i]) * ts
        sv.phi_td = math.nan
        sv.ref, sv.ref_speed = float(d.qpos[HIPS[i]]), float(d.qvel[HIPS[i]])
        sv.carry = float(s[lay.S_CARRY + i])
        sv.t_switch = time + float(s[lay.S_SWITCH + i]) * ts
    armed = tuple(_flag(s, lay.M_ARMED, i) != 0.0 for i in range(2))
    af = s[lay.Y_AF : lay.Y_AF + 3]
    return {
        "state": state,
        "pair_margin": np.array([0.0 if a else CLEARED for a in armed]),
        "stance": (False, False),
        "loaded": tuple(_flag(s, lay.M_LOADED, i) != 0.0 for i in range(2)),
        "armed": armed,
        "ballistic": tuple(_flag(s, lay.M_BALL, i) != 0.0 for i in range(2)),
        "servos": [{k: getattr(sv, k) for k in SwingServo.__slots__} for sv in servos],
        "acceleration": (float(af[0]) * g, float(af[1]) * g, float(af[2]) / (ts * ts)),
    }


def state_from_snapshot(machine: Machine, snapshot: dict) -> np.ndarray:
    """The compiled model's apex state (N_S, dimensionless; module docstring) of a run.py
    snapshot of the planar ``machine`` taken at an apex (``Run.snapshot``, or
    :func:`snapshot_from_state`'s)."""
    _planar(machine)
    mj, m = machine.mujoco, machine.m
    vec = np.asarray(snapshot["state"], dtype=float)
    size = mj.mj_stateSize(m, mj.mjtState.mjSTATE_INTEGRATION)
    if vec.shape != (size,):
        raise ValueError(
            f"snapshot['state'] shape = {vec.shape}: it must be ({size},), this "
            "machine's MuJoCo integration state"
        )
    at_q = mj.mj_stateSize(m, mj.mjtState.mjSTATE_TIME)
    at_v = mj.mj_stateSize(m, mj.mjtState.mjSTATE_TIME | mj.mjtState.mjSTATE_QPOS)
    return apex_state(
        machine,
        float(vec[0]),
        vec[at_q : at_q + m.nq],
        vec[at_v : at_v + m.nv],
        snapshot["stance"],
        snapshot["loaded"],
        snapshot["armed"],
        snapshot["ballistic"],
        snapshot["servos"],
        snapshot["acceleration"],
    )


def apex_state(
    machine: Machine, t: float, qpos, qvel, stance, loaded, armed, ballistic, servos, acceleration
) -> np.ndarray:
    """The compiled model's apex state of the planar robot at MuJoCo time ``t`` with ``qpos``,
    ``qvel``, the runner's per-leg flags and servos (mappings of SwingServo's MOTION) and its
    filtered ``acceleration`` (state_from_snapshot's; run.py's at each apex)."""
    if any(stance):
        raise ValueError(f"stance = {tuple(stance)}: an apex has both legs in the air")
    l0, vs, ts, g, dt = machine.l0, machine.vs, machine.ts, machine.g, machine.dt
    q, v = [float(a) for a in qpos], [float(a) for a in qvel]
    vz = v[Z] - 0.5 * g * dt
    if abs(vz) > APEX_STEPS * g * dt:
        raise ValueError(
            f"the torso's vertical speed = {vz:.6g} m/s: not at an apex (within "
            f"{APEX_STEPS} g dt = {APEX_STEPS * g * dt:.3g} m/s of zero)"
        )
    tau = -vz / g  # the time since the apex
    s = np.zeros(lay.N_S)
    s[0] = (q[X] - v[X] * tau) / l0
    s[1] = (q[Z] + vz * vz / (2.0 * g)) / l0  # as Machine.apex
    s[2] = q[TH] + v[TH] * vz / g
    s[lay.NQ + 0], s[lay.NQ + 2] = v[X] / vs, v[TH] * ts
    for i in range(2):
        hip, leg = HIPS[i], LEGS[i]
        s[hip] = q[hip] - v[hip] * tau
        s[lay.NQ + hip] = v[hip] * ts
        slide = q[leg] - v[leg] * tau
        if slide >= -LOCKED * l0:
            s[leg] = min(slide, 0.0) / l0
            s[lay.S_MODE + lay.M_LOCK + i] = 1.0
        else:
            s[leg], s[lay.NQ + leg] = slide / l0, v[leg] / vs
        sv = servos[i]
        progress, left = float(sv["s"]), float(sv["t_td"]) - t
        rate = (1.0 - progress) / left if (progress < 1.0 and left > 0.0) else 0.0
        s[lay.Y_SV + i] = max(progress - rate * tau, 0.0)
        s[lay.S_PHILO + i] = float(sv["phi_lo"])
        s[lay.S_TNOM + i] = (float(sv["t_nominal"]) - (t - tau)) / ts
        s[lay.S_CARRY + i] = float(sv["carry"])
        s[lay.S_SWITCH + i] = (float(sv["t_switch"]) - (t - tau)) / ts
        s[lay.S_MODE + lay.M_LOADED + i] = float(bool(loaded[i]))
        s[lay.S_MODE + lay.M_ARMED + i] = float(bool(armed[i]))
        s[lay.S_MODE + lay.M_BALL + i] = float(bool(ballistic[i]))
    s[lay.Y_AF : lay.Y_AF + 3] = (
        acceleration[0] / g,
        acceleration[1] / g,
        acceleration[2] * ts * ts,
    )
    s[lay.S_MODE + lay.M_RISING] = 1.0
    return s


__all__ = ["apex_state", "snapshot_from_state", "state_from_snapshot", "swing_servos"]
