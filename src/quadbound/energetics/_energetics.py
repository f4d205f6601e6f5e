"""Energy lost per stride by a passive gait, its cost of locomotion and the hip demand.

The paper's premise (sections 6 and 9): a robot whose actuators only replace the energy lost
runs very close to its passive gait, so the losses can be evaluated along the passive orbit.

Losses along the stride (dimensionless, in m g l0), per leg i over its stance:
- viscous leg friction  E_v,i = b* int ldot_i^2 dt
- Coulomb leg friction  E_c,i = f_c* int |ldot_i| dt (= 2 f_c* (1 - l_min) for one compression
  and extension; the paper's eq. (35) writes f_c* T_s, an impulse: kept as a labelled comparison,
  docs/errata.md#E4)
- ground               E_g,i = int F_i lg_i' dt, with b_g lg' + r_g lg = F, lg = 0 at touchdown
  (eqs. 36-38, docs/errata.md#E5). This is the work the toe does on the ground: the damper's
  dissipation plus the spring energy left in the ground at liftoff, which the robot never gets
  back. The deflection is not fed back on the body (the paper's approximation).
All of it comes from ONE passive stride of the compiled kernel with every stance step recorded
with its continuous extension (the deflection and the friction do not feed back, so that stride
is the passive one; ``apex_mismatch`` reports its return to the apex): the integrals over each
stance are evaluated on the recorded steps (see _stance: Gauss-Legendre quadrature, the roots of
ldot for the Coulomb path, and the linear ground equation solved exactly or by collocation per
step, so that a stiff ground costs no body steps). The friction losses are b* and f_c* times
the integrals.

Below ``GROUND_ASYMPTOTIC_BELOW`` the ground loss is taken from its expansion for
tau_g << T_s instead: the integral is a sum of O(F^2) terms that cancel to O(tau_g), so its
rounding error grows as ~1e-16 / tau_g, while the expansion's is ~44 tau_g^2 (both ~5e-11 at
tau_g 1e-6). Derived with u = F / r_g = r (1 - l) / r_g, exact to O(tau_g^3), boundary layer at
touchdown included:
    E_g,i = (tau_g r^2 / r_g) [int ldot_i^2 dt - (tau_g / 2)(ldot_i(td)^2 + ldot_i(lo)^2)]
i.e. the ground damper moving at lg' = -(r / r_g) ldot, less the end corrections.

Cost of locomotion, eq. (40): e* = (E* / T*)(2p / Fr), the mean power over the speed in body
lengths (docs/errata.md#E7). Specific resistance: E / (m g distance) = E* / distance*.

Hip demand (section 9). A constant torque tau on a virtual leg during its stance does the work
tau (phi_lo - phi_td), phi = gamma - theta the hip angle: the power is tau phidot (the torque of
the body on the leg times the leg's rate relative to the body), and its integral over a stance
is exact for any phi(t). With one torque magnitude for both leg pairs, signed so that each does
positive work (tau_i = sign(dphi_i) tau), E* = tau sum_i |dphi_i|, so
    tau = E* / (|dphi_b| + |dphi_f|),   per physical hip tau / 2.
Hip speed: in stance the largest |phidot| on the recorded stride (see _stance);
in swing the hip must bring the leg back through -dphi_i (the orbit is periodic) in the swing
time T - T_s,i (times ``swing_fraction``): a constant speed |dphi| / T_sw, or a minimum-jerk
profile (zero speed and acceleration at both ends) with peak speed 15/8 |dphi| / T_sw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
from numba import njit

from .. import defaults
from ..errors import ParameterError, check_interval, check_member
from ..gait import _kernel as k
from ..gait.fixedpoint import FixedPoint
from ..gait.stride import ATOL, RTOL
from ..model import dynamics as dyn
from ..model.params import Robot, Shape
from ..serialize import record_dict
from ..status import OK, TextStatus, of_stage, stage_codes
from ._losses import Losses, check_losses
from ._stance import (
    NO_STANCE,
    OUT_GROUND,
    OUT_LDOT_LO,
    OUT_LDOT_TD,
    OUT_LMIN,
    OUT_PATH,
    OUT_PHI_LO,
    OUT_PHI_TD,
    OUT_SPEED,
    OUT_VISC,
    stance_rows,
)

GROUND_ASYMPTOTIC_BELOW = 1e-6  # tau_g* below which AUTO uses the expansion (see above)
SWING_PROFILES = {"constant": 1.0, "minimum_jerk": 15.0 / 8.0}  # peak / mean speed


class SwingProfile(StrEnum):
    """The hip speed profile of the swing back to the touchdown angle (see the module
    docstring; no parameters: its share of the flight is the ``swing_fraction``)."""

    CONSTANT = "constant"
    MINIMUM_JERK = "minimum_jerk"

    @property
    def peak_over_mean(self) -> float:
        """The profile's peak over its mean speed."""
        return SWING_PROFILES[self.value]


class GroundMethod(StrEnum):
    """How the ground loss of a stance is found (no parameters): ``INTEGRATE`` the ground's
    equation along the stride, ``ASYMPTOTIC`` its expansion for tau_g* << T_s (see the module
    docstring), ``AUTO`` the expansion below a tau_g* threshold (GROUND_ASYMPTOTIC_BELOW for
    the passive gait), else integrated."""

    AUTO = "auto"
    INTEGRATE = "integrate"
    ASYMPTOTIC = "asymptotic"


DEFAULT_SWING = SwingProfile(defaults.SWING)


SHAPE_MATCH = 1e-9  # relative tolerance when a robot is checked against a gait's shape


def _check_fixed_point(fp) -> FixedPoint:
    if not isinstance(fp, FixedPoint):
        raise ParameterError(f"fixed_point = {fp!r} is invalid: it must be a quadbound.FixedPoint")
    if not fp.ok:
        raise ParameterError(
            f"fixed_point is invalid: it must be a converged gait (status {fp.status!r}: "
            f"{fp.message})"
        )
    return fp


def check_robot(robot, shape) -> Robot:
    """The robot, checked to have ``shape`` (its dimensionless groups)."""
    if not isinstance(robot, Robot):
        raise ParameterError(f"robot = {robot!r} is invalid: it must be a quadbound.Robot")
    m, g, l0, d = robot.mass, robot.gravity, robot.leg_length, robot.half_hip_separation
    groups = {  # as Robot.shape, without its range warnings
        "r": 2.0 * robot.leg_stiffness * l0 / (m * g),
        "p": d / l0,
        "j": robot.inertia / (m * d * d),
    }
    for name, a in groups.items():
        b = getattr(shape, name)
        if abs(a - b) > SHAPE_MATCH * abs(b):
            raise ParameterError(
                f"robot is invalid: its {name} = {a:.10g} differs from the gait's {name} = {b:.10g}"
            )
    return robot


GROUND_NONE, GROUND_INTEGRATED, GROUND_ASYMPTOTIC = range(3)
GROUND_NAMES = ("none", "integrated", "asymptotic")


def ground_method(
    losses: Losses, method: GroundMethod, below: float = GROUND_ASYMPTOTIC_BELOW
) -> str:
    """'none' (lossless ground), 'integrated' or 'asymptotic' for the chosen ``method`` (AUTO:
    the expansion below tau_g* = ``below``)."""
    rg, tg = np.array([losses.ground_stiffness]), np.array([losses.ground_time_constant])
    return GROUND_NAMES[_ground_rows(rg, tg, method, below)[0]]


def _ground_rows(
    rg, tg, method: GroundMethod, below: float = GROUND_ASYMPTOTIC_BELOW
) -> np.ndarray:
    """The ground's GROUND_* code per row of ground stiffness and time constant."""
    if method is GroundMethod.AUTO:
        code = np.where(tg < below, GROUND_ASYMPTOTIC, GROUND_INTEGRATED)
    else:
        integrate = method is GroundMethod.INTEGRATE
        code = np.full(rg.shape, GROUND_INTEGRATED if integrate else GROUND_ASYMPTOTIC)
    return np.where(np.isinf(rg) | (tg == 0.0), GROUND_NONE, code)


def ground_parameters(losses: Losses, method: str, r: float, stance_time: float):
    """(pack_parameters keywords, factor) of the ground for a loss stride with ``method``.

    The ground ODE is linear and F does not depend on it, so lg = g / r_g with tau_g g' + g = F:
    the loss scales exactly as 1 / r_g at fixed tau_g. The stride integrates it with the stiffness
    r_ref = r / max(1, tau_g / T_s), which keeps the deflection state of order (1 - l) whatever
    r_g is (the integrator's absolute tolerance would otherwise swamp a tiny lg on a stiff
    ground), and the loss is the integral times factor = r_ref / r_g.
    """
    if method != "integrated":
        return {}, 0.0
    tg = losses.ground_time_constant
    r_ref = r / max(1.0, tg / stance_time)
    return {"ground_stiffness": r_ref, "ground_time_constant": tg}, r_ref / losses.ground_stiffness


@njit(cache=True, error_model="numpy")
def asymptotic_ground_loss(tg, rg, r, visc, ldot_td, ldot_lo):
    """Ground loss of a leg for tau_g << T_s (time constant tg, stiffness rg) from int ldot^2
    and ldot at touchdown / liftoff (scalars, or arrays of one shape)."""
    return tg * r * r / rg * (visc - 0.5 * tg * (ldot_td**2 + ldot_lo**2))


@dataclass(frozen=True)
class Energetics:
    """Energy lost per stride along a passive gait, its cost and the hip demand (dimensionless).

    Energies in m g l0, times in sqrt(l0/g), torques in m g l0, speeds in rad per sqrt(l0/g).
    Per-leg tuples are (back, front) virtual legs. See the module docstring for the formulas.

    mechanical_loss: leg friction, viscous + Coulomb (f_c* int |ldot|); ground_loss: series
    ground; total_loss = both (electrical losses belong to the motor study). cost_of_locomotion:
    eq. (40), e* = (E*/T*)(2p/Fr); specific_resistance: E/(m g distance), the usual one.
    coulomb_loss_eq35: the paper's literal f_c* T_s (sum of the stance times), an impulse, for
    comparison only. hip_torque: constant torque per PHYSICAL hip that injects total_loss
    (virtual_hip_torque is the leg pair's, twice it); hip_torque_sign: the sign applied to each
    leg pair (+1: counter-clockwise on the leg); hip_rotation: phi_lo - phi_td per leg;
    hip_speed_max: the largest |phidot| over stance and swing. apex_mismatch: largest
    difference between the loss stride's next apex and the gait's apex (the extra states do not
    feed back: it is integration noise, ~1e-11).
    """

    shape: Shape
    losses: Losses
    swing: SwingProfile
    swing_fraction: float
    ground_method: str
    froude: float
    half_hip_separation: float
    stride_time: float
    distance: float
    stance_time: tuple[float, float]
    swing_time: tuple[float, float]
    viscous_integral: tuple[float, float]
    path_integral: tuple[float, float]
    viscous_loss_leg: tuple[float, float]
    coulomb_loss_leg: tuple[float, float]
    mechanical_loss_leg: tuple[float, float]
    ground_loss_leg: tuple[float, float]
    mechanical_loss: float
    ground_loss: float
    total_loss: float
    mean_power: float
    cost_of_locomotion: float
    specific_resistance: float
    coulomb_loss_eq35: float
    hip_rotation: tuple[float, float]
    hip_torque_sign: tuple[float, float]
    virtual_hip_torque: float
    hip_torque: float
    hip_speed_stance: tuple[float, float]
    hip_speed_swing: tuple[float, float]
    hip_speed_max: float
    min_leg_length: tuple[float, float]
    apex_mismatch: float
    steps: int = field(default=0, repr=False)

    @property
    def mechanical_loss_eq35(self) -> float:
        """The paper's literal eq. (35): f_c* T_s + b* sum int ldot^2 (comparison only)."""
        return self.coulomb_loss_eq35 + sum(self.viscous_loss_leg)

    def to_dict(self) -> dict:
        return record_dict(
            self,
            losses=self.losses.to_dict(),
            shape=self.shape.to_dict(),
            swing=str(self.swing),
            mechanical_loss_eq35=self.mechanical_loss_eq35,
        )

    def to_si(self, robot: Robot) -> dict:
        """SI values for ``robot``, which must have the gait's shape: energies in J, power in W,
        torques in N m (hip_torque_n_m per physical hip), speeds in rad/s."""
        check_robot(robot, self.shape)
        e, ts = robot.energy_scale, robot.time_scale
        return {
            "mechanical_loss_j": self.mechanical_loss * e,
            "ground_loss_j": self.ground_loss * e,
            "total_loss_j": self.total_loss * e,
            "mean_power_w": self.mean_power * e / ts,
            "stride_time_s": self.stride_time * ts,
            "distance_m": self.distance * robot.leg_length,
            "hip_torque_n_m": self.hip_torque * e,
            "virtual_hip_torque_n_m": self.virtual_hip_torque * e,
            "hip_speed_max_rad_s": self.hip_speed_max / ts,
            "hip_speed_stance_rad_s": [w / ts for w in self.hip_speed_stance],
            "hip_speed_swing_rad_s": [w / ts for w in self.hip_speed_swing],
            "cost_of_locomotion": self.cost_of_locomotion,
            "specific_resistance": self.specific_resistance,
        }

    def to_xarray(self):
        import xarray as xr

        per_leg = {
            name: (("leg",), list(v))
            for name, v in self.to_dict().items()
            if isinstance(v, list) and len(v) == 2
        }
        scalars = {
            name: ((), v)
            for name, v in self.to_dict().items()
            if isinstance(v, (float, int)) and not isinstance(v, bool)
        }
        return xr.Dataset(
            {**per_leg, **scalars},
            coords={"leg": ["back", "front"]},
            attrs={
                **self.shape.to_dict(),
                **{f"losses_{k_}": v for k_, v in self.losses.to_dict().items()},
                "swing": str(self.swing),
                "ground_method": self.ground_method,
                "units": "dimensionless: energies / (m g l0), time / sqrt(l0/g), torques / "
                "(m g l0), hip speeds in rad / sqrt(l0/g)",
            },
        )


def _legs(a) -> tuple[float, float]:
    return (float(a[0]), float(a[1])) if len(a) == 2 else tuple(a)


# status of a row of energetics_rows: ok; the recorded stride failed; a leg never touched down
# (the energetics' codes of the one status table, quadbound/status.py)
ROW_OK = OK
ROW_LOSS_STRIDE = stage_codes("energetics")["loss_stride"]
ROW_NO_STANCE = stage_codes("energetics")["no_stance"]


# why a gait has no energetics ("loss stride", "no stance", "hips still"), from the status table
@of_stage("energetics")
class EnergeticsStatus(TextStatus):
    """The energetics stage's status codes (quadbound/status.py); ``.message`` says each."""

    OK = "ok"
    LOSS_STRIDE = "loss stride"
    NO_STANCE = "no stance"
    HIPS_STILL = "hips still"


class EnergeticsError(RuntimeError):
    """A gait without energetics; ``status`` (EnergeticsStatus) says why, the text says more."""

    def __init__(self, status: EnergeticsStatus, detail: str = ""):
        super().__init__(detail or status.message)
        self.status = status


# the columns of energetics_rows' table: per-leg quantities take two (back, front)
PER_LEG = (
    "stance_time",
    "swing_time",
    "viscous_integral",
    "path_integral",
    "viscous_loss_leg",
    "coulomb_loss_leg",
    "mechanical_loss_leg",
    "ground_loss_leg",
    "hip_rotation",
    "hip_torque_sign",
    "hip_speed_stance",
    "hip_speed_swing",
    "min_leg_length",
)
N_LEG_COLUMNS = 2 * len(PER_LEG)
(
    C_STANCE,
    C_SWING,
    C_VISC,
    C_PATH,
    C_VISC_LOSS,
    C_COULOMB_LOSS,
    C_MECH_LEG,
    C_GROUND_LEG,
    C_ROTATION,
    C_SIGN,
    C_SPEED_STANCE,
    C_SPEED_SWING,
    C_LMIN,
) = range(0, N_LEG_COLUMNS, 2)
SCALARS = (
    "stride_time",
    "distance",
    "mechanical_loss",
    "ground_loss",
    "total_loss",
    "mean_power",
    "cost_of_locomotion",
    "specific_resistance",
    "coulomb_loss_eq35",
    "virtual_hip_torque",
    "hip_torque",
    "hip_speed_max",
    "apex_mismatch",
    "steps",
)
N_COLUMNS = N_LEG_COLUMNS + len(SCALARS)
(
    C_TIME,
    C_DISTANCE,
    C_MECH,
    C_GROUND,
    C_TOTAL,
    C_POWER,
    C_COST,
    C_RESISTANCE,
    C_EQ35,
    C_VIRTUAL_TAU,
    C_TAU,
    C_SPEED_MAX,
    C_MISMATCH,
    C_STEPS,
) = range(N_LEG_COLUMNS, N_COLUMNS)
COLUMNS = {
    **{n: 2 * i for i, n in enumerate(PER_LEG)},
    **{n: N_LEG_COLUMNS + i for i, n in enumerate(SCALARS)},
}


@njit(cache=True, error_model="numpy")
def _derive_rows(
    st,
    info,
    apex,
    next_apex,
    status,
    shape,
    froude,
    losses,
    ground,
    swing_peak,
    swing_fraction,
    out,
):
    """Fill the table ``out`` (m, N_COLUMNS) from the stance integrals ``st`` (m, 2, N_OUT) and
    the strides' info rows (formulas: the module docstring). Rows whose stance ``status`` is not
    OK are NaN, but for the stride's time, distance and steps where only a stance was missing."""
    for e in range(out.shape[0]):
        o = out[e]
        if status[e] != k.OK:
            o[:] = np.nan
            if status[e] == NO_STANCE:
                o[C_TIME], o[C_DISTANCE] = info[e, k.I_TIME], info[e, k.I_DIST]
                o[C_STEPS] = info[e, k.I_STEPS]
            continue
        r, p = shape[e, 0], shape[e, 1]
        b, fc, rg, tg = losses[e, 0], losses[e, 1], losses[e, 2], losses[e, 3]
        T = info[e, k.I_TIME]
        rotation = mech = ground_loss = eq35 = speed_max = 0.0
        for i in range(2):
            visc, path = st[e, i, OUT_VISC], st[e, i, OUT_PATH]
            if ground[e] == GROUND_INTEGRATED:
                gl = st[e, i, OUT_GROUND] / rg
            elif ground[e] == GROUND_ASYMPTOTIC:
                gl = asymptotic_ground_loss(
                    tg, rg, r, visc, st[e, i, OUT_LDOT_TD], st[e, i, OUT_LDOT_LO]
                )
            else:
                gl = 0.0
            dphi = st[e, i, OUT_PHI_LO] - st[e, i, OUT_PHI_TD]
            stance = info[e, k.I_LO + i] - info[e, k.I_TD + i]
            swing = swing_fraction * (T - stance)
            speed_swing = swing_peak * abs(dphi) / swing
            o[C_STANCE + i], o[C_SWING + i] = stance, swing
            o[C_VISC + i], o[C_PATH + i] = visc, path
            o[C_VISC_LOSS + i], o[C_COULOMB_LOSS + i] = b * visc, fc * path
            o[C_MECH_LEG + i], o[C_GROUND_LEG + i] = b * visc + fc * path, gl
            o[C_ROTATION + i] = dphi
            o[C_SIGN + i] = 0.0 if dphi == 0.0 else math.copysign(1.0, dphi)
            o[C_SPEED_STANCE + i], o[C_SPEED_SWING + i] = st[e, i, OUT_SPEED], speed_swing
            o[C_LMIN + i] = st[e, i, OUT_LMIN]
            rotation += abs(dphi)
            mech += b * visc + fc * path
            ground_loss += gl
            eq35 += fc * stance
            speed_max = max(speed_max, st[e, i, OUT_SPEED], speed_swing)
        total = mech + ground_loss
        tau = total / rotation if rotation > 0.0 else np.nan
        o[C_TIME], o[C_DISTANCE] = T, info[e, k.I_DIST]
        o[C_MECH], o[C_GROUND], o[C_TOTAL] = mech, ground_loss, total
        o[C_POWER], o[C_COST] = total / T, total / T * 2.0 * p / froude[e]
        o[C_RESISTANCE], o[C_EQ35] = total / info[e, k.I_DIST], eq35
        o[C_VIRTUAL_TAU], o[C_TAU], o[C_SPEED_MAX] = tau, 0.5 * tau, speed_max
        o[C_MISMATCH] = np.max(np.abs(next_apex[e] - apex[e]))
        o[C_STEPS] = info[e, k.I_STEPS]


def energetics_table(
    shape, froude, apex, gtd, losses, *, swing, swing_fraction, ground, rtol, atol
):
    """The energetics of m passive gaits at once: (table (m, N_COLUMNS), status (m,), ground
    codes (m,)). ``shape`` (m, 3) rows (r, p, j); ``froude`` (m,); ``apex`` (m, 4) and ``gtd``
    (m, 2) the gaits' apex states and touchdown angles; ``losses`` (m, 4) rows (b*, f_c*, r_g,
    tau_g*); ``swing`` a SwingProfile, ``ground`` a GroundMethod; all validated by the caller.
    Each gait takes one recorded passive stride (see _stance). The table's columns: COLUMNS
    (per-leg quantities take two, back and front); "status" is ROW_OK, ROW_LOSS_STRIDE where
    that stride failed (its row NaN) or ROW_NO_STANCE where a leg never touched down (NaN but
    for stride_time, distance, steps).
    """
    shape, apex, losses = (np.require(a, float, "C") for a in (shape, apex, losses))
    code = _ground_rows(losses[:, 2], losses[:, 3], ground)
    par = dyn.pack_parameters(shape[:, 0], shape[:, 1], shape[:, 2])
    tau = np.where(code == GROUND_INTEGRATED, losses[:, 3], 0.0)
    st = stance_rows(par, apex, gtd, tau, rtol=rtol, atol=atol, table=True)
    table = np.empty((len(apex), N_COLUMNS))
    _derive_rows(
        st["table"],
        st["info"],
        apex,
        st["apex"],
        st["status"],
        shape,
        np.require(froude, float, "C"),
        losses,
        code,
        swing.peak_over_mean,
        float(swing_fraction),
        table,
    )
    row_status = np.full(len(apex), ROW_LOSS_STRIDE)
    row_status[st["status"] == k.OK] = ROW_OK
    row_status[st["status"] == NO_STANCE] = ROW_NO_STANCE
    return table, row_status, code


def energetics_rows(shape, froude, apex, gtd, losses, **options) -> dict[str, np.ndarray]:
    """energetics_table as a dict of arrays: per-leg quantities (m, 2), the rest (m,); with
    "status" and "ground_method" (names) per row."""
    table, status, code = energetics_table(shape, froude, apex, gtd, losses, **options)
    rows = {n: table[:, c : c + 2] for n, c in COLUMNS.items() if n in PER_LEG}
    rows.update({n: table[:, c] for n, c in COLUMNS.items() if n in SCALARS})
    rows.update(status=status, ground_method=np.array(GROUND_NAMES)[code])
    return rows


def energetics(
    fixed_point: FixedPoint,
    losses: Losses | None = None,
    *,
    swing: SwingProfile | str = DEFAULT_SWING,
    swing_fraction: float = 1.0,
    ground: GroundMethod | str = GroundMethod.AUTO,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> Energetics:
    """Losses, cost of locomotion and hip demand of a passive gait with the given ``losses``.

    One passive stride of the kernel, every stance step recorded, gives the loss integrals and
    the hip kinematics (see the module docstring). ``swing``: the :class:`SwingProfile` (or its
    name; default MINIMUM_JERK) of the swing back to the touchdown angle, over
    ``swing_fraction`` (0, 1] of the time each leg is off the ground. ``ground``: the
    :class:`GroundMethod` (or its name; default AUTO).
    """
    fp = _check_fixed_point(fixed_point)
    losses = check_losses(losses)
    swing = check_member("swing", swing, SwingProfile)
    swing_fraction = check_interval("swing_fraction", swing_fraction, 0.0, 1.0, closed=True)
    if swing_fraction == 0.0:
        raise ParameterError("swing_fraction = 0.0 is invalid: it must lie in (0, 1]")
    ground = check_member("ground", ground, GroundMethod)
    shape = fp.shape
    table, status, code = energetics_table(
        np.array([[shape.r, shape.p, shape.j]]),
        np.array([fp.targets.froude]),
        fp.apex[None],
        np.array([[fp.gamma_back, fp.gamma_front]]),
        np.array(
            [
                [
                    losses.leg_damping,
                    losses.coulomb,
                    losses.ground_stiffness,
                    losses.ground_time_constant,
                ]
            ]
        ),
        swing=swing,
        swing_fraction=swing_fraction,
        ground=ground,
        rtol=rtol,
        atol=atol,
    )
    if status[0] == ROW_LOSS_STRIDE:
        raise EnergeticsError(
            EnergeticsStatus.LOSS_STRIDE, "the recorded passive stride of the loss integrals failed"
        )
    if status[0] == ROW_NO_STANCE:
        raise EnergeticsError(
            EnergeticsStatus.NO_STANCE,
            "a leg never touches the ground in this gait: it has no stance losses",
        )
    row = table[0].tolist()
    fields: dict[str, Any] = {
        n: (row[c], row[c + 1]) if n in PER_LEG else row[c] for n, c in COLUMNS.items()
    }
    fields["steps"] = int(fields["steps"])
    return Energetics(
        shape=shape,
        losses=losses,
        swing=swing,
        swing_fraction=swing_fraction,
        ground_method=GROUND_NAMES[code[0]],
        froude=fp.targets.froude,
        half_hip_separation=shape.p,
        **fields,
    )
