"""The checks of the paper's design guidelines (section 7), built from the generic checks of
:mod:`.checks` on the maps of the figures each rests on (the findings': :mod:`.claims`)."""

from __future__ import annotations

import math

import numpy as np

from .checks import _missing, _optimum_rows
from .maprows import _g, _relative, _span, matrix, row_minima, row_minimum, stride_times, zero_index
from .parameters import PARAMETERS
from .verdicts import COST, REL_TOL, Check, fraction_verdict

NEAR_OPTIMAL = 0.05  # Guideline 2: "close to its efficient function": within 5 % of the optimum
SUFFICIENT_RANGE = 0.20  # ... over a band of speeds at least 20 % of the optimal speed wide
CONSECUTIVE_GAP = 0.01  # Guideline 3: the consecutive choice within 1 % of the joint optimum


def _guideline1(maps):
    claim3 = "Fig. 3 fixes the pitch rate (0) and gives one interior optimal r there"
    checks = []
    missing = _missing((3,), maps, claim3)
    if missing:
        checks.append(missing)
    else:
        wv, rv, data, mins = row_minima(maps[3], COST, "pitch_rate", "r")
        w_opt = row_minima(maps[3], COST, "r", "pitch_rate")[3]
        iz = zero_index(wv)
    if not missing and iz is None:
        checks.append(Check(claim3, "inconclusive", "the pitch-rate grid has no 0 (Fig. 3)", {}))
    elif not missing:
        zero_rows = sum(m.index == iz and m.where != "other branch" for m in w_opt)
        m = mins[iz]
        good = m.where == "interior" and m.local_minima == 1
        checks.append(
            Check(
                claim3,
                "agree" if good and zero_rows == len(w_opt) else "partly" if good else "disagree",
                f"pitch rate {_g(wv[iz])} optimal at {zero_rows} of {len(w_opt)} r rows; there "
                f"r = {_g(m.refined)} ({m.where}, {m.local_minima} local minimum"
                f"{'s' if m.local_minima != 1 else ''} in r)",
                {
                    "figure": 3,
                    "r_opt": m.refined,
                    "where": m.where,
                    "local_minima": m.local_minima,
                    "rows_at_zero": zero_rows,
                },
            )
        )
    claim4 = "Fig. 4 then gives one interior optimal r for each r_g"
    missing = _missing((4,), maps, claim4)
    if missing:
        checks.append(missing)
    else:
        yv, xv, data, mins = _optimum_rows(maps[4], COST, "ground_stiffness", "r")
        good = [m.where == "interior" and m.local_minima == 1 for m in mins]
        solved = [m.where != "no gait" for m in mins]
        edge = [yv[k] for k, m in enumerate(mins) if m.where == "edge"]
        shows = f"a single interior optimal r at {sum(good)} of {sum(solved)} r_g rows (Fig. 4)"
        if edge:
            shows += f"; at the end of the r range for r_g {_span(edge)}"
        checks.append(
            Check(
                claim4,
                fraction_verdict(sum(good), sum(solved)),
                shows,
                {
                    "figure": 4,
                    "single_interior": int(sum(good)),
                    "rows": int(sum(solved)),
                    "edge_rows_ground_stiffness": edge,
                },
            )
        )
    return tuple(checks)


def _guideline2(maps):
    claim = (
        f"near-optimal (within {100 * NEAR_OPTIMAL:g} %) over a band of Fr at least "
        f"{100 * SUFFICIENT_RANGE:g} % of the optimal Fr wide, for every r (Fig. 6)"
    )
    missing = _missing((6,), maps, claim)
    if missing:
        return (missing,)
    rv, fv, data = matrix(maps[6], COST, "r", "froude")
    widths, rel, hits, rows = [], [], 0, 0
    for row in data:
        m = row_minimum(fv, row)
        if m.where == "no gait":
            continue
        rows += 1
        near = np.isfinite(row) & (row <= m.value * (1 + NEAR_OPTIMAL))
        lo = hi = m.index  # the contiguous band around the optimum
        while lo > 0 and near[lo - 1]:
            lo -= 1
        while hi < len(row) - 1 and near[hi + 1]:
            hi += 1
        width = float(fv[hi] - fv[lo])
        widths.append(width)
        rel.append(width / m.x)
        hits += width >= SUFFICIENT_RANGE * m.x
    checks = [
        Check(
            claim,
            fraction_verdict(hits, rows),
            f"cost within {100 * NEAR_OPTIMAL:g} % of the optimum over Fr bands {_span(widths)} "
            f"wide ({_span(100 * np.array(rel))} % of the optimal Fr); wide enough at {hits} of "
            f"{rows} r rows",
            {"figure": 6, "band_width": widths, "band_width_relative": rel},
        )
    ]
    # one nominal speed for every stiffness: the Fr whose worst excess over the rows is least
    excess = data / np.nanmin(data, axis=1, keepdims=True) - 1.0
    worst = np.where(np.isfinite(excess).all(axis=0), excess.max(axis=0, initial=-np.inf), np.inf)
    if np.isfinite(worst).any():
        k = int(np.argmin(worst))
        checks.append(
            Check(
                f"one nominal Fr near-optimal for every r (within {100 * NEAR_OPTIMAL:g} %)",
                "agree" if worst[k] <= NEAR_OPTIMAL else "disagree",
                f"nominal Fr = {_g(fv[k])}: at most {100 * worst[k]:.1f} % above each r's "
                f"optimum over r {_span(rv)}",
                {"froude_nominal": fv[k], "worst_excess": worst[k]},
                core=False,
            )
        )
    return tuple(checks)


def _guideline3(maps):
    claim = "Fig. 8 gives an interior optimal p at the r chosen by Guideline 1 (Fig. 4)"
    missing = _missing((4, 8), maps, claim)
    if missing:
        return (missing,)
    ds4, ds8 = maps[4], maps[8]
    rg = float(ds8.attrs.get("ground_stiffness", math.nan))
    gv, rv4, d4 = matrix(ds4, COST, "ground_stiffness", "r")
    k = int(np.argmin(np.abs(gv - rg))) if math.isfinite(rg) else len(gv) // 2
    t4 = stride_times(ds4, "ground_stiffness", "r")
    m4 = row_minimum(rv4, d4[k], None if t4 is None else t4[k])
    rv, pv, d8 = matrix(ds8, COST, "r", "p")
    if m4.where == "no gait" or not np.isfinite(d8).any():
        return (Check(claim, "inconclusive", "no gait on the maps", {}),)
    ir = int(np.argmin(np.abs(rv - m4.x)))
    t8 = stride_times(ds8, "r", "p")
    m8 = row_minimum(pv, d8[ir], None if t8 is None else t8[ir])
    checks = [
        Check(
            claim,
            "agree" if m8.where == "interior" else "disagree",
            f"Guideline 1 (Fig. 4, r_g = {_g(gv[k])}): r = {_g(m4.x)} ({m4.where}); Fig. 8 at "
            f"r = {_g(rv[ir])}: optimal p = {_g(m8.x)} ({m8.where}; p range {_span(pv)})",
            {
                "ground_stiffness": gv[k],
                "r_chosen": m4.x,
                "where_r": m4.where,
                "p_opt": m8.x,
                "where_p": m8.where,
            },
        )
    ]
    best = float(np.nanmin(d8))
    gap = _relative(m8.value, best)
    checks.append(
        Check(
            "the consecutive choice (r, then p) reaches the joint optimum of Fig. 8",
            "agree" if gap <= CONSECUTIVE_GAP else "disagree",
            f"cost at (r {_g(rv[ir])}, p {_g(m8.x)}) is {100 * gap:.2f} % above Fig. 8's "
            "global minimum",
            {"gap": gap},
            core=False,
        )
    )
    # the two maps share a line when their fixed values agree (Fig. 4 at p, Fig. 8 at r_g)
    p4 = float(ds4.attrs.get("p", math.nan))
    held = [n for n in PARAMETERS if n not in ("r", "p", "ground_stiffness")]  # both maps'
    same = all(
        math.isclose(float(ds4.attrs.get(n, math.nan)), float(ds8.attrs.get(n, math.nan)))
        for n in held
    ) and math.isclose(gv[k], rg)
    ip = int(np.argmin(np.abs(pv - p4))) if math.isfinite(p4) else -1
    if same and ip >= 0 and math.isclose(pv[ip], p4) and np.array_equal(rv, rv4):
        a, b = d4[k], d8[:, ip]
        both = np.isfinite(a) & np.isfinite(b)
        diff = float(np.max(np.abs(a[both] - b[both]) / np.abs(b[both]))) if both.any() else 0
        checks.append(
            Check(
                "(consistency) Fig. 4 and Fig. 8 agree where they overlap",
                "agree" if diff <= 1e3 * REL_TOL else "disagree",
                f"Fig. 4 at r_g {_g(rg)} and Fig. 8 at p {_g(p4)} differ by at most "
                f"{diff:.1e} (relative) over {int(both.sum())} r values",
                {"max_relative_difference": diff},
                core=False,
            )
        )
    return tuple(checks)
