r"""The universal motor-load curve, eq. (46), derived from eqs. (41)-(45).

Every operating point must lie under the motor's torque-speed line at full voltage, eq. (43):
``omega_m / omega_o + tau_m / tau_stall < 1``, with motor-side speed and torque

* ``omega_m = i_g omega = i_g omega* sqrt(g / l0)``            (eq. 42, through the gearhead)
* ``tau_m = tau / (i_g n_g) = m g l0 tau* / (i_g n_g)``           (eq. 41)

and the scaled motor constants ``omega_o = omega_o* sqrt(g / s_m)`` (45), ``tau_stall =
tau_stall* m_m g s_m`` (44). With ``L = l0 / s_m`` and ``M = m / m_m``:

* speed term  ``i_g omega* sqrt(g/l0) / (omega_o* sqrt(g/s_m)) = i_g omega* / (omega_o* sqrt(L))``
* torque term ``m g l0 tau* / (i_g n_g tau_stall* m_m g s_m) = M L tau* / (i_g n_g tau_stall*)``

The printed eq. (46) has the same structure but garbled symbols (``l_m`` for ``s_m``, ``i_m n_m``
for ``i_g n_g``); the form above is what (41)-(45) give. ``tau*`` and ``omega*`` are the demand at
one physical hip, made dimensionless with the whole robot's m, l0 and g.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import defaults
from .factors import ScalingFactors
from .scaling import get_factors


@dataclass(frozen=True, eq=False)
class MotorLoad:
    """Speed and torque terms of eq. (46); ``value = speed_term + torque_term`` (< 1 feasible)."""

    speed_term: np.ndarray
    torque_term: np.ndarray

    @property
    def value(self) -> np.ndarray:
        return self.speed_term + self.torque_term

    @property
    def feasible(self) -> np.ndarray:
        return self.value < 1.0

    def to_dict(self) -> dict[str, np.ndarray]:
        return dict(
            speed_term=self.speed_term,
            torque_term=self.torque_term,
            value=self.value,
            feasible=self.feasible,
        )


def motor_load(
    hip_torque,
    hip_speed,
    length_ratio,
    mass_ratio,
    reduction,
    efficiency,
    factors: ScalingFactors | str = defaults.FACTORS,
) -> MotorLoad:
    """Universal motor-load value for dimensionless hip demand (tau*, omega*), eq. (46).

    All arguments broadcast (numpy). ``factors`` supplies omega_o* and tau_stall*.
    """
    f = get_factors(factors)
    tau = np.asarray(hip_torque, dtype=float)
    omega = np.asarray(hip_speed, dtype=float)
    length = np.asarray(length_ratio, dtype=float)
    mass = np.asarray(mass_ratio, dtype=float)
    i_g = np.asarray(reduction, dtype=float)
    n_g = np.asarray(efficiency, dtype=float)
    speed = i_g * np.abs(omega) / (f.omega_o * np.sqrt(length))
    torque = mass * length * np.abs(tau) / (i_g * n_g * f.tau_stall)
    return MotorLoad(speed_term=speed, torque_term=torque)
