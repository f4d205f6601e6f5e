"""The toe on the ground in MuJoCo: Coulomb friction with a hard stick (robot.xml's toe pin,
mjcf._add_toe_pin), the normal force the ground's spring-damper (ground.py), as the compiled
machine model has it (robot/_multibody.py).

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
    """The two toes of a planar robot.xml (``machine``: model.Machine); ``friction`` the
    Coulomb coefficient (default: the contact pair's)."""

    def __init__(self, machine, friction: float | None = None):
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
        self.saved = [m.pair_friction[p].copy() for p in self.pair]
        self.mu = float(self.saved[0][0]) if friction is None else float(friction)
        for p in self.pair:
            m.pair_friction[p, :2] = 0.0
        self.stuck = [False, False]
        self.slip = [0.0, 0.0]  # the slip's direction (sign of the tip's velocity), 0: none
        self.since = [0, 0]  # steps since the last stick or slip
        self.tip_x = [math.nan, math.nan]
        self.ratio = [0.0, 0.0]  # the largest |f_t| / f_n while stuck, per leg
        self.events: list[tuple[float, int, str]] = []  # (time, leg, "stick" | "slip" | "off")

    def close(self) -> None:
        """The contact pairs' own friction back, the pins off."""
        m, d = self.machine.m, self.machine.d
        for i, p in enumerate(self.pair):
            m.pair_friction[p] = self.saved[i]
            d.eq_active[self.eq[i]] = 0
            d.xfrc_applied[self.foot[i]] = 0.0

    def _normal_force(self, i: int) -> float:
        """The normal force of toe i's contact in the last step (0: none)."""
        d = self.machine.d
        for c in d.contact[: d.ncon]:
            if self.toe[i] in (c.geom1, c.geom2) and c.efc_address >= 0:
                return float(d.efc_force[c.efc_address])
        return 0.0

    def _pin_force(self, i: int) -> float:
        """The pin's horizontal force on toe i's tip (world x) in the last step."""
        d = self.machine.d
        for k in range(d.nefc):
            if d.efc_type[k] == 0 and d.efc_id[k] == self.eq[i]:  # mjCNSTR_EQUALITY
                return -float(d.efc_force[k])  # the tendon's direction is -x at the tip
        return 0.0

    def _stick(self, i: int) -> None:
        m, d = self.machine.m, self.machine.d
        tip = d.site_xpos[self.tip[i]]
        m.site_pos[self.anchor[i]] = (tip[0] + PIN_REACH, 0.0, tip[2])
        m.eq_data[self.eq[i], 0] = PIN_REACH - m.tendon_length0[self.tendon[i]]
        d.eq_active[self.eq[i]] = 1
        self.stuck[i], self.slip[i], self.since[i] = True, 0.0, 0
        self.events.append((float(d.time), i, "stick"))

    def _unstick(self, i: int, slip: float, what: str) -> None:
        d = self.machine.d
        d.eq_active[self.eq[i]] = 0
        self.stuck[i], self.slip[i], self.since[i] = False, slip, 0
        self.events.append((float(d.time), i, what))

    def update(self, stance) -> None:
        """After a step: the toes' stick and slip for the next (module docstring)."""
        d = self.machine.d
        dt = self.machine.dt
        for i in range(2):
            if not (stance[i] or self.stuck[i]):  # in the air (the swing)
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
                    self._unstick(i, 0.0, "off")
                elif abs(ft) > self.mu * fn and self.since[i] >= SETTLE_STEPS:
                    self._unstick(i, -math.copysign(1.0, ft), "slip")
                    force = -self.slip[i] * self.mu * fn
                elif self.since[i] >= SETTLE_STEPS:
                    self.ratio[i] = max(self.ratio[i], abs(ft) / fn)
            elif fn > 0.0 and stance[i]:
                if self.slip[i] == 0.0:  # a touchdown (or a contact again): it slides
                    self.slip[i] = math.copysign(1.0, v) if v == v and v != 0.0 else 0.0
                    self.events.append((float(d.time), i, "slip"))
                    self.since[i] = SETTLE_STEPS
                if self.slip[i] == 0.0 or (self.since[i] >= SETTLE_STEPS
                                           and v * self.slip[i] <= 0.0):  # fmt: skip
                    self._stick(i)  # (the model's stick: the slip's speed falls through zero)
                else:
                    force = -self.slip[i] * self.mu * fn
            else:
                self.slip[i] = 0.0
            xf = d.xfrc_applied[self.foot[i]]
            xf[0] = force
            arm = float(d.site_xpos[self.tip[i], 2] - d.xipos[self.foot[i], 2])
            xf[4] = arm * force  # its moment about the foot's centre (y)


def toe_pins(machine) -> ToePins | None:
    """The toes of ``machine`` (None when its model has no pins: the 3-D robot)."""
    try:
        return ToePins(machine)
    except KeyError:
        return None


__all__ = ["ToePins", "toe_pins"]
