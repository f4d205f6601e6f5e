"""Control on the stride map: linearisation in the apex state and the stride inputs (touchdown
angles, stance hip torque), a discrete LQR stride-to-stride law with saturation, and the
recovery basin of its nonlinear closed loop on the template."""

from ._basin import RecoveryBasin, plot_basin, recovery_basin
from ._design import DesignControl, design_control, design_control_of, design_torque_limit
from ._law import LQR, ControlStatus, Deadbeat, StrideController, stride_controller
from ._linear import (
    APEX_NAMES,
    INPUT_NAMES,
    OperatingPoint,
    StrideLinearisation,
    linearisation_from_jacobians,
    linearise,
)

__all__ = [
    "APEX_NAMES",
    "INPUT_NAMES",
    "LQR",
    "ControlStatus",
    "Deadbeat",
    "DesignControl",
    "OperatingPoint",
    "RecoveryBasin",
    "StrideController",
    "StrideLinearisation",
    "design_control",
    "design_control_of",
    "design_torque_limit",
    "linearisation_from_jacobians",
    "linearise",
    "plot_basin",
    "recovery_basin",
    "stride_controller",
]
