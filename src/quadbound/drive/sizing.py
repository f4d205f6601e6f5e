"""Robot sizing from a motor/gearhead and a hip demand, eqs. (48)-(55), vectorised.

Steps (all arrays broadcast; no Python loop over combinations):

1. ``M = m / m_m`` (48), the target mass ratio.
2. ``L = cbrt(rho_m / rho * M)`` (50), from ``m = rho l0^3`` and ``m_m = rho_m s_m^3`` (49).
3. ``L_min = (i_g omega* / omega_g*)^2`` (51): the motor speed ``i_g omega* sqrt(g/l0)`` must not
   exceed the gearhead's ``omega_g* sqrt(g/s_m)``. Applicable ``L = max(L, L_min)``; if ``L_min``
   binds, the mass ratio follows the density law again, ``M = rho L^3 / rho_m`` (49), so the robot
   is heavier than the target.
4. ``M_max = i_g n_g tau_max* / (tau* L)`` (52), from the thermal limit
   ``m g l0 tau* / (i_g n_g) <= tau_max* m_m g s_m``, i.e. ``M L tau* <= i_g n_g tau_max*``.
   **Choice:** ``L`` here is the *applicable* length ratio of step 3. The printed (52) writes
   ``L_min^-1``; that is the same number whenever the speed limit binds and otherwise would
   overstate ``M_max`` (``L_min < L``), letting the motor overheat at the actual leg length.
   Applicable ``M = min(M, M_max)``. When ``M_max`` binds the robot is lighter than the target and
   ``l0`` stays at ``L s_m`` (the paper's procedure), so it no longer sits on ``m = rho l0^3``.
5. Payload ``m_p = m_m (M - 4 (1 + (g_p / 124.6)^(1/5)))`` (55: the printed equation gives
   ``m_p / m_m``); with a known gearhead mass, ``m_p = M m_m - 4 (m_m + m_g)`` (53).
6. Robot: ``l0 = L s_m``, mass ``M m_m``, per physical leg ``k = r m g / (2 l0)`` (``r`` is the
   virtual-leg relative stiffness, two physical legs), hip-to-hip length ``2 p l0``, pitch
   inertia ``J = j m (p l0)^2`` (eq. 14 with d = p l0). docs/errata.md#E12: Table 4's
   "j = 2.917 kg m^2" is ``m (2 p l0)^2`` rounded, i.e. j = 1 on the full body length, not this J.

``binding_limit`` is "payload_negative" when ``m_p < 0`` (infeasible), else "gearhead_speed",
"thermal", "gearhead_speed+thermal" or "none". The motor-load value of eq. (46) at the final
design is reported too (``motor_load``, feasible if < 1); the paper's (48)-(55) do not enforce it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from quadbound.defaults import GRAVITY as G
from quadbound.errors import ParameterError, check_member

from .. import defaults
from .catalogue import GearheadCatalogue, MotorCatalogue
from .factors import ScalingFactors
from .limits import DriveLimits
from .motor_load import motor_load
from .pairs import DrivePairs, pair
from .scaling import PAPER_BODY_DENSITY, get_factors

if TYPE_CHECKING:
    import xarray

LIMITS = ("none", "gearhead_speed", "thermal", "gearhead_speed+thermal", "payload_negative")


def _array(name: str, value, *, allow_zero: bool = False, fraction: bool = False) -> np.ndarray:
    """``value`` as a float array, refusing non-finite / non-positive entries by name and index."""
    try:
        x = np.array(value, dtype=float)  # a copy: results never alias the caller's arrays
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r} is not a number (or array of numbers)") from None
    if fraction:
        bad, allowed = ~(np.isfinite(x) & (x > 0) & (x <= 1)), "in (0, 1]"
    elif allow_zero:
        bad, allowed = ~(np.isfinite(x) & (x >= 0)), "finite and >= 0"
    else:
        bad, allowed = ~(np.isfinite(x) & (x > 0)), "finite and > 0"
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        where = f" (at index {idx if len(idx) > 1 else idx[0]})" if x.ndim else ""
        raise ParameterError(f"{name} = {x[idx].item()!r}{where} is invalid: it must be {allowed}")
    return x


def _scalar(x):
    return x.item() if isinstance(x, np.ndarray | np.generic) and np.ndim(x) == 0 else x


def gearhead_efficiency(
    reduction, *, efficiency=None, stages=None, factors: ScalingFactors | str = defaults.FACTORS
) -> np.ndarray:
    """Gearhead efficiency n_g as :func:`size` takes it: ``efficiency`` (fraction) as given, else
    exp(-C2 N) for ``stages`` N, else for the fewest stages reaching ``reduction`` by exp(C1 N)."""
    f = get_factors(factors)
    if efficiency is not None and stages is not None:
        raise ParameterError("give efficiency or stages, not both")
    if efficiency is not None:
        return _array("efficiency", efficiency, fraction=True)
    i_g = _array("reduction", reduction)
    return f.efficiency(f.stages_for(i_g) if stages is None else _array("stages", stages))


@dataclass(frozen=True, eq=False)
class Sizing:
    """Result of :func:`size`; every field is an array of the broadcast shape (0-d for scalars).

    Lengths in m, masses in kg, stiffness in N/m, inertia in kg m^2; ratios dimensionless."""

    # inputs (broadcast)
    target_mass: np.ndarray
    motor_mass: np.ndarray
    motor_size: np.ndarray
    reduction: np.ndarray
    efficiency: np.ndarray
    hip_torque: np.ndarray
    hip_speed: np.ndarray
    # candidates and limits
    mass_ratio_target: np.ndarray  # (48)
    length_ratio_density: np.ndarray  # (50)
    length_ratio_min: np.ndarray  # (51)
    mass_ratio_density: np.ndarray  # (49) with the applicable L
    mass_ratio_max: np.ndarray  # (52) with the applicable L
    # applicable ratios
    length_ratio: np.ndarray
    mass_ratio: np.ndarray
    gear_mass_increase: np.ndarray  # m_g / m_m
    # resulting robot
    robot_mass: np.ndarray
    payload: np.ndarray
    leg_length: np.ndarray
    leg_stiffness: np.ndarray  # per physical leg
    virtual_leg_stiffness: np.ndarray
    body_length: np.ndarray  # hip to hip, 2 p l0
    inertia: np.ndarray  # J = j m (p l0)^2
    motor_speed_term: np.ndarray
    motor_torque_term: np.ndarray
    # status
    speed_limited: np.ndarray
    thermal_limited: np.ndarray
    limit_code: np.ndarray  # int8 index into LIMITS
    factors: str

    def __post_init__(self):
        # arrays are the results' own (or read-only broadcast views of copied inputs): freeze them
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray) and v.flags.writeable:
                v.setflags(write=False)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.mass_ratio.shape

    @property
    def binding_limit(self) -> np.ndarray:
        """Which limit binds, as strings from :data:`LIMITS` (see the module docstring)."""
        return np.asarray(LIMITS)[self.limit_code]

    @property
    def motor_load(self) -> np.ndarray:
        """Eq. (46) at the final design (< 1: under the motor's torque-speed line)."""
        return self.motor_speed_term + self.motor_torque_term

    @property
    def payload_ratio(self) -> np.ndarray:
        """m_p / m_m, the left side of eq. (55)."""
        return self.payload / self.motor_mass

    @property
    def feasible(self) -> np.ndarray:
        return (self.payload >= 0) & (self.motor_load < 1)

    def to_dict(self) -> dict:
        """All fields plus ``motor_load``, ``payload_ratio`` and ``feasible``; 0-d arrays become
        Python scalars."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d.update(
            binding_limit=self.binding_limit,
            motor_load=self.motor_load,
            payload_ratio=self.payload_ratio,
            feasible=self.feasible,
        )
        return {k: _scalar(v) for k, v in d.items()}

    def to_xarray(self, dims: tuple[str, ...] | None = None) -> xarray.Dataset:
        """Dataset over the broadcast shape (dims default ``combination`` for 1-d)."""
        import xarray as xr

        nd = len(self.shape)
        dims = dims or (("combination",) if nd == 1 else tuple(f"dim_{k}" for k in range(nd)))
        if len(dims) != nd:
            raise ParameterError(f"dims = {dims!r} must name {nd} dimensions")
        units = dict(
            target_mass="kg",
            motor_mass="kg",
            motor_size="m",
            robot_mass="kg",
            payload="kg",
            leg_length="m",
            leg_stiffness="N/m",
            virtual_leg_stiffness="N/m",
            body_length="m",
            inertia="kg m^2",
        )
        data = {}
        for k, v in self.to_dict().items():
            if k in ("factors", "binding_limit"):
                continue
            attrs: dict[str, Any] = {"units": units.get(k, "1")}
            if k == "limit_code":  # CF-style flags instead of a large string array
                attrs.update(flag_values=list(range(len(LIMITS))), flag_meanings=" ".join(LIMITS))
            data[k] = (dims, np.broadcast_to(v, self.shape), attrs)
        return xr.Dataset(data, attrs={"factors": self.factors})


def size(
    target_mass,
    motor_mass,
    motor_size,
    reduction,
    *,
    efficiency=None,
    stages=None,
    hip_torque,
    hip_speed,
    r,
    p,
    j,
    factors: ScalingFactors | str = defaults.FACTORS,
    rho=PAPER_BODY_DENSITY,
    g: float = G,
    gearhead_mass=None,
) -> Sizing:
    """Size a robot for each (broadcast) motor/gearhead combination, eqs. (48)-(55).

    ``target_mass`` m (kg), ``motor_mass`` m_m (kg), ``motor_size`` s_m (m), ``reduction`` g_p;
    gearhead efficiency as ``efficiency`` (fraction) or from ``stages`` by exp(-C2 N) (if neither,
    N = the fewest stages reaching g_p by exp(C1 N)); ``hip_torque`` tau* and ``hip_speed``
    omega* are the dimensionless demand per physical hip (0 = no demand, no limit); ``r``, ``p``,
    ``j`` the shape (virtual-leg relative stiffness, half hip separation / l0, J / (m (p l0)^2));
    ``rho`` the robot equivalent density (kg/m^3); ``gearhead_mass`` (kg) switches the payload
    from the mass law (54)-(55) to the catalogue mass (53).
    """
    f = get_factors(factors)
    m = _array("target_mass", target_mass)
    m_m = _array("motor_mass", motor_mass)
    s_m = _array("motor_size", motor_size)
    i_g = _array("reduction", reduction)
    tau = _array("hip_torque", hip_torque, allow_zero=True)
    omega = _array("hip_speed", hip_speed, allow_zero=True)
    r_, p_, j_ = _array("r", r), _array("p", p), _array("j", j)
    rho_ = _array("rho", rho)
    g = float(_array("g", g))
    n_g = gearhead_efficiency(i_g, efficiency=efficiency, stages=stages, factors=f)
    if gearhead_mass is None:
        unit_gear = f.gear_mass_increase(i_g)
    else:
        unit_gear = _array("gearhead_mass", gearhead_mass, allow_zero=True) / m_m
    for name in ("omega_g", "tau_max", "rho_m", "omega_o", "tau_stall"):
        _array(f"factors.{name}", getattr(f, name))

    with np.errstate(divide="ignore", invalid="ignore"):
        mass_target = m / m_m  # (48)
        length_density = np.cbrt(f.rho_m / rho_ * mass_target)  # (50)
        length_min = (i_g * omega / f.omega_g) ** 2  # (51)
        speed_limited = length_min > length_density
        length = np.maximum(length_density, length_min)
        mass_density = np.where(speed_limited, rho_ * length**3 / f.rho_m, mass_target)  # (49)
        mass_max = np.where(tau > 0, i_g * n_g * f.tau_max / (tau * length), np.inf)  # (52)
        thermal_limited = mass_max < mass_density
        mass = np.minimum(mass_density, mass_max)
        payload = m_m * (mass - 4.0 * (1.0 + unit_gear))  # (53)-(55)

    robot_mass = mass * m_m
    l0 = length * s_m
    load = motor_load(tau, omega, length, mass, i_g, n_g, f)
    # LIMITS order: none, gearhead_speed, thermal, gearhead_speed+thermal, payload_negative
    code = speed_limited.astype(np.int8) + 2 * thermal_limited.astype(np.int8)
    code = np.where(payload < 0, np.int8(4), code).astype(np.int8)
    k_leg = r_ * robot_mass * g / (2 * l0)
    arrays = (
        m,
        m_m,
        s_m,
        i_g,
        n_g,
        tau,
        omega,
        mass_target,
        length_density,
        length_min,
        mass_density,
        mass_max,
        length,
        mass,
        unit_gear,
        robot_mass,
        payload,
        l0,
        k_leg,
        2 * k_leg,
        2 * p_ * l0,
        j_ * robot_mass * (p_ * l0) ** 2,
        load.speed_term,
        load.torque_term,
        speed_limited,
        thermal_limited,
        code,
    )
    shape = np.broadcast_shapes(*(np.shape(a) for a in arrays))
    # same-shape results are kept as they are; smaller ones become read-only broadcast views
    views = [a if np.shape(a) == shape else np.broadcast_to(a, shape) for a in arrays]
    names = [fl.name for fl in fields(Sizing) if fl.name != "factors"]
    return Sizing(**dict(zip(names, views, strict=True)), factors=f.name)


def size_pairs(
    pairs: DrivePairs,
    target_mass,
    *,
    hip_torque,
    hip_speed,
    r,
    p,
    j,
    factors: ScalingFactors | str = defaults.FACTORS,
    limits: DriveLimits | str = DriveLimits.FACTORS,
    rho=PAPER_BODY_DENSITY,
    g: float = G,
) -> Sizing:
    """Size a robot for every catalogue pair.

    ``limits`` (:class:`DriveLimits`, or its name) ``FACTORS`` is the paper's discretisation:
    the pair supplies m_m, s_m, g_p and the stage count, the scaling ``factors`` supply the
    limits, efficiency exp(-C2 N) and the gearhead mass law. ``CATALOGUE`` uses the pair's own
    data instead: catalogue efficiency and gearhead mass, and per-pair omega_g*, tau_max*,
    omega_o*, tau_stall* from the motor's and gearhead's ratings (:meth:`DrivePairs.own_factors`).
    """
    limits = check_member("limits", limits, DriveLimits)
    gearhead: dict[str, Any] = (
        dict(efficiency=pairs.efficiency, gearhead_mass=pairs.gearhead_mass_kg)
        if limits.own_ratings
        else dict(stages=pairs.stages)
    )
    return size(
        target_mass,
        pairs.motor_mass_kg,
        pairs.motor_size_m,
        pairs.reduction,
        hip_torque=hip_torque,
        hip_speed=hip_speed,
        r=r,
        p=p,
        j=j,
        factors=limits.factors_of(pairs, get_factors(factors), g=g),
        rho=rho,
        g=g,
        **gearhead,
    )


def size_drive(
    target_mass,
    motor_id,
    gearhead_id,
    *,
    hip_torque,
    hip_speed,
    r,
    p,
    j,
    factors: ScalingFactors | str = defaults.FACTORS,
    limits: DriveLimits | str = DriveLimits.FACTORS,
    rho=PAPER_BODY_DENSITY,
    g: float = G,
    motors: MotorCatalogue | None = None,
    gearheads: GearheadCatalogue | None = None,
) -> Sizing:
    """:func:`size_pairs` for catalogue IDs (a motor ID and a gearhead ID, or sequences that
    broadcast); the shipped catalogues unless ``motors`` / ``gearheads`` are given."""
    drives = pair(motor_id, gearhead_id, motors, gearheads)
    scalar = isinstance(motor_id, str) and isinstance(gearhead_id, str)
    result = size_pairs(
        drives,
        target_mass,
        hip_torque=hip_torque,
        hip_speed=hip_speed,
        r=r,
        p=p,
        j=j,
        factors=factors,
        limits=limits,
        rho=rho,
        g=g,
    )
    if scalar and result.shape == (1,):
        values = {fl.name: getattr(result, fl.name) for fl in fields(result)}
        values = {
            k: (np.asarray(v[0]) if isinstance(v, np.ndarray) else v) for k, v in values.items()
        }
        return Sizing(**values)
    return result
