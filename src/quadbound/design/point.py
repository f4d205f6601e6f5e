"""One shape and one drive: the passive gait, its energetics and the sheet of the sizing
(design_point, design_sheet), as the design computes them for its optimum and candidates."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace
from typing import Any

import numpy as np

from .. import defaults
from ..drive import DriveLimits, DrivePairs, get_factors, size, size_pairs
from ..energetics import Energetics, Losses, active_gait, energetics, stride_profile
from ..errors import ParameterError, ParameterRangeWarning, check_member
from ..gait import FixedPoint, GaitTargets, find_gait
from ..model import Shape
from ..robot.gait import HipDemand
from .checks import MachineChecks, check_cost, reflected_inertia, torque_demand
from .drives import continuous_over_peak
from .sheet import DesignSheet, MachineInputs, build_sheet

DEFAULT_LIMITS = DriveLimits(defaults.LIMITS)


def design_point(
    shape: Shape,
    gait: GaitTargets,
    losses: Losses,
    target_mass: float,
    drive,
    *,
    factors=defaults.FACTORS,
    limits: DriveLimits | str = DEFAULT_LIMITS,
    rho: float = defaults.BODY_DENSITY,
    g: float = defaults.GRAVITY,
    guess=None,
    performance_index: float = math.nan,
    checks: MachineChecks | None = None,
    cost: str = defaults.COST,
    demand: HipDemand | None = None,
    premise: bool = True,
) -> tuple[FixedPoint, Energetics, DesignSheet]:
    """One shape and one drive: the passive gait, its energetics and the sheet of the sizing.

    ``drive``: a one-pair :class:`~quadbound.drive.DrivePairs` (catalogue IDs in the sheet) or
    ``(motor_mass kg, motor_size m, reduction)`` for a drive off the scaling laws ("custom", its
    stage count the fewest reaching the reduction). ``checks``: the torque demand and the
    stride's geometry (default :class:`MachineChecks`); ``cost`` names the P.I.'s measure;
    ``demand``: the machine model's (robot/gait.HipDemand of its orbit at this shape and drive)
    in place of the template's stride demand (the RMS and peak torque, the peak and RMS speed,
    the hips' power); ``premise`` False: the active gait (the paper's premise, the sheet's
    active hip torque) not computed, NaN (the screen's robot needs none); ``factors`` and
    ``limits`` as for :func:`design`."""
    f = get_factors(factors)
    limits = check_member("limits", limits, DriveLimits)
    checks = MachineChecks() if checks is None else checks
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterRangeWarning)
        fp = find_gait(shape, gait.apex_height, gait.froude, gait.pitch_rate, guess=guess)
        if not fp.ok:
            raise RuntimeError(f"no passive gait for the design's shape: {fp.message}")
        en = energetics(fp, losses)
        # the premise check: the torque of the active orbit
        active = active_gait(fp, losses) if premise else None
    profile = stride_profile(
        shape,
        fp.apex,
        (fp.gamma_back, fp.gamma_front),
        leg_inertia=checks.leg_inertia,
        leg_com=checks.leg_com,
    )
    if profile is None:
        raise RuntimeError("the design's passive stride could not be sampled")
    speed_rms = profile.hip_speed_rms if demand is None else demand.speed_rms
    common: dict[str, Any] = dict(
        hip_speed=en.hip_speed_max if demand is None else demand.speed_peak,
        r=shape.r,
        p=shape.p,
        j=shape.j,
        factors=f,
        rho=rho,
        g=g,
    )
    catalogue = isinstance(drive, DrivePairs)
    if catalogue:
        if len(drive) != 1:
            raise ParameterError(f"drive has {len(drive)} pairs: a sheet is for one drive")
        ratio = float(continuous_over_peak(drive, f, limits)[0])
        c = reflected_inertia(drive.rotor_inertia_kg_m2, drive.reduction, target_mass, rho, checks)
        peak, rms = profile.hip_torque(en.hip_torque, checks.leg_mass_fraction, float(c[0]))
    else:
        ratio = float(f.tau_max) / float(f.tau_stall)
        peak, rms = profile.hip_torque(en.hip_torque, checks.leg_mass_fraction)  # no rotor data
    template = (rms, peak, en.hip_speed_max)
    if demand is not None:
        peak, rms = demand.torque_peak, demand.torque_rms
    tau = float(torque_demand(en.hip_torque, rms, peak, ratio, checks))
    if catalogue:
        s = size_pairs(drive, target_mass, limits=limits, hip_torque=tau, **common)
        used = limits.factors_of(drive, f, g=g)
        names = (
            drive.motor_order_code[0],
            drive.motor_series[0],
            drive.gearhead_order_code[0],
            drive.gearhead_series[0],
        )
        motor_data = (
            float(drive.torque_constant_Nm_per_A[0]),
            float(drive.terminal_resistance_ohm[0]),
        )
        parts: dict[str, Any] = dict(
            voltage=float(drive.motor_voltage_V[0]), sensorless=bool(drive.motor_sensorless[0])
        )
        if limits.own_ratings:  # the sheet's uses are against the limits the sizing used
            parts["speed_peak_limit"] = float(drive.peak_input_speed_rad_s[0] / drive.reduction[0])
    else:
        motor_mass, motor_size, reduction = drive
        s = size(target_mass, motor_mass, motor_size, reduction, hip_torque=tau, **common)
        used, names = f, ("custom", "scaling laws", "custom", "scaling laws")
        motor_data = (math.nan, math.nan)
        parts = {}
    continuous_limit = (
        float(np.ravel(used.tau_max)[0])
        * float(np.ravel(s.motor_mass)[0])
        * g
        * float(np.ravel(s.motor_size)[0])
        * float(np.ravel(s.reduction)[0])
        * float(np.ravel(s.efficiency)[0])
    )
    machine = MachineInputs(
        torque_mean=en.hip_torque,
        torque_active=active.hip_torque_with_ground if active and active.ok else math.nan,
        torque_rms=rms,
        torque_peak=peak,
        peak_limit=continuous_limit / ratio,
        safety_factor=checks.safety_factor,
        leg_mass_fraction=checks.leg_mass_fraction,
        leg_inertia=checks.leg_inertia,
        toe_gap=profile.toe_gap,
        hip_height=profile.hip_height,
        hip_angle=profile.hip_angle,
        torque_constant=motor_data[0],
        resistance=motor_data[1],
        cost_measure=check_cost(cost),
        speed_rms=speed_rms,
        torque_demand=checks.torque,
        **parts,
    )
    if demand is not None:
        machine = replace(
            machine,
            power=demand.power,
            torque_rms_all=demand.torque_rms_all,
            demand_model="machine model",
            template=template,
        )
    sheet = build_sheet(
        fp,
        en,
        s,
        used,
        drive_names=names,
        g=g,
        performance_index=performance_index,
        machine=machine,
    )
    return fp, en, sheet


def design_sheet(*args, **kwargs) -> DesignSheet:
    """The sheet of :func:`design_point` (same arguments)."""
    return design_point(*args, **kwargs)[2]
