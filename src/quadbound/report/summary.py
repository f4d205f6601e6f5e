"""Per-stride numbers of a simulated trajectory, as plain JSON-ready data."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..gait import Trajectory
from ..model import Robot, units

LEGS = ("back", "front")
APEX_KEYS = ("y", "theta", "xdot", "thetadot")
SI_APEX_KEYS = ("height_m", "pitch_rad", "speed_m_s", "pitch_rate_rad_s")


def _clean(values) -> list:
    """Floats for JSON: NaN and infinities become None."""
    return [float(v) if math.isfinite(v) else None for v in np.asarray(values, float).ravel()]


def _per_leg(values) -> dict:
    values = np.asarray(values, float).reshape(-1, 2)
    return {leg: _clean(values[:, i]) for i, leg in enumerate(LEGS)}


def stride_table(traj: Trajectory) -> dict:
    """Arrays per completed stride (dimensionless): apex reached, stride time, distance, events.

    Event times are measured from the apex that starts each stride, as in ``stride_map``.
    """
    n = traj.strides
    ends = np.asarray(traj.stride_end, float)
    starts = np.concatenate([[0.0], ends[:-1]])
    if n:
        # the apex ending stride i is sampled exactly at its time (the first sample at that time)
        end_index = np.clip(np.searchsorted(traj.time, ends, side="left"), 0, len(traj.time) - 1)
        apex = traj.state[end_index][:, [1, 2, 3, 5]]
        x_end = traj.state[end_index, 0]
    else:
        apex = np.empty((0, 4))
        x_end = np.empty(0)
    x_start = np.concatenate([traj.state[:1, 0], x_end[:-1]]) if n else np.empty(0)
    return {
        "apex": apex,
        "stride_time": ends - starts,
        "distance": x_end - x_start,
        "touchdown_time": traj.touchdown_time[:n] - starts[:, None],
        "liftoff_time": traj.liftoff_time[:n] - starts[:, None],
    }


def trajectory_summary(traj: Trajectory, robot: Robot | None = None) -> dict:
    """A JSON-ready summary of a run: status, phases, and the numbers of each completed stride.

    Dimensionless numbers (angles in rad) at the top level; with a ``robot`` an ``si`` entry adds
    the same numbers in SI units (m, s, m/s, rad/s).
    """
    table = stride_table(traj)
    apex = table["apex"]
    summary: dict[str, Any] = {
        "status": traj.status.label,
        "message": traj.status.message,
        "strides_completed": traj.strides,
        "shape": traj.shape.to_dict(),
        "gamma_touchdown": dict(zip(LEGS, map(float, traj.gamma_touchdown), strict=True)),
        "start": dict(zip(APEX_KEYS, _clean(traj.state[0, [1, 2, 3, 5]]), strict=True))
        if len(traj.time)
        else None,
        "phases": list(traj.phases),
        "apex": {key: _clean(apex[:, q]) for q, key in enumerate(APEX_KEYS)},
        "stride_time": _clean(table["stride_time"]),
        "distance": _clean(table["distance"]),
        "touchdown_time": _per_leg(table["touchdown_time"]),
        "liftoff_time": _per_leg(table["liftoff_time"]),
    }
    if robot is not None:
        si_apex = units.apex_to_si(robot, units.ApexState(*apex.T))
        start = summary["start"]
        summary["si"] = {
            "robot": robot.to_dict(),
            "start": None
            if start is None
            else dict(
                zip(
                    SI_APEX_KEYS,
                    units.apex_to_si(robot, units.ApexState(**start)),
                    strict=True,
                )
            ),
            "apex": {key: _clean(value) for key, value in zip(SI_APEX_KEYS, si_apex, strict=True)},
            "stride_time_s": _clean(units.time_to_si(robot, table["stride_time"])),
            "distance_m": _clean(units.length_to_si(robot, table["distance"])),
            "touchdown_time_s": _per_leg(units.time_to_si(robot, table["touchdown_time"])),
            "liftoff_time_s": _per_leg(units.time_to_si(robot, table["liftoff_time"])),
        }
    return summary
