"""The toe on the ground in MuJoCo: Coulomb friction with a hard stick (robot.xml's toe pin,
robot3d.xml's two, mjcf._add_toe_pin), the normal force the ground's spring-damper (ground.py),
as the compiled machine model has it (robot/_multibody.py).

MuJoCo's own friction on this contact does not hold the toe: the ground's impedance d = 0.1
(ground.py) makes every row of the contact soft, the friction rows too, and with noslip the
friction force sits on the cone while the contact point's speed flips sign at every step
(measured: tests/robot/test_agreement.py's module docstring). Here the contact's own friction
is off while the runner runs, and per toe:

* stick: the pin (a hard row) holds the toe's tip where it stuck; it slips when the pin's force
  exceeds mu f_n (f_n the contact's normal force), or when the contact stops pushing;
* slip: the kinetic friction mu f_n against the slip, applied at the tip as an external force
  on the foot, until the tip's horizontal velocity reverses: then it sticks.

The tip (rho below the foot's centre along the leg) is a point of the foot, so the pin is
holonomic; MuJoCo's contact point, half way into the penetration, is not (the ground's
penetration, up to ~4 % of l0, is several foot radii: a toe stuck there would roll on a
negative radius).

In 3-D (robot3d.xml, the legs of ``machine.legs``) a stuck toe is held along x and y by two
pins, and the pin force, the slip's direction and the kinetic friction are horizontal 2-vectors
(the cone |f_t| <= mu f_n; the friction against the tip's velocity); the planar robot's toes run
as before the 3-D generalisation, step for step (tests/machine/test_toe.py).

A touchdown starts slipping (the toe slides to rest). Every switch acts from the next step on
(the forces read are the last step's) and holds SETTLE_STEPS steps: the error is of order dt.
"""

from __future__ import annotations

import math

from .mjcf import PIN_REACH

# a stick or a slip holds at least this many steps (but for the contact's end): the pin's stop of
# the last step's residual speed (its time constant is 2 steps) would exceed the cone, and a slip's
# first steps read the pinned tip's speed
SETTLE_STEPS = 4


class ToePins:
    """The toes of a robot with pins (``machine``: model.Machine, robot.xml, one pin per toe
    along x; or model3d.Machine3D, robot3d.xml, two per toe, along x and y); ``friction`` the
    Coulomb coefficient (default: the contact pair's). The pin force, the slip's direction and
    the kinetic friction are horizontal vectors of one (planar) or two (x, y) components."""

    def __init__(self, machine, friction: float | None = None):
        m = machine.m
        self.machine = machine
        names = tuple(machine.legs)
        suffixes = ("",) if _has_tendon(m, f"pin_{names[0]}") else ("_x", "_y")
        self.axes = len(suffixes)
        self.eq = [[m.equality(f"pin_{n}{s}").id for s in suffixes] for n in names]
        self.tendon = [[m.tendon(f"pin_{n}{s}").id for s in suffixes] for n in names]
        self.anchor = [[m.site(f"anchor_{n}{s}").id for s in suffixes] for n in names]
        # each pin's anchor PIN_REACH along +x (ahead) and, in 3-D, along y outwards: the left
        # and right toes' pins mirrored, as the robot (their second-order pull of a toe's height
        # change, (dz^2 + dx^2) / 2 PIN_REACH along the pin, does not push the body sideways)
        hips = [float(m.body_pos[m.body(f"thigh_{n}").id][1]) for n in names]
        self.side = [(1.0,) if self.axes == 1 else (1.0, math.copysign(1.0, y)) for y in hips]
        self.tip = [m.site(f"tip_{n}").id for n in names]
        self.toe = [m.geom(f"toe_{n}").id for n in names]
        self.foot = [m.body(f"foot_{n}").id for n in names]
        self.pair = [m.pair(f"ground_{n}").id for n in names]
        self.saved = [m.pair_friction[p].copy() for p in self.pair]
        self.mu = float(self.saved[0][0]) if friction is None else float(friction)
        for p in self.pair:
            m.pair_friction[p, :2] = 0.0
        n, zero = len(names), (0.0,) * self.axes
        self.stuck = [False] * n
        self.slip = [zero] * n  # the slip's unit direction (the tip's velocity's), zero: none
        self.since = [0] * n  # steps since the last stick or slip
        self.tip_x = [(math.nan,) * self.axes] * n  # the tip's horizontal position
        self.ratio = [0.0] * n  # the largest |f_t| / f_n while stuck, per leg
        self.events: list[tuple[float, int, str]] = []  # (time, leg, "stick" | "slip" | "off")

    def close(self) -> None:
        """The contact pairs' own friction back, the pins off."""
        m, d = self.machine.m, self.machine.d
        for i, p in enumerate(self.pair):
            m.pair_friction[p] = self.saved[i]
            for e in self.eq[i]:
                d.eq_active[e] = 0
            d.xfrc_applied[self.foot[i]] = 0.0

    def _normal_force(self, i: int) -> float:
        """The normal force of toe i's contact in the last step (0: none)."""
        d = self.machine.d
        for c in d.contact[: d.ncon]:
            if self.toe[i] in (c.geom1, c.geom2) and c.efc_address >= 0:
                return float(d.efc_force[c.efc_address])
        return 0.0

    def _pin_force(self, i: int) -> tuple[float, ...]:
        """The pins' horizontal force on toe i's tip (world x, and y in 3-D) in the last step."""
        d = self.machine.d
        out = []
        for e, side in zip(self.eq[i], self.side[i], strict=True):
            f = 0.0
            for k in range(d.nefc):
                if d.efc_type[k] == 0 and d.efc_id[k] == e:  # mjCNSTR_EQUALITY
                    f = -float(d.efc_force[k]) * side  # the tendon's direction: -side at the tip
                    break
            out.append(f)
        return tuple(out)

    def _stick(self, i: int) -> None:
        m, d = self.machine.m, self.machine.d
        tip = d.site_xpos[self.tip[i]]
        for a, (e, t, s) in enumerate(zip(self.eq[i], self.tendon[i], self.anchor[i], strict=True)):
            if self.axes == 1:
                m.site_pos[s] = (tip[0] + PIN_REACH, 0.0, tip[2])
            else:
                at = [float(tip[0]), float(tip[1]), float(tip[2])]
                at[a] += self.side[i][a] * PIN_REACH
                m.site_pos[s] = at
            m.eq_data[e, 0] = PIN_REACH - m.tendon_length0[t]
            d.eq_active[e] = 1
        self.stuck[i], self.slip[i], self.since[i] = True, (0.0,) * self.axes, 0
        self.events.append((float(d.time), i, "stick"))

    def _unstick(self, i: int, slip: tuple[float, ...], what: str) -> None:
        d = self.machine.d
        for e in self.eq[i]:
            d.eq_active[e] = 0
        self.stuck[i], self.slip[i], self.since[i] = False, slip, 0
        self.events.append((float(d.time), i, what))

    def update(self, stance) -> None:
        """After a step: the toes' stick and slip for the next (module docstring)."""
        d = self.machine.d
        dt = self.machine.dt
        axes, none = self.axes, (0.0,) * self.axes
        for i in range(len(self.tip)):
            if not (stance[i] or self.stuck[i]):  # in the air (the swing)
                if self.slip[i] != none or self.tip_x[i][0] == self.tip_x[i][0]:
                    self.slip[i], self.tip_x[i] = none, (math.nan,) * axes
                    d.xfrc_applied[self.foot[i]] = 0.0
                continue
            x = tuple(float(d.site_xpos[self.tip[i], a]) for a in range(axes))
            v = tuple((x[a] - self.tip_x[i][a]) / dt for a in range(axes))
            self.tip_x[i] = x
            fn = self._normal_force(i)
            self.since[i] += 1
            force = none
            if self.stuck[i]:
                ft = self._pin_force(i)
                size = math.hypot(*ft)
                if fn <= 0.0:
                    self._unstick(i, none, "off")
                elif size > self.mu * fn and self.since[i] >= SETTLE_STEPS:
                    self._unstick(i, tuple(-f / size for f in ft), "slip")
                    force = tuple(-s * self.mu * fn for s in self.slip[i])
                elif self.since[i] >= SETTLE_STEPS:
                    self.ratio[i] = max(self.ratio[i], size / fn)
            elif fn > 0.0 and stance[i]:
                speed = math.hypot(*v)
                if self.slip[i] == none:  # a touchdown (or a contact again): it slides
                    self.slip[i] = tuple(c / speed for c in v) if speed > 0.0 else none
                    self.events.append((float(d.time), i, "slip"))
                    self.since[i] = SETTLE_STEPS
                along = sum(c * s for c, s in zip(v, self.slip[i], strict=True))
                if self.slip[i] == none or (self.since[i] >= SETTLE_STEPS and along <= 0.0):
                    self._stick(i)  # (the model's stick: the slip's speed falls through zero)
                else:
                    if self.since[i] >= SETTLE_STEPS:  # against the slip's velocity now
                        self.slip[i] = tuple(c / speed for c in v)
                    force = tuple(-s * self.mu * fn for s in self.slip[i])
            else:
                self.slip[i] = none
            self._apply(i, force)

    def _apply(self, i: int, force: tuple[float, ...]) -> None:
        """The horizontal ``force`` at toe i's tip, as a force and moment at the foot's centre."""
        d = self.machine.d
        xf = d.xfrc_applied[self.foot[i]]
        tip, centre = d.site_xpos[self.tip[i]], d.xipos[self.foot[i]]
        arm = float(tip[2] - centre[2])
        xf[0] = force[0]
        xf[4] = arm * force[0]  # its moment about the foot's centre (y)
        if self.axes == 2:  # (tip - centre) x (f_x, f_y, 0)
            rx, ry = float(tip[0] - centre[0]), float(tip[1] - centre[1])
            xf[1] = force[1]
            xf[3] = -arm * force[1]
            xf[5] = rx * force[1] - ry * force[0]


def _has_tendon(m, name: str) -> bool:
    try:
        m.tendon(name)
    except KeyError:
        return False
    return True


def toe_pins(machine) -> ToePins | None:
    """The toes of ``machine`` (None when its model has no pins: a robot3d.xml written before
    the 3-D toes had them)."""
    try:
        return ToePins(machine)
    except KeyError:
        return None


__all__ = ["ToePins", "toe_pins"]
