"""Which catalogue gearheads fit which motors, and the combined drive's properties.

The compatibility rule (simple, physical, every threshold a keyword):

1. **Same manufacturer** (``same_manufacturer=True``): mechanical interfaces (flange, pinion) are
   vendor-specific. With the shipped data only maxon motors get gearheads.
2. **Planetary gearheads** (``gear_types=("GP", "GPX")``), the "precision planetary gearheads" of
   the paper; spur (GS) and KD heads are left out.
3. **Matching diameter**: ``|d_gearhead - d_motor| <= diameter_tolerance * d_motor`` (default
   15 %), i.e. the gearhead belongs to the motor's diameter class (EC-max 30 -> GP 32, EC 45 flat
   -> GP 42, ECX SPEED 22 -> GPX 22, ...).
4. **Torque match**: the gearhead must transmit at least ``torque_fraction`` (default 1/4) of what
   the motor delivers continuously through it, ``tau_gear_cont >= f tau_motor_cont i_g n_g``;
   otherwise most of the motor's mass would be unusable.

Speed is not a compatibility criterion (maxon's own pairings run ECX SPEED motors at 80 000 rpm
no-load into 30 000 rpm gearheads); it is a limit of the combined drive instead: the drive's max
input speed is ``min(motor max speed, gearhead max continuous input speed)`` and its continuous
motor-side torque is ``min(motor max continuous torque, gearhead max continuous torque /
(i_g n_g))``. :meth:`DrivePairs.own_factors` turns these into per-pair dimensionless factors
(omega_g*, tau_max*, omega_o*, tau_stall*) for sizing with the catalogue's own limits.

Every pair carries what to order (``motor_order_code``, ``gearhead_order_code``) and whether it
can be ordered at all (``orderable``: both catalogue rows have a part number, type code or
designation; ``id_kind = "none"`` rows are paired, fitted and counted but never recommended).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import xarray

from quadbound.defaults import GRAVITY as G
from quadbound.errors import ParameterError, check_positive

from .catalogue import GearheadCatalogue, MotorCatalogue, load_gearheads, load_motors
from .factors import PAPER_FACTORS, ScalingFactors


@dataclass(frozen=True, eq=False)
class DrivePairs:
    """Compatible (motor, gearhead) pairs; every field is an array over the pairs."""

    motor_index: np.ndarray
    gearhead_index: np.ndarray
    motor_id: np.ndarray
    gearhead_id: np.ndarray
    motor_series: np.ndarray
    gearhead_series: np.ndarray
    motor_mass_kg: np.ndarray
    motor_size_m: np.ndarray
    motor_diameter_m: np.ndarray
    gearhead_diameter_m: np.ndarray
    gearhead_mass_kg: np.ndarray
    reduction: np.ndarray
    stages: np.ndarray
    efficiency: np.ndarray
    no_load_speed_rad_s: np.ndarray  # motor
    stall_torque_Nm: np.ndarray  # motor
    max_input_speed_rad_s: np.ndarray  # min(motor max speed, gearhead max input speed)
    peak_input_speed_rad_s: np.ndarray  # min(motor max speed, gearhead intermittent input speed)
    max_cont_torque_Nm: np.ndarray  # motor side: min(motor, gearhead / (i_g n_g))
    output_cont_torque_Nm: np.ndarray  # at the gearhead output
    output_peak_torque_Nm: np.ndarray  # output: min(stall i_g n_g, gearhead intermittent)
    torque_constant_Nm_per_A: np.ndarray  # motor (NaN where the catalogue has none)
    terminal_resistance_ohm: np.ndarray  # motor (NaN where the catalogue has none)
    rotor_inertia_kg_m2: np.ndarray  # motor (NaN where the catalogue has none)
    unit_mass_increase: np.ndarray  # m_g / m_m (eq. 54's (g_p/124.6)^(1/5))
    motor_order_code: np.ndarray  # what to order (catalogue ``order_codes``)
    gearhead_order_code: np.ndarray
    motor_orderable: np.ndarray  # bool: the catalogue row's id_kind is not "none"
    motor_sensorless: np.ndarray  # bool: no position sensing (MotorCatalogue.sensorless)
    motor_voltage_V: np.ndarray  # motor's nominal voltage (NaN where the catalogue has none)
    gearhead_orderable: np.ndarray

    def __post_init__(self):
        for f in fields(self):
            a = np.asarray(getattr(self, f.name)).copy()
            a.setflags(write=False)
            object.__setattr__(self, f.name, a)

    def __len__(self) -> int:
        return len(self.reduction)

    def take(self, index) -> DrivePairs:
        idx = np.asarray(index)
        return DrivePairs(**{f.name: getattr(self, f.name)[idx] for f in fields(self)})

    @property
    def orderable(self) -> np.ndarray:
        """Pairs whose motor and gearhead can both be ordered (a part number, type code or
        designation); the others count in fits and feasibility but are never recommended."""
        return self.motor_orderable & self.gearhead_orderable

    @property
    def drive_mass_kg(self) -> np.ndarray:
        return self.motor_mass_kg + self.gearhead_mass_kg

    def own_factors(self, base: ScalingFactors = PAPER_FACTORS, g: float = G) -> ScalingFactors:
        """Per-pair dimensionless factors from the catalogue values (arrays over the pairs):
        omega_o* = omega_o / sqrt(g/s_m), omega_g* = max input speed / sqrt(g/s_m),
        tau_stall* = tau_stall / (m_m g s_m), tau_max* = max continuous torque / (m_m g s_m).
        The stage and gear-mass laws are those of ``base``."""
        root = np.sqrt(g / self.motor_size_m)
        size = self.motor_mass_kg * g * self.motor_size_m
        return replace(
            base,
            name=f"catalogue ({base.name} stage laws)",
            omega_o=self.no_load_speed_rad_s / root,
            omega_g=self.max_input_speed_rad_s / root,
            tau_stall=self.stall_torque_Nm / size,
            tau_max=self.max_cont_torque_Nm / size,
        )

    def to_dict(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def to_xarray(self) -> xarray.Dataset:
        import xarray as xr

        units = {"kg": "kg", "_m": "m", "rad_s": "rad/s", "Nm": "N m"}
        data = {}
        for name, a in self.to_dict().items():
            unit = next((u for k, u in units.items() if name.endswith(k)), "1")
            data[name] = ("pair", a, {"units": unit})
        return xr.Dataset(data, attrs={"kind": "motor-gearhead pairs"})


def combine(
    motors: MotorCatalogue | None = None,
    gearheads: GearheadCatalogue | None = None,
    *,
    diameter_tolerance: float = 0.15,
    torque_fraction: float = 0.25,
    gear_types: tuple[str, ...] = ("GP", "GPX"),
    same_manufacturer: bool = True,
) -> DrivePairs:
    """All compatible (motor, gearhead) pairs (rule in the module docstring), vectorised."""
    motors = load_motors() if motors is None else motors
    gearheads = load_gearheads() if gearheads is None else gearheads
    check_positive("diameter_tolerance", diameter_tolerance)
    check_positive("torque_fraction", torque_fraction, allow_zero=True)
    dm = motors.diameter_m[:, None]
    dg = gearheads.diameter_m[None, :]
    ok = np.abs(dg - dm) <= diameter_tolerance * dm  # NaN motor diameter -> False
    if gear_types:
        ok &= np.isin(gearheads.gear_type, list(gear_types))[None, :]
    if same_manufacturer:
        ok &= motors.manufacturer[:, None] == gearheads.manufacturer[None, :]
    through = motors.max_cont_torque_Nm[:, None] * (gearheads.reduction * gearheads.efficiency)
    ok &= gearheads.max_cont_torque_Nm[None, :] >= torque_fraction * through
    im, ig = np.nonzero(ok)
    return _pairs(motors, gearheads, im, ig)


def pair(
    motor_ids,
    gearhead_ids,
    motors: MotorCatalogue | None = None,
    gearheads: GearheadCatalogue | None = None,
) -> DrivePairs:
    """Pairs from explicit IDs (broadcast against each other), without the compatibility rule."""
    motors = load_motors() if motors is None else motors
    gearheads = load_gearheads() if gearheads is None else gearheads
    im = motors.index(np.atleast_1d(motor_ids).astype(str).tolist())
    ig = gearheads.index(np.atleast_1d(gearhead_ids).astype(str).tolist())
    try:
        im, ig = np.broadcast_arrays(im, ig)
    except ValueError:
        raise ParameterError(
            f"{len(im)} motor ids and {len(ig)} gearhead ids do not broadcast together"
        ) from None
    return _pairs(motors, gearheads, im, ig)


def _pairs(motors: MotorCatalogue, gearheads: GearheadCatalogue, im, ig) -> DrivePairs:
    i_n = gearheads.reduction[ig] * gearheads.efficiency[ig]
    motor_cont = motors.max_cont_torque_Nm[im]
    gear_cont = gearheads.max_cont_torque_Nm[ig]
    motor_side = np.fmin(motor_cont, gear_cont / i_n)  # fmin: a missing motor value -> gearhead
    speed = np.fmin(motors.max_speed_rad_s[im], gearheads.max_input_speed_rad_s[ig])
    peak_speed = np.fmin(motors.max_speed_rad_s[im], gearheads.max_int_input_speed_rad_s[ig])
    return DrivePairs(
        motor_index=im,
        gearhead_index=ig,
        motor_id=motors.id[im],
        gearhead_id=gearheads.id[ig],
        motor_series=motors.series[im],
        gearhead_series=gearheads.series[ig],
        motor_mass_kg=motors.mass_kg[im],
        motor_size_m=motors.size_m[im],
        motor_diameter_m=motors.diameter_m[im],
        gearhead_diameter_m=gearheads.diameter_m[ig],
        gearhead_mass_kg=gearheads.mass_kg[ig],
        reduction=gearheads.reduction[ig],
        stages=gearheads.stages[ig],
        efficiency=gearheads.efficiency[ig],
        no_load_speed_rad_s=motors.no_load_speed_rad_s[im],
        stall_torque_Nm=motors.stall_torque_Nm[im],
        max_input_speed_rad_s=speed,
        peak_input_speed_rad_s=np.fmax(peak_speed, speed),  # never below the continuous
        max_cont_torque_Nm=motor_side,
        output_cont_torque_Nm=motor_side * i_n,
        output_peak_torque_Nm=np.fmin(
            motors.stall_torque_Nm[im] * i_n, gearheads.max_int_torque_Nm[ig]
        ),
        torque_constant_Nm_per_A=motors.torque_constant_Nm_per_A[im],
        terminal_resistance_ohm=motors.terminal_resistance_ohm[im],
        rotor_inertia_kg_m2=motors.rotor_inertia_kg_m2[im],
        unit_mass_increase=gearheads.mass_kg[ig] / motors.mass_kg[im],
        motor_order_code=motors.order_codes[im],
        gearhead_order_code=gearheads.order_codes[ig],
        motor_orderable=motors.orderable[im],
        motor_sensorless=motors.sensorless[im],
        motor_voltage_V=motors.nominal_voltage_V[im],
        gearhead_orderable=gearheads.orderable[ig],
    )
