"""The template's gait as the machine is started on it: the active gait's inputs and apex (the
nominal law verify runs open loop) and the template's swing timing."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..energetics import active_gait, energetics
from ..gait import simulate
from ..numerics import leg_pair
from ..serialize import json_safe


@dataclass(frozen=True)
class TemplateLaw:
    """The open-loop inputs from the template: the ACTIVE gait's touchdown angles, apex pitch and
    constant hip torque (replacing the leg friction and the ground loss), or the passive gait's
    angles with the energetics' torque when no active orbit is found."""

    inputs: np.ndarray  # (gamma_back, gamma_front, tau), tau the virtual leg pair's, m g l0
    apex: np.ndarray  # (y, theta, xdot, thetadot)
    spectral_radius: float
    torque_sign: tuple[float, float]  # the stance torque's sign per leg (back, front)
    source: str

    def to_dict(self) -> dict:
        return json_safe(asdict(self))


@dataclass(frozen=True)
class TemplateSwing:
    """The template's swing from an apex (dimensionless): per leg (back, front) the swing's time
    (liftoff to the next touchdown), the pitch at touchdown and the apex-to-touchdown time."""

    swing_time: tuple[float, float]
    theta_touchdown: tuple[float, float]
    apex_to_touchdown: tuple[float, float]

    def to_dict(self) -> dict:
        return json_safe(asdict(self))


def template_law(fixed_point, losses, gait_energetics=None) -> TemplateLaw:
    """The nominal law of ``fixed_point`` with ``losses`` (TemplateLaw)."""
    fp = fixed_point
    ag = active_gait(fp, losses)
    if ag.ok and math.isfinite(ag.virtual_hip_torque):
        tau = 2.0 * ag.hip_torque_with_ground
        if not math.isfinite(tau):
            tau = ag.virtual_hip_torque
        apex = np.array([fp.apex[0], ag.theta_apex, fp.apex[2], fp.apex[3]])
        inputs = np.array([ag.gamma_back, ag.gamma_front, tau])
        sign = leg_pair(ag.hip_torque_sign)
        return TemplateLaw(inputs, apex, fp.spectral_radius, sign, "the active gait")
    en = energetics(fp, losses) if gait_energetics is None else gait_energetics
    nominal = np.array([fp.gamma_back, fp.gamma_front, en.virtual_hip_torque])
    sign = leg_pair(en.hip_torque_sign)
    return TemplateLaw(
        nominal,
        np.asarray(fp.apex, float),
        fp.spectral_radius,
        sign,
        "the passive gait (no active orbit found)",
    )


def template_swing(shape, apex, inputs) -> TemplateSwing:
    """The template's passive stride from ``apex`` at the inputs' touchdown angles."""
    y, theta, xdot, thetadot = apex
    traj = simulate(shape, y, theta, xdot, thetadot, inputs[0], inputs[1], strides=1, dt=1e-3)
    td, lo = traj.touchdown_time[0], traj.liftoff_time[0]
    period = float(traj.stride_end[0])
    pitch = [float(np.interp(td[i], traj.time, traj.state[:, 2])) for i in range(2)]
    swing = period - (lo - td)
    return TemplateSwing(leg_pair(swing), leg_pair(pitch), leg_pair(td))
