"""What a design's headline must not hide: whether the target mass was reached, and whether the
chosen pair carries its hip demand by its own catalogue ratings.

* :func:`target_check`: the sheet's robot mass against the target. The thermal limit (eq. 52)
  caps the mass ratio (the robot comes out lighter), the gearhead speed limit (eq. 51) forces
  longer legs (heavier, by the density law); then the optimum is the closest reachable design,
  not a robot of the target mass.
* :func:`catalogue_ratings`: the chosen pair's continuous output torque, its max input speed
  (over the reduction, at the hip) and its motor line (eq. 46 with the catalogue's no-load
  speed and stall torque) against the sheet's hip demand. With the CATALOGUE limits
  (:class:`~quadbound.drive.DriveLimits`) the sizing holds every pair to these; with the
  FACTORS limits (the paper's scaling laws) the chosen pair may exceed them.

:func:`honest_fields` is what ``design.json`` carries of both (the command and the report add
it to :meth:`Design.to_json`).
"""

from __future__ import annotations

import math
from typing import Any

from ..drive import DriveLimits
from .index import MASS_TOLERANCE

RATING_TOLERANCE = 1e-9  # relative: a use of 1 + this still meets the rating (rounding)
TORQUE, PEAK = "continuous torque", "peak torque"
SPEED, LINE = "max input speed", "motor line (eq. 46)"
RMS_SPEED = "continuous input speed"


def target_check(design) -> dict:
    """``target_reached`` (the sheet's robot mass within MASS_TOLERANCE of the target) and, when
    not, ``reason``; ``heaviest_design``: the heaviest robot over the shapes' best drives (each
    shape's largest-payload pair), its shape, drive and payload."""
    import numpy as np

    s = design.optimum
    target, mass = float(s.target_mass), float(s.robot_mass)
    sh = design.shapes
    masses = sh["robot_mass"].values.reshape(-1)
    heaviest = math.nan
    where: dict[str, Any] | None = None
    if np.isfinite(masses).any():
        k = int(np.nanargmax(masses))
        heaviest = float(masses[k])
        at = dict(zip(sh.status.dims, np.unravel_index(k, sh.status.shape), strict=True))
        pair = int(sh["drive"].values.reshape(-1)[k])
        where = {d: float(sh[d].values[i]) for d, i in at.items()}
        where.update(
            robot_mass=heaviest,
            payload=float(sh["payload"].values.reshape(-1)[k]),
            motor=str(design.pairs.motor_order_code[pair]),
            gearhead=str(design.pairs.gearhead_order_code[pair]),
        )
    reached = abs(mass / target - 1.0) <= MASS_TOLERANCE
    out: dict[str, Any] = {
        "target_reached": bool(reached),
        "reason": None,
        "heaviest_design": where,
    }
    if reached:
        return out
    drive = f"{s.motor} + {s.gearhead} ({s.motor_series}, {s.gearhead_series})"
    if mass < target:
        why = (
            f"the thermal limit (eq. 52) caps the mass ratio at M_max = {s.mass_ratio_max:.4g}: "
            f"with the chosen drive, {drive}, m_m = {s.motor_mass:.4g} kg, the hip demand's "
            f"continuous torque allows a robot of at most {mass:.4g} kg"
        )
    else:
        why = (
            f"the gearhead speed limit (eq. 51) needs a length ratio of at least "
            f"L_min = {s.length_ratio_min:.4g}, and the density law makes that robot "
            f"{mass:.4g} kg with {drive}"
        )
    out["reason"] = (
        f"target mass {target:g} kg not reached: the design (max P.I.) is {mass:.4g} kg "
        f"({mass / target - 1:+.1%}) because {why}"
    )
    if where is not None and abs(heaviest / mass - 1) > MASS_TOLERANCE:
        shape = ", ".join(f"{d} = {v:.4g}" for d, v in where.items() if d in sh.status.dims)
        out["reason"] += (
            f"; the heaviest of the shapes' best drives is {heaviest:.4g} kg ({shape}, "
            f"{where['motor']} + {where['gearhead']}, payload {where['payload']:.4g} kg)"
        )
    return out


def sized_torque(design) -> float:
    """The hip torque (N m, per physical hip) the optimum's sizing held against the continuous
    rating (:func:`held_torque` of the design's sheet and checks)."""
    return held_torque(design.optimum, getattr(design.inputs, "checks", None))


def held_torque(sheet, checks) -> float:
    """The hip torque (N m, per physical hip) a sizing held against the continuous rating:
    :func:`quadbound.design.checks.torque_demand` of the sheet's mean, RMS and peak torques
    (the safety factor times the mean, or times max(RMS, peak x continuous / peak limit)); the
    sheet's motor load of eq. (46) is at this torque."""
    from .checks import MachineChecks, torque_demand

    s = sheet
    ratio = s.hip_torque_limit / s.hip_torque_peak_limit
    if not math.isfinite(ratio):
        ratio = 0.0
    checks = checks or MachineChecks()
    return float(torque_demand(s.hip_torque, s.hip_torque_rms, s.hip_torque_peak, ratio, checks))


def catalogue_ratings(design) -> dict | None:
    """The chosen pair's catalogue ratings at the hip against the sheet's demand, with its
    safety factor: ``torque_use`` (RMS torque, or the mean with the MEAN torque demand, over
    the continuous output rating), ``peak_torque_use`` (peak torque over the peak rating; NaN
    with the MEAN demand, which does not check it), ``speed_use`` (peak hip speed / (intermittent
    input speed / reduction)), ``rms_speed_use`` (RMS hip speed / (continuous input speed /
    reduction)), ``motor_load`` (eq. 46 at the sized torque with the catalogue's no-load speed,
    stall torque and efficiency), the demands, the ratings and ``exceeded`` (names of the uses
    over 1)."""
    from .checks import TorqueDemand

    i = design.optimum_index.get("pair")
    if i is None:
        return None
    s, pairs = design.optimum, design.pairs
    i_g, n_g = float(pairs.reduction[i]), float(pairs.efficiency[i])
    torque = float(pairs.output_cont_torque_Nm[i])
    peak = float(pairs.output_peak_torque_Nm[i])
    speed = float(pairs.max_input_speed_rad_s[i]) / i_g  # continuous
    peak_speed = float(pairs.peak_input_speed_rad_s[i]) / i_g  # intermittent
    demand = sized_torque(design)  # what the sizing held against the continuous limit
    checks = getattr(design.inputs, "checks", None)
    stride = checks is None or checks.torque == TorqueDemand.STRIDE
    continuous = s.safety_factor * (s.hip_torque_rms if stride else s.hip_torque)
    load = i_g * s.hip_speed / float(pairs.no_load_speed_rad_s[i]) + demand / (
        i_g * n_g * float(pairs.stall_torque_Nm[i])
    )
    uses = {
        TORQUE: continuous / torque,
        PEAK: s.safety_factor * s.hip_torque_peak / peak if stride else math.nan,
        SPEED: s.hip_speed / peak_speed,
        RMS_SPEED: s.hip_speed_rms / speed,
        LINE: load,
    }
    exceeded = [k for k, v in uses.items() if math.isfinite(v) and v > 1 + RATING_TOLERANCE]
    if math.isfinite(load) and load >= 1 and LINE not in exceeded:
        exceeded.append(LINE)
    return {
        "limits": str(design.inputs.limits),
        "motor": str(s.motor),
        "gearhead": str(s.gearhead),
        "torque_use": uses[TORQUE],
        "peak_torque_use": uses[PEAK],
        "speed_use": uses[SPEED],
        "rms_speed_use": uses[RMS_SPEED],
        "motor_load": load,
        "hip_torque_Nm": continuous,
        "hip_torque_peak_Nm": s.safety_factor * s.hip_torque_peak,
        "safety_factor": s.safety_factor,
        "hip_torque_rating_Nm": torque,
        "hip_torque_peak_rating_Nm": peak,
        "hip_speed_rating_rad_s": peak_speed,
        "hip_speed_continuous_rating_rad_s": speed,
        "efficiency": n_g,
        "exceeded": exceeded,
    }


# the ratings a use is measured against: (exceeded key, what, use, rating, its value, unit)
_RATED = (
    (TORQUE, "hip torque", "torque_use", "continuous rating", "hip_torque_rating_Nm", "N m"),
    (PEAK, "peak hip torque", "peak_torque_use", "peak rating", "hip_torque_peak_rating_Nm", "N m"),
    (
        SPEED,
        "peak hip speed",
        "speed_use",
        "intermittent input speed",
        "hip_speed_rating_rad_s",
        "rad/s",
    ),
    (
        RMS_SPEED,
        "rms hip speed",
        "rms_speed_use",
        "continuous input speed",
        "hip_speed_continuous_rating_rad_s",
        "rad/s",
    ),
)


def ratings_message(ratings: dict | None) -> str | None:
    """One warning line when the chosen pair exceeds its catalogue ratings, else None."""
    if not ratings or not ratings["exceeded"]:
        return None
    parts = [
        f"{what} {ratings[use]:.3g}x its {rating} ({ratings[limit]:.4g} {unit} at the hip)"
        for key, what, use, rating, limit, unit in _RATED
        if key in ratings["exceeded"]
    ]
    if LINE in ratings["exceeded"]:
        parts.append(
            f"motor load {ratings['motor_load']:.3g} >= 1 on the catalogue motor's line (eq. 46)"
        )
    how = (
        "the sizing used --limits factors (the paper's scaling laws), not the pair's data "
        "sheet; --limits catalogue holds every pair to its own ratings"
        if ratings["limits"] == DriveLimits.FACTORS
        else "check the catalogue data"
    )
    return (
        f"warning: the chosen pair {ratings['motor']} + {ratings['gearhead']} exceeds its own "
        f"catalogue ratings: {'; '.join(parts)}. {how[0].upper()}{how[1:]}."
    )


def honest_fields(design) -> dict:
    """design.json's ``target_reached``, ``reason``, ``heaviest_design`` and
    ``catalogue_ratings``."""
    return {**target_check(design), "catalogue_ratings": catalogue_ratings(design)}
