"""The control of a design: the stride controller of its optimum's gait and its recovery basin,
computed once with the design (:func:`design_control_of`), summarised for design.json's
"control" key and the report's section (:meth:`DesignControl.to_dict`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._basin import RecoveryBasin, recovery_basin
from ._law import ControlStatus, StrideController, stride_controller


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


@dataclass(frozen=True, eq=False)
class DesignControl:
    """The stride controller of a design's gait and its basin; both None where there is no law
    (``status`` NO_GAIT: the design has no gait; LAW_FAILED: it could not be built, ``message``
    says why)."""

    controller: StrideController | None
    basin: RecoveryBasin | None
    status: ControlStatus
    message: str

    def to_dict(self) -> dict:
        """design.json's control summary: {"stable_open_loop", "open_loop_radius",
        "stabilised", "closed_loop_radius", "gain", "basin": {fractions per perturbation},
        ...}; only {"status", "message"} without a law."""
        c, basin = self.controller, self.basin
        if c is None or basin is None:
            return {"status": str(self.status), "message": self.message}
        lin = c.linearisation
        return {
            "status": c.status,
            "message": c.message,
            "operating_point": lin.source,
            "stable_open_loop": bool(lin.open_loop_radius < 1.0),
            "open_loop_radius": lin.open_loop_radius,
            "open_loop_multipliers": [[v.real, v.imag] for v in lin.eigenvalues],
            "stabilised": c.stable,
            "closed_loop_radius": c.spectral_radius,
            "closed_loop_multipliers": [[v.real, v.imag] for v in c.closed_loop_multipliers],
            "gain": np.asarray(c.gain).tolist(),
            "nominal_apex": c.nominal_apex.tolist(),
            "nominal_inputs": c.nominal_inputs.tolist(),
            "torque_limit": c.torque_limit,
            "angle_limits": list(c.angle_limits),
            "basin": {
                **basin.fractions(),
                "all": basin.fraction,
                "tolerance": basin.tolerance,
                "strides": basin.strides,
                "table": basin.table(),
            },
        }


def design_control_of(fixed_point, losses, sheet) -> DesignControl:
    """The controller of a design's gait (``fixed_point`` with the design's ``losses``, the
    torque limit of its ``sheet``'s drive) and its recovery basin."""
    if fixed_point is None or not fixed_point.ok:
        return DesignControl(None, None, ControlStatus.NO_GAIT, ControlStatus.NO_GAIT.message)
    try:
        controller = stride_controller(fixed_point, losses, torque_limit=design_torque_limit(sheet))
        return DesignControl(
            controller, recovery_basin(controller), controller.status, controller.message
        )
    except (RuntimeError, ValueError) as exc:
        return DesignControl(None, None, ControlStatus.LAW_FAILED, str(exc))


def design_control(design) -> dict:
    """design.json's control summary of a quadbound.design.Design (:meth:`DesignControl.to_dict`
    of ``design.control``, computed with the design)."""
    return design.control.to_dict()
