"""Electric drives: catalogues, scaling-law fits, the motor-load curve and robot sizing.

Sections 8-10 of Chatzakos & Papadopoulos (Tables 2-4, eqs. 41-56, Figs. 10-16); the bridge from
the gait is :func:`gait_demand`, the hip demand over a Froude range. The public
API is what this module re-exports. The figure functions (``fig10_stall_torque`` ...,
``plot_motor_load``) are re-exported lazily, so that importing the package does not import
matplotlib; the command line is :mod:`quadbound.cli.drives`.
"""

from ._table import CatalogueError, Problem
from .catalogue import (
    ActuatorCatalogue,
    BodyCatalogue,
    GearheadCatalogue,
    MotorCatalogue,
    load_actuators,
    load_bodies,
    load_gearheads,
    load_motors,
    motor_density_used,
)
from .demand import GaitDemand, gait_demand
from .factors import FACTOR_SETS, PAPER_FACTORS, ScalingFactors
from .fitting import FitResult, fit_factor, fit_power_law, fit_rate
from .limits import DriveLimits
from .motor_load import MotorLoad, motor_load
from .pairs import DrivePairs, combine, pair
from .scaling import (
    PAPER_BODY_DENSITY,
    FitReport,
    fit_body_density,
    fit_efficiency_stages,
    fit_gear_mass,
    fit_gearhead_speed,
    fit_max_cont_torque,
    fit_motor_density,
    fit_no_load_speed,
    fit_reduction_stages,
    fit_report,
    fit_stall_torque,
    get_factors,
    refit_factors,
    shipped_fit_report,
)
from .sizing import LIMITS, Sizing, gearhead_efficiency, size, size_drive, size_pairs
from .table4 import TABLE4_PRINTED, Table4Check, Table4Entry, check_table4

_FIGURES = (
    "fig10_stall_torque",
    "fig11_gearhead_speed",
    "fig12_motor_load",
    "fig13_body_density",
    "fig14_gear_mass",
    "fig15_mass_ratio",
    "fig16_payload",
    "plot_motor_load",
)


def __getattr__(name: str):
    if name in _FIGURES:
        from . import figures

        return getattr(figures, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    *_FIGURES,
    "FACTOR_SETS",
    "LIMITS",
    "PAPER_BODY_DENSITY",
    "PAPER_FACTORS",
    "TABLE4_PRINTED",
    "ActuatorCatalogue",
    "BodyCatalogue",
    "CatalogueError",
    "DriveLimits",
    "DrivePairs",
    "FitReport",
    "FitResult",
    "GaitDemand",
    "GearheadCatalogue",
    "MotorCatalogue",
    "MotorLoad",
    "Problem",
    "ScalingFactors",
    "Sizing",
    "Table4Check",
    "Table4Entry",
    "check_table4",
    "combine",
    "fit_body_density",
    "fit_efficiency_stages",
    "fit_factor",
    "fit_gear_mass",
    "fit_gearhead_speed",
    "fit_max_cont_torque",
    "fit_motor_density",
    "fit_no_load_speed",
    "fit_power_law",
    "fit_rate",
    "fit_reduction_stages",
    "fit_report",
    "fit_stall_torque",
    "gait_demand",
    "gearhead_efficiency",
    "get_factors",
    "load_actuators",
    "load_bodies",
    "load_gearheads",
    "load_motors",
    "motor_density_used",
    "motor_load",
    "pair",
    "refit_factors",
    "shipped_fit_report",
    "size",
    "size_drive",
    "size_pairs",
]
