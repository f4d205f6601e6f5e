"""The toes' Coulomb friction with a hard stick (machine/toe.py) on the planar and the 3-D
robot: a stuck toe is held along x and y (the pins' forces balance a push below the cone), a
push over the cone slides it with the kinetic friction mu f_n against its velocity, and the
planar toe's pin runs as it did before the 3-D generalisation, step for step."""

import math

import mujoco
import numpy as np
import pytest

from quadbound.machine.mjcf import PIN_REACH, mjcf_string
from quadbound.machine.model import Machine
from quadbound.machine.model3d import Machine3D
from quadbound.machine.toe import SETTLE_STEPS, ToePins, toe_pins
from quadbound.robot.build import description_of


@pytest.fixture(scope="module")
def desc():
    import json

    from .conftest import DESIGN10

    return description_of(json.loads(DESIGN10.read_text()), leg_mass=0.03)


def _machine(desc, model):
    cls = Machine if model == "planar" else Machine3D
    return cls(mujoco.MjModel.from_xml_string(mjcf_string(desc, model=model)))


def _hold_hips(machine, phi0, phi, w):
    """A PD on each hip about its starting angle (the legs as struts): its damping within the
    explicit step's limit on the hip's own inertia."""
    m, d = machine.m, machine.d
    kp = 2.0 * machine.mass * machine.g * machine.l0 / len(phi)
    for i in range(len(phi)):
        dof = int(m.jnt_dofadr[m.actuator_trnid[i, 0]])
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        kd = min(2.0 * math.sqrt(kp * machine.mass * machine.l0**2 / len(phi)),
                 0.2 * full[dof, dof] / machine.dt)  # fmt: skip
        d.ctrl[i] = (-kp * (phi[i] - phi0[i]) - kd * w[i]) / machine.gear[i]


def _stand(machine, steps, push=(0.0, 0.0), pins=None, record=None):
    """``steps`` steps standing on the ground (hips held), a horizontal ``push`` (N) on the
    torso; the pins updated after each step with stance = the toe on or in the ground."""
    reader = machine.reader()
    torso = machine.m.body("torso").id
    _, _, _, _, phi0, _, _ = reader.read()
    for _ in range(steps):
        y, vz, th, thd, phi, w, s = reader.read()
        _hold_hips(machine, phi0, phi, w)
        machine.d.xfrc_applied[torso, :2] = push
        mujoco.mj_step(machine.m, machine.d)
        y, vz, th, thd, phi, w, s = reader.read()
        stance = [h <= 0.0 for h in reader.heights(y, th, phi, s)]
        if pins is not None:
            pins.update(stance)
        if record is not None:
            record(machine, pins)


def _standing(desc, model):
    """The robot standing still on its four (two) toes, stuck: settled with its legs' damping
    raised (the design's legs bounce for seconds), then the design's damping back."""
    machine = _machine(desc, model)
    machine.set_apex((0.995, 0.0, 0.0, 0.0), (0.0, 0.0))
    m = machine.m
    slides = m.jnt_dofadr[m.jnt_type == mujoco.mjtJoint.mjJNT_SLIDE.value][-len(machine.legs) :]
    saved = m.dof_damping.copy()
    m.dof_damping[slides] *= 30.0
    pins = toe_pins(machine)
    _stand(machine, 3000, pins=pins)
    m.dof_damping[:] = saved
    assert all(pins.stuck)
    return machine, pins


def _pin_forces(pins):
    return np.array([pins._pin_force(i) for i in range(len(pins.tip))])


def test_the_3d_toes_have_two_pins_each_the_planar_one(desc):
    three, planar = _machine(desc, "3d"), _machine(desc, "planar")
    for machine, names in ((three, ("bl_x", "bl_y", "br_x", "br_y", "fl_x", "fl_y", "fr_x",
                                    "fr_y")), (planar, ("b", "f"))):  # fmt: skip
        m = machine.m
        assert [m.equality(i).name for i in range(m.neq)] == [f"pin_{n}" for n in names]
        assert not any(m.eq_active0)  # inactive in the file
        assert [m.tendon(i).name for i in range(m.ntendon)] == [f"pin_{n}" for n in names]
    pins = ToePins(three)
    assert pins.axes == 2 and len(pins.eq) == 4 and not three.m.pair_friction[:, :2].any()
    pins.close()
    assert three.m.pair_friction[:, :2].all()  # the contacts' own friction back
    assert ToePins(planar).axes == 1


def _momentum(machine):
    """The robot's horizontal linear momentum (its centre of mass's velocity times its mass)."""
    mujoco.mj_subtreeVel(machine.m, machine.d)
    return machine.mass * machine.d.subtree_linvel[machine.m.body("torso").id, :2].copy()


@pytest.mark.parametrize("angle", [0.0, 30.0, 90.0])
def test_a_stuck_3d_toe_is_held_along_x_and_y(desc, angle):
    """A push below the cone: the four toes stick and stay where they stuck, and the push and
    the pins' horizontal forces (the only horizontal forces: the contacts' friction is off) are
    the robot's rate of momentum, step by step (Newton)."""
    machine, pins = _standing(desc, "3d")
    settled = len(pins.events)
    tips0 = machine.d.site_xpos[pins.tip, :2].copy()
    a = math.radians(angle)
    size = 0.1 * pins.mu * machine.mass * machine.g
    push = np.array([size * math.cos(a), size * math.sin(a)])
    momentum, forces = [], []

    def record(machine, pins):
        momentum.append(_momentum(machine))
        forces.append(push + _pin_forces(pins).sum(axis=0))

    # (the push rolls the body a little: the y pins' squeeze, mjcf.PIN_IMPEDANCE_Y, stays a few N)
    _stand(machine, 400, push=tuple(push), pins=pins, record=record)
    assert all(pins.stuck) and len(pins.events) == settled  # no slip
    moved = np.abs(machine.d.site_xpos[pins.tip, :2] - tips0).max()
    assert moved < 1e-5 * machine.l0  # measured: 2e-6 l0 (sideways, 0.1 mu m g)
    # the momentum read after a step is the step's start's (MuJoCo's cvel): step k's forces are
    # the rate from k to k + 1; the hips' PD does not hold the body (it tips forward), so the
    # pins carry part of the push only. Measured: up to 1.7e-4 of the push, growing as the body
    # tips (the centre of mass's velocity read from the step's start's kinematics)
    rate = np.diff(momentum, axis=0) / machine.dt
    assert np.abs(rate - np.array(forces[:-1])).max() < 1e-3 * size
    pins.close()


def test_a_3d_toe_landing_sideways_slides_against_its_velocity(desc):
    """A landing at speed along x and y: each toe slides with the kinetic friction mu f_n
    against its horizontal velocity (a 2-vector), until it sticks."""
    machine = _machine(desc, "3d")
    machine.set_apex((1.0, 0.0, 0.3, 0.0), (0.0, 0.0))
    machine.d.qvel[1] = 0.2 * machine.vs
    mujoco.mj_forward(machine.m, machine.d)
    pins = toe_pins(machine)
    seen, wrenches = [], []
    last = {}

    def record(machine, pins):
        tips = machine.d.site_xpos[pins.tip, :2].copy()
        if "tips" in last:
            v = (tips - last["tips"]) / machine.dt
            for i in range(4):
                f = machine.d.xfrc_applied[pins.foot[i], :2]
                if not pins.stuck[i] and pins.since[i] > SETTLE_STEPS and f.any():
                    seen.append((v[i], f.copy(), pins._normal_force(i)))
                    wrenches.append(_at_tip_and_applied(machine, pins, i))
        last["tips"] = tips

    _stand(machine, 600, pins=pins, record=record)
    assert len(seen) > 40 and any(pins.stuck)  # slid, and stuck
    slid = np.array([v for v, _, _ in seen])
    assert np.abs(slid[:, 1]).max() > 0.1 * np.abs(slid[:, 0]).max()  # sideways too
    for v, f, fn in seen:  # f: set from the step before's velocity, v this step's
        assert np.hypot(*f) == pytest.approx(pins.mu * fn, rel=1e-12)  # mu f_n
        assert np.dot(f, v) / (np.hypot(*f) * np.hypot(*v)) < -0.99  # against the slip
    for at_tip, applied in wrenches:  # the force and moment at the foot's centre: at the tip
        np.testing.assert_allclose(applied, at_tip, rtol=1e-12, atol=1e-12 * np.abs(at_tip).max())
    pins.close()


def _at_tip_and_applied(machine, pins, i):
    """The generalised forces of toe i's kinetic friction applied at its tip, and of the
    foot's applied force and moment (xfrc_applied, at the foot's centre of mass)."""
    m, d = machine.m, machine.d
    xf = d.xfrc_applied[pins.foot[i]]
    at_tip, applied = np.zeros(m.nv), np.zeros(m.nv)
    mujoco.mj_applyFT(m, d, np.array([xf[0], xf[1], 0.0]), np.zeros(3),
                      d.site_xpos[pins.tip[i]].copy(), pins.foot[i], at_tip)  # fmt: skip
    mujoco.mj_applyFT(m, d, xf[:3].copy(), xf[3:].copy(), d.xipos[pins.foot[i]].copy(),
                      pins.foot[i], applied)  # fmt: skip
    return at_tip, applied


class _PlanarReference:
    """toe.py's ToePins for the planar robot as it was before the 3-D toes (commit b402222),
    the scalar algorithm, verbatim but for the names."""

    def __init__(self, machine):
        m = machine.m
        self.machine = machine
        names = ("b", "f")
        self.eq = [m.equality(f"pin_{n}").id for n in names]
        self.tendon = [m.tendon(f"pin_{n}").id for n in names]
        self.tip = [m.site(f"tip_{n}").id for n in names]
        self.anchor = [m.site(f"anchor_{n}").id for n in names]
        self.toe = [m.geom(f"toe_{n}").id for n in names]
        self.foot = [m.body(f"foot_{n}").id for n in names]
        self.pair = [m.pair(f"ground_{n}").id for n in names]
        self.mu = float(m.pair_friction[self.pair[0]][0])
        for p in self.pair:
            m.pair_friction[p, :2] = 0.0
        self.stuck, self.slip, self.since = [False, False], [0.0, 0.0], [0, 0]
        self.tip_x = [math.nan, math.nan]

    def _normal_force(self, i):
        d = self.machine.d
        for c in d.contact[: d.ncon]:
            if self.toe[i] in (c.geom1, c.geom2) and c.efc_address >= 0:
                return float(d.efc_force[c.efc_address])
        return 0.0

    def _pin_force(self, i):
        d = self.machine.d
        for k in range(d.nefc):
            if d.efc_type[k] == 0 and d.efc_id[k] == self.eq[i]:
                return -float(d.efc_force[k])
        return 0.0

    def _stick(self, i):
        m, d = self.machine.m, self.machine.d
        tip = d.site_xpos[self.tip[i]]
        m.site_pos[self.anchor[i]] = (tip[0] + PIN_REACH, 0.0, tip[2])
        m.eq_data[self.eq[i], 0] = PIN_REACH - m.tendon_length0[self.tendon[i]]
        d.eq_active[self.eq[i]] = 1
        self.stuck[i], self.slip[i], self.since[i] = True, 0.0, 0

    def _unstick(self, i, slip):
        self.machine.d.eq_active[self.eq[i]] = 0
        self.stuck[i], self.slip[i], self.since[i] = False, slip, 0

    def update(self, stance):
        d, dt = self.machine.d, self.machine.dt
        for i in range(2):
            if not (stance[i] or self.stuck[i]):
                if self.slip[i] != 0.0 or self.tip_x[i] == self.tip_x[i]:
                    self.slip[i], self.tip_x[i] = 0.0, math.nan
                    d.xfrc_applied[self.foot[i]] = 0.0
                continue
            x = float(d.site_xpos[self.tip[i], 0])
            v = (x - self.tip_x[i]) / dt
            self.tip_x[i] = x
            fn = self._normal_force(i)
            self.since[i] += 1
            force = 0.0
            if self.stuck[i]:
                ft = self._pin_force(i)
                if fn <= 0.0:
                    self._unstick(i, 0.0)
                elif abs(ft) > self.mu * fn and self.since[i] >= SETTLE_STEPS:
                    self._unstick(i, -math.copysign(1.0, ft))
                    force = -self.slip[i] * self.mu * fn
            elif fn > 0.0 and stance[i]:
                if self.slip[i] == 0.0:
                    self.slip[i] = math.copysign(1.0, v) if v == v and v != 0.0 else 0.0
                    self.since[i] = SETTLE_STEPS
                if self.slip[i] == 0.0 or (self.since[i] >= SETTLE_STEPS
                                           and v * self.slip[i] <= 0.0):  # fmt: skip
                    self._stick(i)
                else:
                    force = -self.slip[i] * self.mu * fn
            else:
                self.slip[i] = 0.0
            xf = d.xfrc_applied[self.foot[i]]
            xf[0] = force
            arm = float(d.site_xpos[self.tip[i], 2] - d.xipos[self.foot[i], 2])
            xf[4] = arm * force


def test_the_planar_toes_run_as_before_step_for_step(desc):
    """A landing at speed (touchdown slides, sticks), a push over the cone (slips) and back
    (sticks again), a lift (off): the generalised pins and the scalar reference give the same
    trajectory to the bit."""
    runs = []
    for make in (ToePins, _PlanarReference):
        machine = _machine(desc, "planar")
        machine.set_apex((1.01, 0.0, 0.3, 0.0), (0.0, 0.0))
        pins = make(machine)
        mg = pins.mu * machine.mass * machine.g
        states = []

        def record(machine, pins, states=states):
            states.append(np.concatenate([machine.d.qpos, machine.d.qvel]))

        _stand(machine, 300, pins=pins, record=record)
        _stand(machine, 150, push=(1.5 * mg, 0.0), pins=pins, record=record)
        _stand(machine, 300, pins=pins, record=record)
        _stand(machine, 100, push=(0.0, 0.0), pins=pins, record=record)
        runs.append((np.array(states), pins))
    (new, pins), (old, _) = runs
    kinds = {what for _, _, what in pins.events}
    assert kinds >= {"slip", "stick"}  # both branches ran
    assert np.array_equal(new, old)
