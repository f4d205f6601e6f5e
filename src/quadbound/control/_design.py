"""The control summary of a design (design.json's "control" key and the report's section)."""

from __future__ import annotations

import weakref

import numpy as np

from ._basin import RecoveryBasin, recovery_basin
from ._law import ControlStatus, StrideController, stride_controller

_MEMO: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def design_torque_limit(sheet) -> float:
    """Leg-pair torque limit in m g l0: the drive's peak rating over the safety factor where the
    sheet has one (a correction lasts a stance, an intermittent load), else the continuous one;
    the sheet's limits are per physical hip (N m), the model's torque that of a leg pair, so
    twice it over m g l0."""
    peak = getattr(sheet, "hip_torque_peak_limit", float("nan")) / getattr(
        sheet, "safety_factor", 1.0
    )
    limit = peak if np.isfinite(peak) else sheet.hip_torque_limit
    return 2.0 * limit / (sheet.robot_mass * sheet.gravity * sheet.leg_length)


def design_controller(design) -> tuple[StrideController, RecoveryBasin]:
    """The controller of a design's gait (its losses, its drive's torque limit) and its basin;
    computed once per design object."""
    if design in _MEMO:
        return _MEMO[design]
    controller = stride_controller(
        design.fixed_point,
        design.inputs.losses,
        torque_limit=design_torque_limit(design.optimum),
    )
    result = (controller, recovery_basin(controller))
    _MEMO[design] = result
    return result


def design_control(design) -> dict:
    """design.json's control summary of a quadbound.design.Design.

    Returns {"stable_open_loop", "open_loop_radius", "stabilised", "closed_loop_radius",
    "gain", "basin": {fractions per perturbation}, ...}; {"status": ..., "message": ...} only
    when the design has no gait or the controller cannot be built.
    """
    if getattr(design, "fixed_point", None) is None or not design.fixed_point.ok:
        return {"status": str(ControlStatus.NO_GAIT), "message": ControlStatus.NO_GAIT.message}
    try:
        controller, basin = design_controller(design)
    except (RuntimeError, ValueError) as exc:
        return {"status": str(ControlStatus.LAW_FAILED), "message": str(exc)}
    lin = controller.linearisation
    return {
        "status": controller.status,
        "message": controller.message,
        "operating_point": lin.source,
        "stable_open_loop": bool(lin.open_loop_radius < 1.0),
        "open_loop_radius": lin.open_loop_radius,
        "open_loop_multipliers": [[v.real, v.imag] for v in lin.eigenvalues],
        "stabilised": controller.stable,
        "closed_loop_radius": controller.spectral_radius,
        "closed_loop_multipliers": [[v.real, v.imag] for v in controller.closed_loop_multipliers],
        "gain": np.asarray(controller.gain).tolist(),
        "nominal_apex": controller.nominal_apex.tolist(),
        "nominal_inputs": controller.nominal_inputs.tolist(),
        "torque_limit": controller.torque_limit,
        "angle_limits": list(controller.angle_limits),
        "basin": {
            **basin.fractions(),
            "all": basin.fraction,
            "tolerance": basin.tolerance,
            "strides": basin.strides,
            "table": basin.table(),
        },
    }
