"""The checks of each finding of the paper's section 7 (its guidelines': :mod:`.guidelines`),
built from the generic checks of :mod:`.checks` on the maps of the figures each rests on."""

from __future__ import annotations

import math

import numpy as np

from .checks import (
    _curvature_check,
    _depends_check,
    _interior_check,
    _law_check,
    _linear_check,
    _locus,
    _missing,
    _monotone_check,
    _rising_away_from_zero,
    _zero_pitch_check,
)
from .maprows import (
    _g,
    _span,
    matrix,
    row_minima,
    row_minimum,
    stride_times,
    zero_index,
)
from .verdicts import COST, GDSR, MDSR, NAMES, REL_TOL, Check, combine, fraction_verdict

FROUDE_RANGE = (1.5, 2.4)  # Finding 4's text: "the range of optimal forward speed"


def _finding1(maps):
    claim = "an optimal r inside the studied (biological) range 10-30"
    missing = _missing((3,), maps, claim)
    if missing:
        return (missing,)
    ds = maps[3]
    wv, rv, data, mins = row_minima(ds, COST, "pitch_rate", "r")
    iz = zero_index(wv)
    ok = np.isfinite(data)
    pronk_claim = "optimal r of the pronk (pitch rate 0) inside the range"
    if iz is None:
        pronk = Check(pronk_claim, "inconclusive", "the pitch-rate grid has no 0 (Fig. 3)", {})
    else:
        m = mins[iz]
        pronk = Check(
            pronk_claim,
            "inconclusive"
            if m.where == "no gait"
            else "agree"
            if m.where == "interior"
            else "disagree",
            f"pronk (pitch rate {_g(wv[iz])}): optimal r = {_g(m.x)} (refined {_g(m.refined)}), "
            f"{m.where}, in r {_span(rv)} (Fig. 3)",
            {"pitch_rate": wv[iz], "r_opt": m.x, "r_opt_refined": m.refined, "where": m.where},
        )
    checks = [pronk]
    if ok.any():
        flat = np.where(ok, data, np.inf)
        iw, ir = np.unravel_index(int(np.argmin(flat)), data.shape)
        gm = mins[iw]
        checks.append(
            Check(
                "global minimum of the cost at an interior r",
                "agree" if gm.where == "interior" else "disagree",
                f"global minimum {_g(data[iw, ir])} at r = {_g(rv[ir])}, pitch rate "
                f"{_g(wv[iw])} ({gm.where} in r)",
                {"r": rv[ir], "pitch_rate": wv[iw], "cost": data[iw, ir], "where": gm.where},
            )
        )
    checks.append(
        _interior_check(
            3,
            maps,
            COST,
            "pitch_rate",
            "r",
            "optimal r inside the range at every pitch rate",
            core=False,
        )
    )
    checks.append(
        _monotone_check(
            3,
            maps,
            MDSR,
            "pitch_rate",
            "r",
            "decreasing",
            "MDSR is reduced for larger r (text before Finding 1)",
        )
    )
    checks.append(
        _monotone_check(
            3,
            maps,
            GDSR,
            "pitch_rate",
            "r",
            "increasing",
            "GDSR is minimized for the smallest r (text before Finding 1)",
        )
    )
    return tuple(checks)


def _finding2(maps):
    return (
        _zero_pitch_check(3, maps, "r"),
        _zero_pitch_check(7, maps, "p"),
        _zero_pitch_check(9, maps, "j"),
        _curvature_check(
            3,
            maps,
            MDSR,
            "r",
            "pitch_rate",
            "convex",
            "MDSR is convex in pitch rate (text before Finding 2)",
        ),
        _curvature_check(
            3,
            maps,
            GDSR,
            "r",
            "pitch_rate",
            "concave",
            "GDSR is concave in pitch rate (text before Finding 2)",
        ),
        _rising_away_from_zero(3, maps, "r"),
    )


def _damping_shift_check(maps) -> Check:
    claim = "the optimal r moves right when b* increases (Fig. 5)"
    missing = _missing((5,), maps, claim, core=False)
    if missing:
        return missing
    ds = maps[5]
    bs = np.asarray(ds["leg_damping"].values, float)
    loci = [_locus(ds.sel(leg_damping=b), "r", "ground_stiffness") for b in bs]
    yv, xv = loci[0][0], loci[0][1]
    step = float(np.min(np.diff(xv)))
    rows = hits = 0
    saturated = 0
    for k in range(len(yv)):
        inside = [lc[2][k] for lc in loci]
        if not all(inside):
            saturated += 1
            continue
        rows += 1
        opt = np.array([lc[3][k] for lc in loci])
        hits += bool((np.diff(opt) > -0.5 * step).all() and opt[-1] - opt[0] > 0.5 * step)
    shows = (
        f"optimal r rises with b* ({_span(bs)}) at {hits} of {rows} r_g rows where every b* "
        f"has an interior optimum ({saturated} rows left out: an optimum at the range's end)"
    )
    return Check(
        claim,
        fraction_verdict(hits, rows),
        shows,
        {"figure": 5, "rows": rows, "rising": hits, "left_out": saturated},
        core=False,
    )


def _damping_loci_check(maps) -> Check:
    claim = "the optimal r depends on r_g for every b* (Fig. 5)"
    missing = _missing((5,), maps, claim)
    if missing:
        return missing
    ds = maps[5]
    parts, verdicts, evidence = [], [], {}
    for b in np.asarray(ds["leg_damping"].values, float):
        c = _depends_check(5, {5: ds.sel(leg_damping=b)}, "r", "ground_stiffness", claim)
        verdicts.append(c.verdict)
        ev = c.evidence
        evidence[f"b*={b:g}"] = ev
        if c.verdict == "inconclusive":
            parts.append(f"b* {b:g}: {c.shows}")
            continue
        ys, xs = ev["ground_stiffness"], ev["r_opt"]
        end = ev["at_range_end"]
        tail = (
            f"; at the r range's end ({_span([e['r'] for e in end])}) for r_g "
            f"{_span([e['ground_stiffness'] for e in end])}"
            if end
            else ""
        )
        parts.append(
            f"b* {b:g}: r {_g(xs[0])} to {_g(xs[-1])} over r_g {_g(ys[0])} to {_g(ys[-1])}{tail}"
        )
    shows = "Fig. 5: " + "; ".join(parts)
    verdict = combine([Check(claim, v, "") for v in verdicts])
    return Check(claim, verdict, shows, evidence)


def _damping_laws_check(maps) -> Check:
    """The ratio law of Fig. 4 on each locus of Fig. 5 (one per b*): which law wins there."""
    claim = "a leg-to-ground stiffness ratio on every locus of Fig. 5"
    missing = _missing((5,), maps, claim, core=False)
    if missing:
        return missing
    ds, parts, verdicts, evidence = maps[5], [], [], {}
    for b in np.asarray(ds["leg_damping"].values, float):
        c = _law_check(
            5, maps, "r", "ground_stiffness", claim, core=False, sel={"leg_damping": float(b)}
        )
        verdicts.append(c.verdict)
        ev = c.evidence
        evidence[f"b*={b:g}"] = {k: ev.get(k) for k in ("winner", "bic_margin")}
        if "winner" in ev:
            rows = len(ev["ground_stiffness"])
            parts.append(
                f"b* {b:g}: {ev['winner']} ({rows} rows, BIC margin {_g(ev['bic_margin'])})"
            )
        else:
            parts.append(f"b* {b:g}: too few interior optima")
    shows = "Fig. 5, the law that wins: " + "; ".join(parts)
    return Check(
        claim, combine([Check(claim, v, "") for v in verdicts]), shows, evidence, core=False
    )


def _finding3(maps):
    return (
        _depends_check(4, maps, "r", "ground_stiffness", "the optimal r depends on r_g (Fig. 4)"),
        _damping_loci_check(maps),
        _law_check(
            4,
            maps,
            "r",
            "ground_stiffness",
            "a leg-to-ground stiffness ratio: the optimal r proportional to r_g (Fig. 4)",
        ),
        _damping_shift_check(maps),
        _damping_laws_check(maps),
    )


def _finding4(maps):
    checks = [
        _interior_check(
            6, maps, COST, "r", "froude", "an optimal Fr inside the range for every r (Fig. 6)"
        ),
    ]
    claim = "the optimal speeds lie between Fr 1.5 and 2.4 (text before Finding 4, Fig. 6)"
    missing = _missing((6,), maps, claim)
    if missing:
        checks.append(missing)
    else:
        rv, fv, keep, refined, grid, mins = _locus(maps[6], "froude", "r")
        solved = np.array([m.where != "no gait" for m in mins], bool)
        lo, hi = FROUDE_RANGE
        opt = refined[keep]  # only an interior optimum can support the claim
        inside = (opt >= lo - 1e-9) & (opt <= hi + 1e-9)
        within = int(inside.sum())
        total = int(solved.sum())
        shows = (
            f"optimal Fr {_span(opt)} at the {int(keep.sum())} interior rows, r {_span(rv)}; "
            f"in {lo:g}-{hi:g} at {within} of {total} rows"
        )
        others = {}
        for m in mins:
            if m.where not in ("interior", "no gait"):
                others[m.where] = others.get(m.where, 0) + 1
        if others:
            shows += " (not counted: " + ", ".join(f"{c} at {w}" for w, c in others.items()) + ")"
        checks.append(
            Check(
                claim,
                fraction_verdict(within, total),
                shows,
                {
                    "figure": 6,
                    "froude_opt": opt,
                    "in_range": within,
                    "rows": total,
                    "claimed_range": [lo, hi],
                    "not_counted": others,
                },
            )
        )
        checks.append(_linear_check(6, maps, "froude", "r", "the optimal speeds lie on a line"))
    return tuple(checks)


def _finding5(maps):
    checks = [
        _interior_check(
            7,
            maps,
            COST,
            "pitch_rate",
            "p",
            "an optimal p inside the range for every pitch rate (Fig. 7)",
        ),
        _interior_check(
            8, maps, COST, "r", "p", "an optimal p inside the range for every r (Fig. 8)"
        ),
        _monotone_check(
            8,
            maps,
            COST,
            "r",
            "p",
            "increasing",
            "(the alternative) the cost grows with p (Fig. 8)",
        ),
    ]
    if 8 in maps:
        rv, pv, data = matrix(maps[8], COST, "r", "p")
        per_p = data / pv[None, :]
        lo, hi = np.nanmin(per_p, axis=1), np.nanmax(per_p, axis=1)
        spread = (hi - lo) / np.maximum(np.abs(lo), np.abs(hi))
        worst = float(np.nanmax(spread)) if np.isfinite(spread).any() else math.nan
        checks.append(
            Check(
                "(explanation) cost / p constant along p (Fig. 8)",
                "agree" if worst <= 1e3 * REL_TOL else "disagree",
                f"cost / p varies by at most {worst:.1e} (relative) along p at every r: the "
                "losses per unit time do not depend on p, only the 2p/Fr normalisation (eq. 40) "
                "does"
                if worst <= 1e3 * REL_TOL
                else f"cost / p varies by up to {100 * worst:.2g} % along p",
                {"figure": 8, "max_relative_spread": worst},
                core=False,
            )
        )
    if 7 in maps:
        places = {}
        for var in (MDSR, GDSR, COST):
            _, _, data = matrix(maps[7], var, "pitch_rate", "p")
            if np.isfinite(data).any():
                ip = np.unravel_index(int(np.nanargmin(data)), data.shape)[1]
                places[NAMES[var]] = float(maps[7]["p"].values[ip])
        pv = maps[7]["p"].values
        inner = [v for v in places.values() if pv[0] < v < pv[-1]]
        distinct = len(set(places.values())) > 1
        checks.append(
            Check(
                "MDSR, GDSR and cost have global minima at different p (Fig. 7)",
                "agree"
                if distinct and len(inner) == len(places)
                else "partly"
                if distinct or inner
                else "disagree",
                "global minima at p = " + ", ".join(f"{k} {_g(v)}" for k, v in places.items()),
                {"figure": 7, "p_global_min": places},
                core=False,
            )
        )
    return tuple(checks)


def _finding6(maps):
    claim = "an optimal (r, p) combination inside the studied ranges (Fig. 8)"
    missing = _missing((8,), maps, claim)
    if missing:
        return (missing,)
    rv, pv, data = matrix(maps[8], COST, "r", "p")
    checks = []
    if np.isfinite(data).any():
        ir, ip = np.unravel_index(int(np.nanargmin(data)), data.shape)
        t = stride_times(maps[8], "r", "p")
        in_p = row_minimum(pv, data[ir], None if t is None else t[ir]).where
        in_r = row_minimum(rv, data[:, ip], None if t is None else t[:, ip]).where
        both = in_p == "interior" and in_r == "interior"
        checks.append(
            Check(
                claim,
                "agree" if both else "disagree",
                f"global minimum at r = {_g(rv[ir])} ({in_r}), p = {_g(pv[ip])} ({in_p})",
                {"figure": 8, "r": rv[ir], "p": pv[ip], "where_r": in_r, "where_p": in_p},
            )
        )
    else:
        checks.append(Check(claim, "inconclusive", "no gait on the map", {"figure": 8}))
    checks.append(
        _interior_check(8, maps, COST, "r", "p", "an optimal p inside the range for every r")
    )
    yv, xv, keep, refined, grid, mins = _locus(maps[8], "p", "r")
    if keep.sum() >= 2:
        ratio = refined[keep] / yv[keep]
        cv = float(np.std(ratio) / np.mean(ratio))
        checks.append(
            Check(
                "the optimal p / r ratio is constant along the locus (within 10 %)",
                "agree" if cv <= 0.1 else "disagree",
                f"p_opt / r {_span(ratio)} over {int(keep.sum())} interior r rows "
                f"(variation {100 * cv:.0f} %)",
                {"figure": 8, "ratio": ratio, "coefficient_of_variation": cv},
                core=False,
            )
        )
    checks.append(
        _curvature_check(
            8, maps, MDSR, "r", "p", "convex", "MDSR is rather convex in p (text before Finding 6)"
        )
    )
    checks.append(
        _curvature_check(
            8,
            maps,
            GDSR,
            "r",
            "p",
            "concave",
            "GDSR is rather concave in p (text before Finding 6)",
        )
    )
    checks.append(
        _monotone_check(
            8,
            maps,
            MDSR,
            "p",
            "r",
            "decreasing",
            "large r gives small MDSR (text before Finding 6)",
        )
    )
    checks.append(
        _monotone_check(
            8,
            maps,
            GDSR,
            "p",
            "r",
            "increasing",
            "GDSR is reduced for small r (text before Finding 6)",
        )
    )
    return tuple(checks)
