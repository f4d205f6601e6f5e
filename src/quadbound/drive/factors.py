"""Scaling factors of Table 3 (and eq. 54): the paper's set and the refit from the catalogue.

=================  ==========================================  ===========
field              law                                          paper
=================  ==========================================  ===========
``omega_o``        no-load speed omega_o = C sqrt(g / s_m)      316.9
``omega_g``        gearhead max input speed = C sqrt(g / s_m)   75.20
``tau_stall``      stall torque = C m_m g s_m                   33.00
``tau_max``        max continuous torque = C m_m g s_m          5.300
``rho_m``          motor equivalent density m_m / s_m^3         5282 kg/m^3
``c1``             reduction = exp(C1 N)                        1.400
``c2``             efficiency = 100 exp(-C2 N) %                10.00e-3
``gear_mass_ref``  (m_m + m_g)/m_m = 1 + (g_p / ref)^exp        124.6
``gear_mass_exp``                                               1/5
=================  ==========================================  ===========

A field may hold an array (per-drive factors from catalogue data, see
:meth:`quadbound.drive.pairs.DrivePairs.own_factors`); everything broadcasts.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

FACTOR_SETS = ("paper", "refit")


@dataclass(frozen=True, eq=False)
class ScalingFactors:
    """Dimensionless scaling factors (and the motor density in kg/m^3)."""

    name: str
    omega_o: float | np.ndarray
    omega_g: float | np.ndarray
    tau_stall: float | np.ndarray
    tau_max: float | np.ndarray
    rho_m: float | np.ndarray
    c1: float
    c2: float
    gear_mass_ref: float = 124.6
    gear_mass_exp: float = 0.2

    def efficiency(self, stages):
        """Gearhead efficiency (fraction) for N stages: exp(-C2 N)."""
        return np.exp(-self.c2 * np.asarray(stages, dtype=float))

    def reduction(self, stages):
        """Typical reduction for N stages: exp(C1 N)."""
        return np.exp(self.c1 * np.asarray(stages, dtype=float))

    def stages_for(self, reduction):
        """Fewest whole stages reaching ``reduction`` by exp(C1 N) (at least 1)."""
        n = np.ceil(np.log(np.asarray(reduction, dtype=float)) / self.c1 - 1e-9)
        return np.maximum(n, 1.0)

    def gear_mass_increase(self, reduction):
        """Unit mass increase m_g / m_m = (g_p / ref)^exp of eq. (54)."""
        return (np.asarray(reduction, dtype=float) / self.gear_mass_ref) ** self.gear_mass_exp

    def to_dict(self) -> dict:
        return asdict(self)


PAPER_FACTORS = ScalingFactors(
    name="paper",
    omega_o=316.9,
    omega_g=75.20,
    tau_stall=33.00,
    tau_max=5.300,
    rho_m=5.282e3,
    c1=1.400,
    c2=10.00e-3,
    gear_mass_ref=124.6,
    gear_mass_exp=1 / 5,
)
