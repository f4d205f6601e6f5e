"""Where a sized drive's limits come from: the ``limits`` of :func:`quadbound.drive.size_pairs`
and of the design."""

from __future__ import annotations

from enum import StrEnum
from typing import TYPE_CHECKING

from ..defaults import GRAVITY

if TYPE_CHECKING:
    from .factors import ScalingFactors
    from .pairs import DrivePairs


class DriveLimits(StrEnum):
    """The limits a drive is sized against (eqs. 48-55). Neither choice has parameters: both
    take the motor density rho_m from the scaling factors the sizing is given.

    ``FACTORS``, the paper's discretisation: the factors' speed and torque limits, efficiency
    exp(-C2 N) and gearhead mass law (eq. 54). ``CATALOGUE``: each pair's own ratings
    (:meth:`DrivePairs.own_factors`), catalogue efficiency and gearhead mass."""

    FACTORS = "factors"
    CATALOGUE = "catalogue"

    @property
    def own_ratings(self) -> bool:
        """Whether each pair is held to its own catalogue ratings."""
        return self is DriveLimits.CATALOGUE

    def factors_of(
        self, pairs: DrivePairs, factors: ScalingFactors, g: float = GRAVITY
    ) -> ScalingFactors:
        """The factors that limit ``pairs``: ``factors``, or the pairs' own from their ratings."""
        return pairs.own_factors(factors, g=g) if self.own_ratings else factors
