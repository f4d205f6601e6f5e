"""The design against the paper's Table 4: the table, the facts behind the difference, the
catalogue check of the chosen pair."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..design.details import OptimumDetails

import math

import numpy as np

from ..design.honest import (
    catalogue_ratings,
    sized_torque,
)


def compare_with_table4(design, chosen: OptimumDetails) -> dict:
    """Where the optimum differs from the paper's Table 4, and what the design's own data say
    about why: the ranges of cost and payload over the feasible shapes, the P.I. terms' spans,
    e* along p, the paper's shape on this grid and the paper's drive at the optimum's demand."""
    from ..drive import TABLE4_PRINTED
    from ..drive.table4 import TABLE4_MOTOR_MASS

    s, sh, inputs = design.optimum, design.shapes, design.inputs
    t4 = {**TABLE4_PRINTED, "motor_mass": TABLE4_MOTOR_MASS}
    rows = [
        ("r", "leg relative stiffness r", t4["r"], s.r, "-"),
        ("p", "hip separation p", t4["p"], s.p, "-"),
        ("motor_mass", "motor mass m_m", t4["motor_mass"], s.motor_mass, "kg"),
        ("motor_size", "motor size s_m", t4["motor_size"] * 1e3, s.motor_size * 1e3, "mm"),
        ("reduction", "reduction g_p", t4["reduction"], s.reduction, "-"),
        ("payload", "payload m_p", t4["payload"], s.payload, "kg"),
        ("leg_length", "leg length l_0", t4["leg_length"] * 1e3, s.leg_length * 1e3, "mm"),
        ("leg_stiffness", "leg stiffness k (one leg)", t4["leg_stiffness"], s.leg_stiffness, "N/m"),
        (
            "body_length",
            "body length, hip to hip",
            t4["body_length"] * 1e3,
            s.body_length * 1e3,
            "mm",
        ),
        (
            "inertia",
            "pitch inertia J = j m d^2, d = p l0 (paper: its printed m (2d)^2 = "
            f"{t4['inertia']:g} kg m^2 / 4, j = 1)",
            t4["inertia"] / 4,
            s.inertia,
            "kg m^2",
        ),
    ]
    table = [
        dict(key=k, label=label, paper=a, design=b, unit=u, ratio=b / a if a else math.nan)
        for k, label, a, b, u in rows
    ]
    from ..design.checks import COSTS

    cost = sh[COSTS[inputs.cost]].where(np.isfinite(sh.payload))  # the measure the P.I. used
    payload = sh.payload
    c = cost.values[np.isfinite(cost.values)]
    m = payload.values[np.isfinite(payload.values)]
    w_e, w_p = inputs.weights
    facts = dict(
        n_feasible=int(c.size),
        n_shapes=int(sh.status.size),
        cost_min=float(c.min()),
        cost_max=float(c.max()),
        payload_min=float(m.min()),
        payload_max=float(m.max()),
        payload_spread=float(m.max() / m.min() - 1),
        cost_spread=float(c.max() / c.min() - 1),
        cost_term_span=float(w_e * (1 - c.min() / c.max())),
        payload_term_span=float(w_p * (1 - m.min() / m.max())),
        w_e=w_e,
        w_p=w_p,
        cost_measure=inputs.cost,
    )
    facts.update(_along_p(design, cost))
    facts.update(_paper_shape(design, cost))
    facts.update(_paper_drive(design, chosen))
    return dict(table=table, facts=facts, catalogue=catalogue_check(design))


def catalogue_check(design) -> list[dict]:
    """The chosen pair's hip limits by the sizing (scaling laws or ratings, as ``limits``) and
    by its catalogue ratings (motor continuous torque x reduction x efficiency, max input
    speed / reduction), against the hip demand."""
    s, pairs = design.optimum, design.pairs
    i = design.optimum_index.get("pair")
    if i is None:
        return []
    i_g, n_g = float(pairs.reduction[i]), float(pairs.efficiency[i])
    law_gear_mass = s.drive_mass / 4 - s.motor_mass
    return [
        dict(
            label="continuous hip torque limit (demand: the torque the sizing held)",
            unit="N m",
            sizing=s.hip_torque_limit,
            catalogue=float(pairs.max_cont_torque_Nm[i]) * i_g * n_g,
            demand=sized_torque(design),
        ),
        dict(
            label="hip speed limit",
            unit="rad/s",
            sizing=s.hip_speed_limit,
            catalogue=float(pairs.max_input_speed_rad_s[i]) / i_g,
            demand=s.hip_speed,
        ),
        dict(
            label="gearhead efficiency",
            unit="-",
            sizing=s.efficiency,
            catalogue=n_g,
            demand=math.nan,
        ),
        dict(
            label="gearhead mass",
            unit="kg",
            sizing=law_gear_mass,
            catalogue=float(pairs.gearhead_mass_kg[i]),
            demand=math.nan,
        ),
    ]


def _along_p(design, cost) -> dict:
    """e* along p: its ratio between the largest and the smallest p of the grid at the
    optimum's r, against the ratio of p (the 2p factor of eq. 40), and how often it rises."""
    sh = design.shapes
    if "p" not in sh.status.dims or sh.sizes["p"] < 2:
        return {}
    rising = np.diff(cost.transpose(..., "p").values, axis=-1)
    ok = np.isfinite(rising)
    at_r = {"r": design.optimum.r} if "r" in sh.status.dims else {}
    row = cost.sel(at_r, method="nearest") if at_r else cost
    row = row.squeeze()
    good = np.isfinite(row.values)
    if good.sum() < 2:
        return {}
    pv, ev = row.p.values[good], row.values[good]
    rate = sh.total_loss / sh.stride_time
    rate = (rate.sel(at_r, method="nearest") if at_r else rate).squeeze().values[good]
    return dict(
        p_steps=int(ok.sum()),
        p_steps_rising=int((rising[ok] > 0).sum()),
        p_low=float(pv[0]),
        p_high=float(pv[-1]),
        cost_ratio_p=float(ev[-1] / ev[0]),
        power_ratio_p=float(rate[-1] / rate[0]),
        p_ratio=float(pv[-1] / pv[0]),
        optimum_at_p_edge=bool(np.isclose(design.optimum.p, sh.p.values.min())),
        grid_p_min=float(sh.p.values.min()),
    )


def _paper_shape(design, cost) -> dict:
    """The grid point nearest the paper's (r, p) = (25, 0.7431): its cost, payload, P.I., rank."""
    from ..drive import TABLE4_PRINTED

    sh = design.shapes
    if not {"r", "p"} <= set(sh.status.dims):
        return {}
    near = sh.sel(r=TABLE4_PRINTED["r"], p=TABLE4_PRINTED["p"], method="nearest")
    pi = sh.performance_index.values
    value = float(near.performance_index)
    rank = int((pi[np.isfinite(pi)] > value).sum()) + 1 if math.isfinite(value) else -1
    return dict(
        near_r=float(near.r),
        near_p=float(near.p),
        near_cost=float(cost.sel(r=near.r, p=near.p)),
        near_payload=float(near.payload),
        near_pi=value,
        near_rank=rank,
    )


def _paper_drive(design, chosen: OptimumDetails) -> dict:
    """The paper's drive (0.190 kg, 34.08 mm, g_p 43, mass law 54) sized at the optimum (by the
    design: ``chosen.table4_drive``) beside the optimum's own drive."""
    s, t4 = design.optimum, chosen.table4_drive
    ratings = catalogue_ratings(design) or {}
    return dict(
        paper_drive_payload=t4["payload"],
        paper_drive_mass=t4["drive_mass"],
        paper_drive_robot_mass=t4["robot_mass"],
        paper_drive_load=t4["motor_load"],
        drive_mass=s.drive_mass,
        torque_use=s.torque_use,
        speed_use=s.speed_use,
        rated_torque_use=ratings.get("torque_use", math.nan),
        rated_speed_use=ratings.get("speed_use", math.nan),
    )


# --- html ---------------------------------------------------------------------------------------
