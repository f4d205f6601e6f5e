"""Fits of the electric scaling laws (Table 3, eq. 54) and of the body density (Fig. 13).

Every one-factor power law is fitted in log space (least squares on ln y, see
:mod:`quadbound.drive.fitting`). The motor size ``s_m`` is the catalogue's ``size_m`` (cube root
of the volume, or of mass / rho_m where the length is unknown); the gearhead speed law uses the
gearhead's own size cbrt(pi r^2 L1). The equivalent density is fitted on the motors of known
volume only (``size_source == "volume"``): for the others it was an input.

:func:`fit_report` collects all fits over a catalogue; :func:`refit_factors` is the "refit"
factor set (the shipped catalogue, maxon + Faulhaber brushless motors and maxon GP/GPX planetary
gearheads; T-motor gimbal motors, sized by mass only, are not fitted).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import xarray

from quadbound.defaults import BODY_DENSITY as PAPER_BODY_DENSITY
from quadbound.defaults import GRAVITY as G
from quadbound.errors import ParameterError

from .. import defaults
from .catalogue import (
    BodyCatalogue,
    GearheadCatalogue,
    MotorCatalogue,
    load_bodies,
    load_gearheads,
    load_motors,
)
from .factors import FACTOR_SETS, PAPER_FACTORS, ScalingFactors
from .fitting import FitResult, fit_factor, fit_power_law, fit_rate
from .pairs import DrivePairs, combine

SHIPPED_FIT_MANUFACTURERS = ("maxon", "faulhaber")
PLANETARY = ("GP", "GPX")


def _describe(cat, what: str) -> str:
    names, counts = np.unique(cat.manufacturer, return_counts=True)
    parts = ", ".join(f"{n or '?'} {c}" for n, c in zip(names, counts, strict=True))
    return f"{len(cat)} {what} ({parts})"


# ---- motors ------------------------------------------------------------------------------------
def fit_no_load_speed(motors: MotorCatalogue, g: float = G) -> FitResult:
    """omega_o = omega_o* sqrt(g / s_m) (eq. 45)."""
    return fit_factor(
        motors.no_load_speed_rad_s,
        np.sqrt(g / motors.size_m),
        name="omega_o",
        symbol="omega_o*",
        law="omega_o = C sqrt(g/s_m)",
        paper=PAPER_FACTORS.omega_o,
        unit="-",
        data=_describe(motors, "motors"),
    )


def fit_stall_torque(motors: MotorCatalogue, g: float = G) -> FitResult:
    """tau_stall = tau_stall* m_m g s_m (eq. 44, Fig. 10)."""
    return fit_factor(
        motors.stall_torque_Nm,
        motors.mass_kg * g * motors.size_m,
        name="tau_stall",
        symbol="tau_stall*",
        law="tau_stall = C m_m g s_m",
        paper=PAPER_FACTORS.tau_stall,
        unit="-",
        data=_describe(motors, "motors"),
    )


def fit_max_cont_torque(motors: MotorCatalogue, g: float = G) -> FitResult:
    """tau_max = tau_max* m_m g s_m (thermal limit, eq. 52)."""
    ok = np.isfinite(motors.max_cont_torque_Nm)
    sub = motors.take(ok)
    return fit_factor(
        sub.max_cont_torque_Nm,
        sub.mass_kg * g * sub.size_m,
        name="tau_max",
        symbol="tau_max*",
        law="tau_max = C m_m g s_m",
        paper=PAPER_FACTORS.tau_max,
        unit="-",
        data=_describe(sub, "motors with a continuous torque"),
    )


def fit_motor_density(motors: MotorCatalogue) -> FitResult:
    """rho_m = m_m / s_m^3 (s_m^0 law), on motors whose volume is known."""
    sub = motors.take(motors.size_source == "volume")
    return fit_factor(
        sub.mass_kg,
        sub.size_m**3,
        name="rho_m",
        symbol="rho_m",
        law="m_m = C s_m^3",
        paper=PAPER_FACTORS.rho_m,
        unit="kg/m^3",
        data=_describe(sub, "motors of known volume"),
    )


# ---- gearheads ---------------------------------------------------------------------------------
def fit_gearhead_speed(gearheads: GearheadCatalogue, g: float = G) -> FitResult:
    """Max continuous input speed = omega_g* sqrt(g / s) with s the gearhead size (Fig. 11)."""
    return fit_factor(
        gearheads.max_input_speed_rad_s,
        np.sqrt(g / gearheads.size_m),
        name="omega_g",
        symbol="omega_g*",
        law="omega_g = C sqrt(g/s)",
        paper=PAPER_FACTORS.omega_g,
        unit="-",
        data=_describe(gearheads, "gearheads"),
    )


def fit_reduction_stages(gearheads: GearheadCatalogue) -> FitResult:
    """Reduction = exp(C1 N)."""
    return fit_rate(
        gearheads.stages,
        gearheads.reduction,
        sign=1.0,
        name="c1",
        symbol="C1",
        law="g_p = exp(C N)",
        paper=PAPER_FACTORS.c1,
        unit="-",
        data=_describe(gearheads, "gearheads"),
    )


def fit_efficiency_stages(gearheads: GearheadCatalogue) -> FitResult:
    """Efficiency = 100 exp(-C2 N) % (fitted on the fraction exp(-C2 N))."""
    return fit_rate(
        gearheads.stages,
        gearheads.efficiency,
        sign=-1.0,
        name="c2",
        symbol="C2",
        law="n_g = 100 exp(-C N) %",
        paper=PAPER_FACTORS.c2,
        unit="-",
        data=_describe(gearheads, "gearheads"),
    )


def fit_gear_mass(pairs: DrivePairs) -> tuple[FitResult, FitResult]:
    """Unit mass increase m_g / m_m = (g_p / ref)^exp over compatible pairs (eq. 54, Fig. 14)."""
    return fit_power_law(
        pairs.reduction,
        pairs.unit_mass_increase,
        names=("gear_mass_ref", "gear_mass_exp"),
        symbols=("124.6", "1/5"),
        papers=(PAPER_FACTORS.gear_mass_ref, PAPER_FACTORS.gear_mass_exp),
        law="m_g/m_m = (g_p/ref)^exp",
        data=f"{len(pairs)} compatible motor-gearhead pairs",
    )


# ---- bodies ------------------------------------------------------------------------------------
def fit_body_density(bodies: BodyCatalogue, group: str | None = None) -> FitResult:
    """m = rho l0^3 in log space, over ``group`` ("animal", "robot") or all bodies."""
    sub = bodies if group is None else bodies.where(group=group)
    label = {None: "all", "animal": "animals", "robot": "robots"}.get(group, group)
    return fit_factor(
        sub.mass_kg,
        sub.leg_length_m**3,
        name=f"rho_{label}",
        symbol="rho",
        law="m = C l0^3",
        paper=PAPER_BODY_DENSITY,
        unit="kg/m^3",
        data=f"{len(sub)} {label}: {', '.join(sub.id)}",
    )


# ---- report ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FitReport:
    """All fits over one catalogue; ``factors()`` turns them into a :class:`ScalingFactors`."""

    fits: tuple[FitResult, ...]

    def __getitem__(self, name: str) -> FitResult:
        for f in self.fits:
            if f.name == name:
                return f
        raise KeyError(f"no fit named {name!r}; have {', '.join(self.names)}")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fits)

    def factors(self, name: str = "refit") -> ScalingFactors:
        """The fitted factors as a set; a law that could not be fitted keeps the paper's value."""
        v = PAPER_FACTORS.to_dict() | {f.name: f.factor for f in self.fits}
        return ScalingFactors(
            name=name,
            omega_o=v["omega_o"],
            omega_g=v["omega_g"],
            tau_stall=v["tau_stall"],
            tau_max=v["tau_max"],
            rho_m=v["rho_m"],
            c1=v["c1"],
            c2=v["c2"],
            gear_mass_ref=v["gear_mass_ref"],
            gear_mass_exp=v["gear_mass_exp"],
        )

    def to_dict(self) -> dict[str, dict]:
        return {f.name: f.to_dict() for f in self.fits}

    def to_xarray(self) -> xarray.Dataset:
        import xarray as xr

        rows = [f.to_dict() for f in self.fits]
        keys = [k for k in rows[0] if k != "name"]
        data = {k: ("fit", np.asarray([r[k] for r in rows])) for k in keys}
        return xr.Dataset(data, coords={"fit": list(self.names)}, attrs={"g": G})


def fit_report(
    motors: MotorCatalogue | None = None,
    gearheads: GearheadCatalogue | None = None,
    bodies: BodyCatalogue | None = None,
    *,
    manufacturers: tuple[str, ...] | None = None,
    gear_types: tuple[str, ...] | None = PLANETARY,
    pairs: DrivePairs | None = None,
) -> FitReport:
    """Fit every law of Table 3, eq. (54) and the body density (Fig. 13).

    ``motors`` defaults to the shipped catalogue restricted to ``SHIPPED_FIT_MANUFACTURERS``;
    a given catalogue is used whole unless ``manufacturers`` is given. Gearhead laws use the
    ``gear_types`` rows (planetary by default; all rows if the file has no gear types); the
    gear-mass law the compatible pairs (:func:`quadbound.drive.pairs.combine`) unless ``pairs``
    is given, and is left out (the paper's law kept in :meth:`FitReport.factors`) if there are
    fewer than 3 pairs.
    """
    if motors is None:
        motors = load_motors()
        manufacturers = SHIPPED_FIT_MANUFACTURERS if manufacturers is None else manufacturers
    gearheads = load_gearheads() if gearheads is None else gearheads
    bodies = load_bodies() if bodies is None else bodies
    all_motors = motors
    if manufacturers:
        motors = motors.where(manufacturer=manufacturers)
    if gear_types and any(gearheads.gear_type):  # a file without gear types is used whole
        gearheads = gearheads.where(gear_type=gear_types)
    if len(motors) == 0 or len(gearheads) == 0:
        raise ParameterError(
            f"nothing to fit: {len(motors)} motors (manufacturers {manufacturers}) and "
            f"{len(gearheads)} gearheads (types {gear_types}) selected"
        )
    if pairs is None:
        types = gear_types if gear_types and any(gearheads.gear_type) else ()
        pairs = combine(all_motors, gearheads, gear_types=types)
    fits = [
        fit_no_load_speed(motors),
        fit_stall_torque(motors),
        fit_max_cont_torque(motors),
        fit_motor_density(motors),
        fit_gearhead_speed(gearheads),
        fit_reduction_stages(gearheads),
        fit_efficiency_stages(gearheads),
    ]
    if len(pairs) >= 3:  # no compatible pairs (e.g. other vendors): the paper's law is kept
        fits += fit_gear_mass(pairs)
    groups = sorted(set(bodies.group))
    fits += [fit_body_density(bodies, g) for g in groups]
    if len(groups) > 1:
        fits.append(fit_body_density(bodies))
    return FitReport(tuple(fits))


@cache
def shipped_fit_report() -> FitReport:
    """The fit report of the shipped catalogue (cached)."""
    return fit_report()


def refit_factors() -> ScalingFactors:
    """The "refit" factor set: Table 3's laws fitted to the shipped catalogue."""
    return shipped_fit_report().factors("refit")


def get_factors(factors: ScalingFactors | str = defaults.FACTORS) -> ScalingFactors:
    """``"paper"`` (Table 3 as printed), ``"refit"`` (fitted to the shipped catalogue, see
    :func:`refit_factors`) or a :class:`ScalingFactors` itself."""
    if isinstance(factors, ScalingFactors):
        return factors
    if factors == "paper":
        return PAPER_FACTORS
    if factors == "refit":
        return refit_factors()
    close = difflib.get_close_matches(str(factors), FACTOR_SETS, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise ParameterError(
        f"factors = {factors!r} is invalid: it must be one of {', '.join(FACTOR_SETS)} "
        f"or a ScalingFactors{hint}"
    )
