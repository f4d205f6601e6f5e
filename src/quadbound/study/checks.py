"""Generic checks on the figures' maps, shared by the findings: is a row's optimum inside the
range, does a variable rise or fall or curve as claimed, is the optimal pitch rate 0, does an
optimum move with another parameter, and which law its locus follows."""

from __future__ import annotations

import math

import numpy as np

from .maprows import (
    JUMP_FACTOR,
    _g,
    _relative,
    _span,
    _sym,
    curvature,
    gait_jump,
    matrix,
    monotonicity,
    row_minima,
    row_minimum,
    stride_times,
    zero_index,
)
from .verdicts import COST, NAMES, REL_TOL, Check, fraction_verdict


def _missing(figs, maps, claim, core=True):
    absent = [n for n in figs if n not in maps]
    if not absent:
        return None
    names = ", ".join(f"Fig. {n}" for n in absent)
    return Check(claim, "inconclusive", f"{names} not computed", {"missing": absent}, core)


def _optimum_rows(ds, var, y, x):
    return row_minima(ds, var, y, x)


def _interior_check(n, maps, var, y, x, claim, *, core=True, what=None) -> Check:
    """Is the minimum of ``var`` over ``x`` inside the studied range for every ``y``?"""
    missing = _missing((n,), maps, claim, core)
    if missing:
        return missing
    yv, xv, data, mins = _optimum_rows(maps[n], var, y, x)
    solved = [m for m in mins if m.where != "no gait"]
    inside = [m for m in solved if m.where == "interior"]
    places: dict[str, int] = {}
    for m in solved:
        places[m.where] = places.get(m.where, 0) + 1
    opt = np.array([m.x for m in solved])
    edge_x = sorted({_g(m.x) for m in solved if m.where == "edge"})
    shows = (
        f"optimal {_sym(x)} {_span(opt)} over {_sym(y)} {_span(yv)} (Fig. {n}); "
        f"inside the range at {len(inside)} of {len(solved)} rows"
    )
    if edge_x:
        shows += f", at the range's end ({', '.join(edge_x)}) at {places.get('edge', 0)}"
    if places.get("fold edge"):
        shows += f", on a fold edge (next to a grid point without a gait) at {places['fold edge']}"
    if places.get("other branch"):
        shows += f", at a jump to another gait branch at {places['other branch']}"
    evidence = {
        "figure": n,
        "variable": var,
        "x": x,
        "y": y,
        f"{y}": yv[[m.where != "no gait" for m in mins]],
        f"{x}_opt": opt,
        "where": [m.where for m in solved],
        f"{x}_range": [xv[0], xv[-1]],
    }
    verdict = fraction_verdict(len(inside), len(solved))
    return Check(what or claim, verdict, shows, evidence, core)


def _monotone_check(n, maps, var, y, x, expected, claim, *, core=False) -> Check:
    """Does ``var`` change along ``x`` in the ``expected`` direction at every ``y``?"""
    missing = _missing((n,), maps, claim, core)
    if missing:
        return missing
    yv, xv, data = matrix(maps[n], var, y, x)
    kinds = [monotonicity(row) for row in data]
    solved = [k for k in kinds if k != "undetermined"]
    hits = sum(k == expected for k in solved)
    counts = {k: solved.count(k) for k in sorted(set(solved))}
    shows = f"{NAMES.get(var, var)} {expected} in {_sym(x)} at {hits} of {len(solved)} " + (
        f"{_sym(y)} rows (Fig. {n})"
    )
    others = {k: c for k, c in counts.items() if k != expected}
    if others:
        shows += " (" + ", ".join(f"{k} at {c}" for k, c in others.items()) + ")"
    evidence = {"figure": n, "variable": var, "along": x, "expected": expected, "rows": counts}
    return Check(claim, fraction_verdict(hits, len(solved)), shows, evidence, core)


def _curvature_check(n, maps, var, y, x, expected, claim, *, core=False) -> Check:
    missing = _missing((n,), maps, claim, core)
    if missing:
        return missing
    yv, xv, data = matrix(maps[n], var, y, x)
    results = [curvature(xv, row) for row in data]
    kinds = [k for k, *_ in results if k != "undetermined"]
    pos = sum(r[1] for r in results)
    neg = sum(r[2] for r in results)
    zero = sum(r[3] for r in results)
    hits = kinds.count(expected)
    counts = {k: kinds.count(k) for k in sorted(set(kinds))}
    total = pos + neg + zero
    share = (lambda c: f"{100 * c / total:.0f} %") if total else (lambda c: "-")
    shows = (
        f"{NAMES.get(var, var)} {expected} in {_sym(x)} at {hits} of {len(kinds)} {_sym(y)} rows "
        f"(Fig. {n}; rows: {', '.join(f'{k} {c}' for k, c in counts.items())}); second "
        f"differences > 0 at {share(pos)}, < 0 at {share(neg)}, ~0 at {share(zero)} of "
        f"{total} solved triples"
    )
    evidence = {
        "figure": n,
        "variable": var,
        "along": x,
        "expected": expected,
        "rows": counts,
        "second_differences": {"positive": pos, "negative": neg, "zero": zero},
    }
    return Check(claim, fraction_verdict(hits, len(kinds)), shows, evidence, core)


def _zero_pitch_check(n, maps, y) -> Check:
    claim = f"optimal pitch rate 0 for every {_sym(y)} (Fig. {n})"
    missing = _missing((n,), maps, claim)
    if missing:
        return missing
    ds = maps[n]
    yv, wv, data = matrix(ds, COST, y, "pitch_rate")
    periods = stride_times(ds, y, "pitch_rate")
    iz = zero_index(wv)
    if iz is None:
        shows = f"the pitch-rate grid has no 0 (Fig. {n})"
        return Check(claim, "inconclusive", shows, {"figure": n})
    rows, hits, exceptions, solved = 0, 0, [], []
    for k, row in enumerate(data):
        m = row_minimum(wv, row, None if periods is None else periods[k])
        if m.where == "no gait":
            continue
        rows += 1
        solved.append(yv[k])
        excess = _relative(row[iz], m.value) if math.isfinite(row[iz]) else math.inf
        if m.index == iz or excess <= REL_TOL:
            hits += 1
            continue
        e = {y: yv[k], "pitch_rate_opt": m.x, "where": m.where, "pronk_excess": excess}
        if periods is not None:
            jump, typical = gait_jump(wv, periods[k], m.index)
            e.update(
                stride_time_jump=jump,
                stride_time_typical_step=typical,
                branch_jump=bool(jump > JUMP_FACTOR * typical),
            )
        exceptions.append(e)
    shows = f"optimal pitch rate {_g(wv[iz])} at {hits} of {rows} rows, {_sym(y)} {_span(solved)}"
    groups: dict[str, list[dict]] = {}
    for e in exceptions:
        groups.setdefault(e["where"], []).append(e)
    parts = []
    for where, group in groups.items():
        ys = [e[y] for e in group]
        text = (
            f"{len(group)} row{'s' if len(group) > 1 else ''} ({_sym(y)} {_span(ys)}) optimal at "
            f"pitch rate {_span([e['pitch_rate_opt'] for e in group])}"
        )
        if where != "interior":
            text += f" ({where})"
        pronk = [100 * e["pronk_excess"] for e in group if math.isfinite(e["pronk_excess"])]
        if pronk:
            text += f", the pronk {_span(pronk)} % dearer"
        jumps = [e for e in group if e.get("branch_jump")]
        if jumps:
            worst = max(jumps, key=lambda e: e["stride_time_jump"])
            text += (
                f"; at {len(jumps)} of them the optimum is a jump to another gait branch "
                f"(stride time {100 * worst['stride_time_jump']:.0f} % off its neighbour's, "
                f"typical step {100 * worst['stride_time_typical_step']:.1g} %)"
            )
        parts.append(text)
    if parts:
        shows += "; elsewhere " + "; ".join(parts)
    evidence = {"figure": n, "rows": rows, "at_zero": hits, "exceptions": exceptions}
    return Check(claim, fraction_verdict(hits, rows), shows, evidence)


def _rising_away_from_zero(n, maps, y) -> Check:
    """Does the cost grow with |pitch rate| on both sides of 0 ('kept to a minimum')?"""
    claim = f"the cost grows with |pitch rate| on both sides (Fig. {n})"
    missing = _missing((n,), maps, claim, core=False)
    if missing:
        return missing
    yv, wv, data = matrix(maps[n], COST, y, "pitch_rate")
    iz = zero_index(wv)
    if iz is None:
        return Check(
            claim,
            "inconclusive",
            f"the pitch-rate grid has no 0 (Fig. {n})",
            {"figure": n},
            core=False,
        )
    rows = hits = 0
    for row in data:
        if not np.isfinite(row[iz]):
            continue
        rows += 1
        right, left = monotonicity(row[iz:]), monotonicity(row[: iz + 1][::-1])
        hits += right in ("increasing", "constant") and left in ("increasing", "constant")
    shows = f"cost rising monotonically away from pitch rate 0 on both sides at {hits} of {rows} "
    shows += f"{_sym(y)} rows (Fig. {n})"
    return Check(
        claim,
        fraction_verdict(hits, rows),
        shows,
        {"figure": n, "rows": rows, "monotone": hits},
        core=False,
    )


def _locus(ds, x, y, var=COST):
    """Rows with an interior optimum: (y values, refined x_opt, grid x_opt, all row minima)."""
    yv, xv, data, mins = _optimum_rows(ds, var, y, x)
    keep = np.array([m.where == "interior" for m in mins], bool)
    refined = np.array([m.refined for m in mins])
    grid = np.array([m.x for m in mins])
    return yv, xv, keep, refined, grid, mins


def _depends_check(n, maps, x, y, claim, *, sel=None) -> Check:
    """Does the optimal ``x`` move with ``y`` (by more than a grid step, over interior rows)?"""
    missing = _missing((n,), maps, claim)
    if missing:
        return missing
    ds = maps[n] if sel is None else maps[n].sel(sel)
    yv, xv, keep, refined, grid, mins = _locus(ds, x, y)
    step = float(np.min(np.diff(xv)))
    edges = [(yv[k], m.x) for k, m in enumerate(mins) if m.where == "edge"]
    label = "" if sel is None else ", ".join(f"{_sym(k)} = {_g(v)}" for k, v in sel.items()) + ": "
    evidence = {
        "figure": n,
        **({k: v for k, v in sel.items()} if sel else {}),
        y: yv[keep],
        f"{x}_opt": refined[keep],
        "at_range_end": [{y: a, x: b} for a, b in edges],
    }
    if keep.sum() < 2:
        shows = f"{label}fewer than 2 rows with an interior optimal {_sym(x)} (Fig. {n})"
        return Check(claim, "inconclusive", shows, evidence)
    opt = refined[keep]
    trend = monotonicity(opt)  # (row tolerance: far below a grid step)
    moved = float(opt.max() - opt.min())
    shows = (
        f"{label}optimal {_sym(x)} {_g(opt[0])} at {_sym(y)} {_g(yv[keep][0])} to "
        f"{_g(opt[-1])} at {_g(yv[keep][-1])} ({trend}, {int(keep.sum())} interior rows)"
    )
    if edges:
        shows += (
            f"; at the range's end ({_sym(x)} {_span([e[1] for e in edges])}) for "
            f"{_sym(y)} {_span([e[0] for e in edges])}"
        )
    folds = [yv[k] for k, m in enumerate(mins) if m.where in ("fold edge", "other branch")]
    if folds:
        shows += (
            f"; left out: {len(folds)} row(s) with the optimum on a fold edge or at a jump to "
            f"another gait branch ({_sym(y)} {_span(folds)})"
        )
    evidence.update(trend=trend, moved=moved, grid_step=step, fold_or_branch_rows=folds)
    return Check(claim, "agree" if moved > step else "disagree", shows, evidence)


def _linear_check(n, maps, x, y, claim) -> Check:
    missing = _missing((n,), maps, claim, core=False)
    if missing:
        return missing
    yv, xv, keep, refined, grid, mins = _locus(maps[n], x, y)
    if keep.sum() < 3:
        return Check(
            claim,
            "inconclusive",
            f"fewer than 3 interior optima (Fig. {n})",
            {"figure": n},
            core=False,
        )
    ys, xs = yv[keep], refined[keep]
    slope, icpt = np.polyfit(ys, xs, 1)
    resid = float(np.max(np.abs(xs - (slope * ys + icpt))))
    step = float(np.min(np.diff(xv)))
    curv = curvature(ys, xs)[0]
    verdict = "agree" if resid <= step else "disagree"
    shows = (
        f"interior locus fits {_sym(x)}_opt = {_g(slope)} {_sym(y)} + {_g(icpt)} with largest "
        f"deviation {_g(resid)} ({_g(resid / step)} grid steps; {curv}) (Fig. {n})"
    )
    evidence = {
        "figure": n,
        "slope": slope,
        "intercept": icpt,
        "max_deviation": resid,
        "grid_step": step,
        "shape": curv,
    }
    return Check(claim, verdict, shows, evidence, core=False)


# the laws a locus x_opt(y) is told apart by: name -> (wording, number of coefficients, fit)
LAWS = {
    "proportional": ("x_opt = a y (a fixed ratio)", 1),
    "square root": ("x_opt = a sqrt(y)", 1),
    "affine": ("x_opt = a y + b", 2),
}
BIC_MARGIN = 2.0  # a law wins when its BIC is at least this much below the next one's


def fit_laws(ys, xs) -> dict:
    """Least-squares fits of the :data:`LAWS` to the points (ys, xs): for each, the coefficients,
    the residual sum of squares, the largest deviation and the Bayesian information criterion
    n ln(RSS/n) + k ln n (k: the coefficients and the noise variance). The RSS is floored at
    n (1e-9 max|x|)^2, below any resolution of a grid, so that exact fits compare by k alone."""
    ys, xs = np.asarray(ys, float), np.asarray(xs, float)
    n = len(ys)
    floor = n * (1e-9 * float(np.max(np.abs(xs)))) ** 2
    out = {}
    for name, (_, k) in LAWS.items():
        if name == "proportional":
            coef = [float(ys @ xs / (ys @ ys))]
            pred = coef[0] * ys
        elif name == "square root":
            s = np.sqrt(ys)
            coef = [float(s @ xs / (s @ s))]
            pred = coef[0] * s
        else:
            coef = [float(c) for c in np.polyfit(ys, xs, 1)]
            pred = coef[0] * ys + coef[1]
        rss = float(np.sum((xs - pred) ** 2))
        bic = n * math.log(max(rss, floor) / n) + (k + 1) * math.log(n)
        out[name] = {
            "coefficients": coef,
            "rss": rss,
            "max_deviation": float(np.max(np.abs(xs - pred))),
            "bic": bic,
        }
    return out


NESTED_IN = {"proportional": ("affine",)}  # the affine law with b = 0 is the proportional one


def best_law(fits: dict) -> tuple[str, float]:
    """(the law with the least BIC, its margin below its rivals): a law that nests the winner
    (the affine law nests the proportional one) is no rival, its extra coefficient having bought
    nothing."""
    order = sorted(fits, key=lambda name: fits[name]["bic"])
    winner = order[0]
    rivals = [n for n in order[1:] if n not in NESTED_IN.get(winner, ())]
    return winner, min(fits[n]["bic"] for n in rivals) - fits[winner]["bic"]


def _law_check(n, maps, x, y, claim, *, core=True, sel=None) -> Check:
    """Is the locus of the optimal ``x`` over ``y`` (interior optima only) proportional to ``y``,
    as the claim says, rather than a square root or affine law? Each is fitted; the least BIC
    wins (by BIC_MARGIN, else the rows cannot tell the laws apart: inconclusive)."""
    missing = _missing((n,), maps, claim, core)
    if missing:
        return missing
    ds = maps[n] if sel is None else maps[n].sel(sel)
    yv, xv, keep, refined, grid, mins = _locus(ds, x, y)
    label = "" if sel is None else ", ".join(f"{_sym(k)} = {_g(v)}" for k, v in sel.items()) + ": "
    others: dict[str, int] = {}
    for m in mins:
        if m.where not in ("interior", "no gait"):
            others[m.where] = others.get(m.where, 0) + 1
    left_out = "".join(f", {c} at {w}" for w, c in others.items())
    evidence = {"figure": n, y: yv[keep], f"{x}_opt": refined[keep], "left_out": others}
    if keep.sum() < 4:
        shows = (
            f"{label}{int(keep.sum())} interior optima, fewer than 4 to tell laws apart (Fig. {n})"
        )
        return Check(claim, "inconclusive", shows, evidence, core)
    ys, xs = yv[keep], refined[keep]
    fits = fit_laws(ys, xs)
    winner, margin = best_law(fits)
    prop = fits["proportional"]
    ratio = xs / ys
    if winner == "proportional":
        verdict = "agree" if margin >= BIC_MARGIN else "inconclusive"
    else:
        behind = prop["bic"] - fits[winner]["bic"]
        verdict = "disagree" if behind >= BIC_MARGIN else "inconclusive"
    a = fits["square root"]["coefficients"][0]
    s, c = fits["affine"]["coefficients"]
    shows = (
        f"{label}{_sym(x)}_opt / {_sym(y)} {_span(ratio)} over {int(keep.sum())} interior rows "
        f"({_sym(y)} {_span(ys)}{left_out} left out); fits: proportional "
        f"{_g(prop['coefficients'][0])} {_sym(y)} (largest deviation "
        f"{_g(prop['max_deviation'])}), square root {_g(a)} "
        f"sqrt({_sym(y)}) ({_g(fits['square root']['max_deviation'])}), affine {_g(s)} {_sym(y)} "
        f"{'+' if c >= 0 else '-'} {_g(abs(c))} ({_g(fits['affine']['max_deviation'])}); "
        f"the {winner} law wins (BIC {_g(margin)} below its rival"
        + (", too little to tell them apart" if margin < BIC_MARGIN else "")
        + f") (Fig. {n})"
    )
    evidence.update(fits=fits, winner=winner, bic_margin=margin, ratio=ratio)
    return Check(claim, verdict, shows, evidence, core)
