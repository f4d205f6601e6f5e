"""The physical robot's strides in MuJoCo, apex to apex (model.py has the model's conventions and
the template's passive limit).

:func:`run`, the physical robot: no resets; the legs have their mass, the hips their motors. In
flight the swing servo (SwingServo, FlightServo.PROFILE, the default) swings each leg from its
liftoff hip angle to the commanded touchdown's on the design's minimum-jerk profile over the
predicted swing time: the touchdown time and the body's pitch then are the nominal swing's
(Timing) until the flight to that touchdown is ballistic (after the other leg's liftoff), then
the ballistic prediction, re-aimed every step; ``FlightServo.HOLD`` is the stiff servo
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
import time
from dataclasses import dataclass, field
from enum import StrEnum
from types import SimpleNamespace
from typing import Protocol

import numpy as np

from ..errors import check_member
from ..robot._servo import switch_blend
from ..robot.description import HipLimits
from ..robot.machine import (
    ACCELERATION_FILTER,
    CLEARANCE_ANGLE,
    COMPRESSED,
    EXTENDED,
)
from .model import CLEARED, Machine, swing_inertia
from .model3d import Machine3D
from .servo import SwingServo, Timing
from .state import apex_state, swing_servos
from .toe import toe_pins


class StrideLaw(Protocol):
    """What ``quadbound.control.stride_controller`` provides (see verify.py): ``inputs`` of the
    apex at every apex. A full-state law (robot.full_state.FullStateLaw) declares ``full_state
    = True`` and provides ``inputs_from_state(s)`` instead, s the compiled model's apex state
    (N_S, machine/state.py) read from the run at each apex (the 3-D robot's planar view's);
    the profile swing only. Its run starts (``resume`` None) with the legs placed at its
    nominal inputs' angles, then takes its inputs from that start's state."""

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


@dataclass(frozen=True)
class YawLaw:
    """The 3-D robot's yaw law: in stance, each pair's torque split between its left and
    right legs, +delta on the left, -delta on the right (per leg, N m): a hip torque on a leg
    in stance pushes its toe along x and the ground the hip back, so the split is a yaw moment
    of about delta w / l on the body (w the hip width, l the leg). delta = -(rate_gain r +
    angle_gain (psi - psi_0)), r the world yaw rate, psi the yaw, psi_0 the run's first."""

    rate_gain: float  # N m per rad/s
    angle_gain: float  # N m per rad

    def delta(self, yaw: float, yaw_rate: float) -> float:
        return -(self.rate_gain * yaw_rate + self.angle_gain * yaw)


@dataclass(frozen=True)
class HipRollLaw:
    """The 3-D robot's roll law on its hip pitch motors (no abduction): while both legs of a
    pair are in stance, their torques split +delta left, -delta right on top of the yaw law's.
    A hip torque tau on a stance leg at hip angle phi takes -tau sin(phi) / l of vertical
    ground force through the leg, so the split is a roll moment M = -2 w delta sin(phi) / l on
    the body (w the hip's lateral offset); delta asks for M = -(k roll + b roll rate), its
    1 / sin(phi) regularised by ``leg_angle`` (rad) near the vertical leg, and is held within
    the torque both legs have left below ``peak`` (the pair's sum, the sagittal law's, kept)."""

    k: float  # N m per rad
    b: float  # N m per rad/s
    lever: float  # 2 w / l (w the hip offset, l the leg)
    leg_angle: float  # rad
    peak: float  # N m

    def delta(self, roll: float, roll_rate: float, phi: float, room: float) -> float:
        moment = -(self.k * roll + self.b * roll_rate)
        s = math.sin(phi)
        d = -moment * s / (self.lever * (s * s + self.leg_angle * self.leg_angle))
        return min(max(d, -room), room)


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
    torque: list = field(default_factory=list)  # (back, front) N m per physical hip, applied
    torque_commanded: list = field(default_factory=list)  # (back, front) N m, before the clip
    speed: list = field(default_factory=list)  # (back, front) rad/s
    stance: list = field(default_factory=list)
    frames: list = field(default_factory=list)  # (t, qpos) for drawing
    lateral: list = field(default_factory=list)  # 3-D: (roll, yaw, lateral m) per sample
    reference: list = field(default_factory=list)  # (ref_b, ref_f, phi_b, phi_f) swing servo
    events: list = field(default_factory=list)  # (leg, "touchdown" | "liftoff", t, theta)
    snapshot: dict | None = None  # the state at the last apex (run's ``resume``)
    pins: object = None  # the toes' pins (toe.ToePins: their events and friction ratios)
    hip: dict = field(default_factory=dict)  # every step's hip statistics (:func:`_hip_stats`)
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
        skip = ("frames", "snapshot", "pins")
        return {
            k: np.asarray(v).tolist() if isinstance(v, list) else v
            for k, v in vars(self).items()
            if k not in skip
        }


def _recording(**values) -> SimpleNamespace:
    """A run's record as it fills: Run's fields as mutable attributes."""
    return SimpleNamespace(**{**vars(Run()), **values})


SERVO_BANDWIDTH = 120.0  # omega_n of the flight servo x the stride time (outer loop 2 T / 120)


class FlightServo(StrEnum):
    """The hip servo in flight (:func:`run`'s ``swing``): ``PROFILE``, SwingServo's swing on the
    design's minimum-jerk profile with feedforward; ``HOLD``, a stiff servo holding the leg's
    absolute touchdown angle through the flight (its speed capped at 0.95 of the limit)."""

    PROFILE = "profile"
    HOLD = "hold"


def run(
    machine: Machine | Machine3D,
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
    swing: FlightServo | str = FlightServo.PROFILE,
    swing_frequency: float | None = None,
    timing: Timing | None = None,
    resume: dict | None = None,
    roll_law=None,
    yaw_law: YawLaw | None = None,
    hip_roll_law: HipRollLaw | None = None,
) -> Run:
    """``strides`` strides of the physical robot under ``law`` (module docstring).

    ``swing``: the flight servo, a FlightServo or its name. ``timing``: the nominal swing
    (default: 0.6 of the stride, level body). ``resume``: a snapshot (``Run.snapshot`` of an
    earlier run, taken at its last apex) to start from, the torso's apex then overwritten with
    ``first_apex`` when given; the legs, contacts and servos continue as they were. The toes are
    held by Coulomb's law with a hard stick (toe.py) where the model has the pins (robot.xml and
    robot3d.xml do), else by MuJoCo's own contact friction. ``roll_law``: called with the legs'
    stance flags before every step (the 3-D robot's abduction drives, model3d.RollLaw);
    ``yaw_law``: the 3-D robot's left-right split of the stance torque (YawLaw);
    ``hip_roll_law``: its roll law on the same split (HipRollLaw), for the pairs whose both
    legs are in stance.
    """

    swing = check_member("swing", swing, FlightServo)
    mj, m, d = machine.mujoco, machine.m, machine.d
    t0, c0 = time.perf_counter(), time.process_time()
    T = stride_time if stride_time is not None else 3.0  # dimensionless, a guess
    ts = machine.ts
    if timing is None:
        timing = Timing((0.6 * T * ts,) * 2, (0.0, 0.0), (0.25 * T * ts, 0.5 * T * ts))
    pair = machine.pair  # each leg's pair: the law's inputs are per pair (back, front)
    legs = range(len(pair))
    servos = swing_servos(machine, stride_time, swing_frequency)
    stance = [False for _ in legs]
    loaded = [False for _ in legs]
    armed = [True for _ in legs]
    ballistic = [True for _ in legs]
    profile = swing is FlightServo.PROFILE
    full = _full_state(law, machine, profile)
    if resume is None:
        apex = np.asarray(law.nominal_apex if first_apex is None else first_apex, dtype=float)
        # a full-state law's legs start at its nominal angles (its inputs need the state)
        u = np.asarray(law.nominal_inputs if full else law.inputs(apex), dtype=float)
        if profile:  # the legs at their touchdown hip angles (the swing's end), at rest
            machine.set_apex(apex, u[:2], [u[i] - timing.theta_touchdown[i] for i in range(2)])
        else:
            machine.set_apex(apex, u[:2])
        m.pair_margin[:] = 0.0
        for i, (sv, phi) in enumerate(zip(servos, machine.hip_angles(), strict=True)):
            p = pair[i]  # a swing from the start, ending at the touchdown
            sv.start(
                0.0,
                phi,
                float(timing.apex_to_touchdown[p]),
                float(u[p]) - float(timing.theta_touchdown[p]),
            )
    else:
        mj.mj_setState(m, d, resume["state"], mj.mjtState.mjSTATE_INTEGRATION)
        m.pair_margin[:] = resume["pair_margin"]
        stance, loaded, armed, ballistic = (
            list(resume[k]) for k in ("stance", "loaded", "armed", "ballistic")
        )
        for sv, st in zip(servos, resume["servos"], strict=True):
            for k in SwingServo.MOTION:  # the leg's inertia and gains are its own
                setattr(sv, k, st[k])
        if first_apex is not None:
            machine.overwrite_apex(first_apex)
        mj.mj_forward(m, d)
        apex = machine.apex()
        if not full:
            u = np.asarray(law.inputs(apex), dtype=float)
    out = _recording(apexes=[apex.copy()], apex_times=[float(d.time)])
    energy_scale = machine.mass * machine.g * machine.l0
    wn = servo_frequency or SERVO_BANDWIDTH / (T * ts)  # rad/s, the "hold" servo
    kd = 2.0 * swing_inertia(machine) * wn
    ratio = wn / 2.0  # kp / kd
    omega_cap = 0.95 * limits.speed
    gear = machine.gear.tolist()
    had_stance = [False, False]  # per pair
    rising = resume is not None
    extended = EXTENDED * machine.l0
    compressed = COMPRESSED * machine.l0
    work = pos_work = 0.0
    frame_dt = 1.0 / frame_rate
    next_frame = float(d.time)
    max_steps = int((strides + 1) * 3.0 * T * ts / machine.dt) + 1000
    last_apex_t = float(d.time)
    dt = machine.dt
    q = d.qpos
    # the loop works on Python floats (numpy scalars cost ~5x more per operation)
    state = machine.reader()
    lc0, rho = machine.l_center, machine.rho
    grav = machine.g
    half_gdt = 0.5 * grav * dt
    share = 2.0 / len(pair)  # a leg's share of its pair's stance torque (1 for a virtual leg)
    per_hip = 1.0 / machine.hips_per_leg  # a leg's torque per physical hip
    sign = [float(torque_sign[p]) for p in pair]
    stuck_after = 3.0 * T * ts
    ctrl = d.ctrl
    sin, cos, sqrt = math.sin, math.cos, math.sqrt
    pair_margin = m.pair_margin
    t_sw = tuple(float(timing.swing_time[p]) for p in pair)
    th_nom = tuple(float(timing.theta_touchdown[p]) for p in pair)
    others = [[j for j in legs if pair[j] != pair[i]] for i in legs]  # the other pair's legs
    events = out.events
    lateral = out.lateral if machine.kind == "3d" else None
    side = [math.copysign(1.0, h) for h in getattr(machine, "hy", [0.0 for _ in legs])]
    if yaw_law is not None:
        yaw_start = state.yaw()[0]
    mates = [[j for j in legs if pair[j] == pair[i]] for i in legs]  # each leg's pair's legs

    clip = limits.clip  # the drive's torque-speed line and peak (robot.description.HipLimits)
    acc_f = [0.0, -grav, 0.0] if resume is None else list(resume["acceleration"])
    if full:
        u = _inputs_from_state(law, machine, stance, loaded, armed, ballistic, servos, acc_f)
    cmd, ut = (float(u[0]), float(u[1])), float(u[2])  # each pair's touchdown angle, torque
    torques = [0.0 for _ in legs]
    smooth = min(dt / ACCELERATION_FILTER, 1.0)
    y, vz, th, thd, phi, w, s = state.read()
    # every step's hip statistics per leg: the steps the drive's limits clipped, the commanded
    # torque's peak and sum of squares, the applied torque's, the speed's
    sat = [0 for _ in legs]
    cmd_peak, cmd_sq, app_sq = ([0.0 for _ in legs] for _ in range(3))
    app_peak, spd_peak, spd_sq = ([0.0 for _ in legs] for _ in range(3))
    pins = toe_pins(machine)
    for n in range(max_steps):  # the state read after each step serves the next one
        t_now = d.time
        if profile and not all(stance):
            # the body's accelerations, low-passed (a touchdown's impact lasts a few steps)
            qa = state.acceleration()
            acc_f[0] += (qa[0] - acc_f[0]) * smooth
            acc_f[1] += (qa[1] - acc_f[1]) * smooth
            acc_f[2] += (qa[2] - acc_f[2]) * smooth
            xdd, zdd, thdd = acc_f
            st, ct = sin(th), cos(th)
            flying = not any(stance)
            for i in legs:
                if stance[i]:
                    torques[i] = 0.0
                    continue
                sv = servos[i]
                aim = cmd[pair[i]]
                land = math.inf
                if flying and ballistic[i]:  # the flight to this toe's touchdown is ballistic
                    c = state.hip_height(i, y, st) - lc0 * cos(aim) - rho
                    if c > 0.0:  # else the toe is below the ground there now: no estimate
                        b = state.hip_climb(i, vz - half_gdt, ct, thd)
                        land = (b + sqrt(b * b + 2.0 * grav * c)) / grav
                sv.t_td, th_td = sv.t_nominal, th_nom[i]
                if land < math.inf:  # the prediction blended in since the switch
                    b = switch_blend(t_now, sv.t_switch, t_now + land)
                    sv.t_td += b * (t_now + land - sv.t_td)
                    th_td += b * (th + thd * land - th_td)
                sv.phi_td = aim - th_td
                gam = phi[i] + th
                h = machine.hx[i]
                ax = xdd - thdd * h * st - thd * thd * h * ct
                az = zdd + thdd * h * ct - thd * thd * h * st
                torques[i] = sv.torque(t_now, dt, phi[i], w[i], gam, thdd, ax, az, grav)
        commanded = []  # the servo's or the law's, before the drive's limits
        split = 0.0
        if yaw_law is not None and any(stance):
            yaw, yaw_rate = state.yaw()
            split = yaw_law.delta(yaw - yaw_start, yaw_rate)
        base = [
            (sign[i] * ut * energy_scale * share if hip_torque_on else 0.0) + side[i] * split
            for i in legs
        ]
        rolling = [0.0 for _ in legs]
        if hip_roll_law is not None and any(stance):
            rolling = _roll_split(hip_roll_law, state, stance, mates, phi, base)
        for i in legs:
            if stance[i]:
                c_i = base[i] + side[i] * rolling[i]
            elif profile:
                c_i = torques[i]
            else:
                aim = cmd[pair[i]]
                c_i = kd * (
                    min(max(ratio * (aim - th - phi[i]) - thd, -omega_cap), omega_cap) - w[i]
                )
            commanded.append(c_i)
            t_i = clip(c_i, w[i])
            torques[i] = t_i
            if t_i != c_i:
                sat[i] += 1
            a_c, a_t = abs(c_i), abs(t_i)
            if a_c > cmd_peak[i]:
                cmd_peak[i] = a_c
            cmd_sq[i] += c_i * c_i
            if a_t > app_peak[i]:
                app_peak[i] = a_t
            ctrl[i] = t_i / gear[i]
        if roll_law is not None:
            roll_law(stance)
        mj.mj_step(m, d)
        y, vz, th, thd, phi, w, s = state.read()
        pw = [torques[i] * w[i] * dt for i in legs]
        for i in legs:
            t_i, w_i = torques[i], w[i]
            app_sq[i] += t_i * t_i
            spd_sq[i] += w_i * w_i
            if abs(w_i) > spd_peak[i]:
                spd_peak[i] = abs(w_i)
        work += sum(pw)
        pos_work += sum(max(p_i, 0.0) for p_i in pw)
        heights = state.heights(y, th, phi, s)
        for i in legs:
            h_toe = heights[i]
            if not armed[i]:
                if h_toe > 0.0 and abs(phi[i] + th - cmd[pair[i]]) < clearance_angle:
                    armed[i] = True
                    pair_margin[i] = 0.0
            elif not stance[i]:
                if h_toe < 0.0:
                    stance[i] = had_stance[pair[i]] = True
                    loaded[i] = False
                    rising = False
                    events.append((i, "touchdown", d.time, th))
            elif not loaded[i]:
                loaded[i] = s[i] < compressed
            elif h_toe > 0.0 and s[i] > extended:
                # liftoff: off the ground with the leg back at rest length after it was loaded
                # (a toe bouncing off the ground at touchdown is still in stance)
                stance[i] = False
                armed[i] = False  # toe clearance in the swing (module docstring)
                pair_margin[i] = CLEARED
                servos[i].start(d.time, phi[i], d.time + t_sw[i], cmd[pair[i]] - th_nom[i], w[i])
                ballistic[i] = False  # the other pair's stance comes first (a bound)
                for j in others[i]:  # the other pair's touchdown is next: a ballistic flight
                    ballistic[j] = True
                    servos[j].t_switch = d.time
                events.append((i, "liftoff", d.time, th))
        if pins is not None:
            pins.update(stance)
        flying = not any(stance)
        vz_now = vz - half_gdt
        if flying and vz_now > 0.0:
            rising = True
        if n % record_every == 0:
            out.t.append(d.time)
            out.torque.append(tuple(per_hip * t_i for t_i in torques))
            out.torque_commanded.append(tuple(per_hip * c_i for c_i in commanded))
            out.speed.append(tuple(w))
            out.stance.append(tuple(stance))
            out.reference.append((*(sv.ref for sv in servos), *phi))
            if lateral is not None:
                lateral.append(machine.lateral())
            reason = machine.fallen()
            if reason:
                out.fell, out.reason = True, reason
                break
        if d.time >= next_frame:
            out.frames.append((d.time, q.copy()))
            next_frame += frame_dt
        if flying and rising and had_stance[0] and had_stance[1] and vz_now < 0.0:
            a = machine.apex()
            out.apexes.append(a)
            out.inputs.append(np.array([cmd[0], cmd[1], ut]))
            out.apex_times.append(d.time)
            out.work.append(work)
            out.positive_work.append(pos_work)
            work = pos_work = 0.0
            had_stance = [False, False]
            last_apex_t = d.time
            if len(out.apexes) - 1 >= strides:  # the strides done
                out.snapshot = _snapshot(machine, stance, loaded, armed, ballistic, servos, acc_f)
                break
            if full:
                u = _inputs_from_state(
                    law, machine, stance, loaded, armed, ballistic, servos, acc_f
                )
            else:
                u = np.asarray(law.inputs(a), dtype=float)
            if not np.all(np.isfinite(u)):
                out.fell, out.reason = True, f"the stride law returned {u} at apex {a}"
                break
            cmd, ut = (float(u[0]), float(u[1])), float(u[2])
        if d.time - last_apex_t > stuck_after:
            out.fell, out.reason = True, "no apex within three stride times (stuck or hopping)"
            break
    else:
        out.fell, out.reason = True, "step budget exhausted"
    out.steps = n + 1
    out.pins = pins
    if pins is not None:
        pins.close()
    out.hip = _hip_stats(
        out.steps, per_hip, sat, cmd_peak, cmd_sq, app_peak, app_sq, spd_peak, spd_sq
    )
    out.frames.append((d.time, q.copy()))
    out.wall_time = time.perf_counter() - t0
    out.cpu_time = time.process_time() - c0
    return Run(**vars(out))


def _roll_split(law: HipRollLaw, state, stance, mates, phi, base) -> list[float]:
    """Each leg's roll split now (HipRollLaw.delta): its pair's, 0 but where the pair's legs are
    all in stance."""
    roll, rate = state.roll()
    out = []
    for pair_legs in mates:
        if not all(stance[j] for j in pair_legs):
            out.append(0.0)
            continue
        room = max(law.peak - max(abs(base[j]) for j in pair_legs), 0.0)
        mean_phi = sum(phi[j] for j in pair_legs) / len(pair_legs)
        out.append(law.delta(roll, rate, mean_phi, room))
    return out


def _full_state(law, machine, profile: bool) -> bool:
    """Whether ``law`` is a full-state law (StrideLaw), refused but for the profile swing (the
    compiled model's state and servo; the 3-D robot's state is its planar view's)."""
    if not getattr(law, "full_state", False):
        return False
    if not profile:
        raise ValueError(
            'a full-state law (full_state = True) with swing = "hold": it needs '
            "the profile swing (the compiled model's servo is in its state)"
        )
    return True


def _inputs_from_state(law, machine, stance, loaded, armed, ballistic, servos, acc_f):
    """The full-state law's inputs at the apex now: its state as state_from_snapshot would read
    the run's snapshot here (read from MuJoCo's data, not copied); the 3-D robot's is the
    planar robot's it stands for (Machine3D.planar_view: each pair's legs averaged, the first
    leg's flags and servo)."""
    d = machine.d
    motion = [{k: getattr(sv, k) for k in SwingServo.MOTION} for sv in servos]
    qpos, qvel, flags = d.qpos, d.qvel, [stance, loaded, armed, ballistic, motion]
    if machine.kind == "3d":
        qpos, qvel, first = machine.planar_view()
        flags = [[f[i] for i in first] for f in flags]
    s = apex_state(machine, float(d.time), qpos, qvel, *flags, acc_f)
    return np.asarray(law.inputs_from_state(s), dtype=float)


def _hip_stats(steps, per_hip, sat, cmd_peak, cmd_sq, app_peak, app_sq, spd_peak, spd_sq) -> dict:
    """Per leg, per PHYSICAL hip (``per_hip`` of the leg's torque: 1/2 for a virtual leg), over
    every step of the run: ``saturated_fraction`` (the
    share of steps at which the drive's limits clipped the commanded torque), the commanded
    torque's peak and RMS, the applied torque's RMS (N m), the speed's peak and RMS (rad/s)."""
    n = max(steps, 1)
    return {
        "steps": steps,
        "saturated_fraction": [s / n for s in sat],
        "torque_commanded_peak": [per_hip * a for a in cmd_peak],
        "torque_commanded_rms": [per_hip * math.sqrt(a / n) for a in cmd_sq],
        "torque_applied_peak": [per_hip * a for a in app_peak],
        "torque_applied_rms": [per_hip * math.sqrt(a / n) for a in app_sq],
        "speed_peak": list(spd_peak),
        "speed_rms": [math.sqrt(a / n) for a in spd_sq],
    }


def _snapshot(
    machine: Machine | Machine3D, stance, loaded, armed, ballistic, servos, acceleration
) -> dict:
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
