"""The design report's HTML pieces: style, tables, the headline, the warnings and the prose
sections (why this optimum, the two cost measures, the Table 4 comparison)."""

from __future__ import annotations

import html
import math

import numpy as np

from ..design.honest import (
    catalogue_ratings,
    ratings_message,
    target_check,
)
from ..drive import DriveLimits

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;
 margin:0 auto;max-width:1180px;padding:1em 1.5em 3em;color:#222;line-height:1.45}
h1{font-size:1.6em;margin-bottom:.2em} h2{border-bottom:1px solid #ccc;padding-bottom:.2em;
 margin-top:1.8em} .headline{font-size:1.1em;background:#f3f6fa;border-left:4px solid #3a6ea5;
 padding:.6em 1em} table{border-collapse:collapse;margin:.6em 0;font-size:.93em}
th,td{border:1px solid #ccc;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#eef2f6} td.num{text-align:right;font-variant-numeric:tabular-nums}
figure{margin:1em 0} figure img{max-width:100%;height:auto;border:1px solid #ddd}
figcaption{font-size:.9em;color:#555} code{background:#f4f4f4;padding:0 .2em}
ul.why li{margin:.3em 0} .small{font-size:.85em;color:#666}
.warning{background:#fdf0ef;border-left:4px solid #c0392b;padding:.6em 1em}
"""


def _e(x) -> str:
    return html.escape(str(x))


def _num(x, digits: int = 4) -> str:
    if isinstance(x, int | np.integer):
        return f"{int(x):,}"
    try:
        x = float(x)
    except (TypeError, ValueError):
        return _e(x)
    return "n/a" if not math.isfinite(x) else f"{x:.{digits}g}"


def _table(header, rows, *, table_id: str | None = None, numeric=()) -> str:
    ident = f' id="{table_id}"' if table_id else ""
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="num">{c}</td>' if i in numeric else f"<td>{c}</td>"
            for i, c in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table{ident}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _title(design) -> str:
    """The page's h1: the sheet's own robot mass; the target only where it was reached."""
    s = design.optimum
    if target_check(design)["target_reached"]:
        return f"Optimal bounding quadruped of {s.robot_mass:.4g} kg"
    return (
        f"Reachable design, not the target: a {s.robot_mass:.4g} kg robot "
        f"(target {s.target_mass:g} kg not reached)"
    )


def _headline(design) -> str:
    s = design.optimum
    return (
        f"Shape r = {s.r:.4g}, p = {s.p:.4g}, j = {s.j:.4g}; drive {_e(s.motor)} "
        f"({_e(s.motor_series)}) with {_e(s.gearhead)} ({_e(s.gearhead_series)}), "
        f"g_p = {s.reduction:.4g}; payload {s.payload:.4g} kg of the robot's "
        f"{s.robot_mass:.4g} kg; cost of locomotion e* = {s.cost_of_locomotion:.4g}; "
        f"P.I. = {s.performance_index:.4g}."
    )


def _warnings(design) -> str:
    """Red boxes above the sheet: the target mass not reached, the catalogue ratings exceeded."""
    lines = []
    reason = target_check(design)["reason"]
    if reason:
        lines.append(reason + ".")
    warning = ratings_message(catalogue_ratings(design))
    if warning:
        lines.append(warning)
    return "".join(f"<p class='warning'>{_e(x)}</p>" for x in lines)


MEASURES = {
    "paper": ("the cost of locomotion e*", "e*"),
    "specific_resistance": ("the specific resistance E/(m g x)", "E/(m g x)"),
}


def _why(design, comparison) -> str:
    f = comparison["facts"]
    s = design.optimum
    measure = f.get("cost_measure", "paper")
    name, short = MEASURES[measure]
    own = getattr(s, "cost_of_locomotion" if measure == "paper" else "specific_resistance")
    items = [
        f"Over the {f['n_feasible']} feasible shapes (of {f['n_shapes']}), the payload of the "
        f"best drive ranges only from {f['payload_min']:.4g} to {f['payload_max']:.4g} kg "
        f"({f['payload_spread']:.2%} spread), while {name}, the cost measure the index uses, "
        f"ranges from {f['cost_min']:.4g} to {f['cost_max']:.4g} (a factor "
        f"{1 + f['cost_spread']:.3g}).",
        f"So in the P.I. of eq. (56) the cost term w_e min({short})/{short} spans "
        f"{f['cost_term_span']:.3g} across shapes and the payload term w_p m_p/max(m_p) only "
        f"{f['payload_term_span']:.3g} (w_e = {f['w_e']:g}, w_p = {f['w_p']:g}): "
        + (
            f"the index is decided by the cost, i.e. it favours the shapes of least {short}."
            if f["cost_term_span"] > f["payload_term_span"]
            else "the payload term varies more, so the index follows the payload."
        ),
    ]
    if "p_steps" in f:
        steps = (
            f"{short} rises with p in {f['p_steps_rising']} of {f['p_steps']} steps along "
            f"p of the grid. At the optimum's r, going from p = {f['p_low']:.4g} to "
            f"{f['p_high']:.4g} (x{f['p_ratio']:.3g}) multiplies {short} by "
            f"{f['cost_ratio_p']:.3g}, of which the loss rate E*/T* contributes "
            f"x{f['power_ratio_p']:.3g}."
        )
        if measure == "paper":
            text = "e* = (E*/T*)(2p/Fr) (eq. 40) carries the factor 2p: " + steps
        else:
            text = "The specific resistance does not carry e*'s factor 2p (eq. 40): " + steps
        if f["optimum_at_p_edge"]:
            text += " Hence the smallest p wins."
        else:
            text += (
                f" The optimum p = {s.p:.4g} lies inside the grid ({own:.4g} there), "
                "not at its smallest p."
            )
        items.append(text)
        if f["optimum_at_p_edge"]:
            items.append(
                f"The optimum p = {s.p:.4g} is the smallest p of the grid "
                f"({f['grid_p_min']:.4g}): the index would go on favouring smaller p on a wider "
                "grid, so the optimum is a grid bound, not an interior maximum."
            )
    if "near_r" in f:
        rank = f"rank {f['near_rank']}" if f["near_rank"] > 0 else "no rank (infeasible)"
        items.append(
            f"The grid point nearest the paper's shape, r = {f['near_r']:.4g}, "
            f"p = {f['near_p']:.4g}, has {short} = {_num(f['near_cost'])}, payload "
            f"{_num(f['near_payload'])} kg and P.I. {_num(f['near_pi'])} ({rank} of "
            f"{f['n_feasible']}), against the optimum's {short} = {own:.4g}, "
            f"payload {s.payload:.4g} kg, P.I. {s.performance_index:.4g}."
        )
    items.append(
        f"Drive: the paper's motor (0.190 kg, 34.08 mm, g_p 43) sized at the optimum's shape "
        f"and hip demand by the same equations gives a payload of "
        f"{_num(f['paper_drive_payload'])} kg (drives {_num(f['paper_drive_mass'])} kg, motor "
        f"load {_num(f['paper_drive_load'])}); the catalogue's best drive here weighs "
        f"{f['drive_mass']:.4g} kg for four hips and gives {s.payload:.4g} kg. The payload "
        "m - 4(m_m + m_g) rewards the lightest drive that still meets the hip demand: the chosen "
        f"one uses {f['torque_use']:.1%} of its continuous torque limit (the held torque with "
        f"the safety factor) and {f['speed_use']:.1%} of its intermittent speed limit"
        + (
            "."
            if design.inputs.limits == DriveLimits.CATALOGUE
            else f", as the {design.inputs.factors} scaling laws set them (limits = 'factors'); "
            f"by its own catalogue ratings it uses {f['rated_torque_use']:.1%} of its continuous "
            f"torque and {f['rated_speed_use']:.1%} of its intermittent input speed."
        )
    )
    items.append(
        "Differences in l_0, k and the body length follow from these: l_0 = L s_m, "
        "k = r m g / (2 l_0) per physical leg, body length 2 p l_0 (docs/errata.md, E10-E12: "
        "the paper's '540 mm' is 2 p l_0 = 544 mm). One pitch inertia throughout: J = j m d^2 "
        "with d = p l_0 (eq. 14), as in the design sheet. The paper's Table 4 prints "
        "2.917 kg m^2, which is m (2d)^2, the full body length squared; the table above "
        "converts it to J = j m d^2 with the paper's j = 1: 2.917 / 4 = 0.729 kg m^2."
    )
    return "<ul class='why'>" + "".join(f"<li>{_e(x)}</li>" for x in items) + "</ul>"


def _cost_measures_html(design) -> str:
    """The optimum under each cost measure side by side, and why they differ."""
    rows, used = [], design.inputs.cost
    for measure, o in design.cost_optima.items():
        rows.append(
            (
                _e(measure.replace("_", " ") + (" (used)" if measure == used else "")),
                *(
                    _num(o[k])
                    for k in (
                        "r",
                        "p",
                        "payload",
                        "cost_of_locomotion",
                        "specific_resistance",
                        "performance_index",
                    )
                ),
                _e(o["motor"]),
                _num(o["reduction"]),
            )
        )
    table = _table(
        ("cost measure", "r", "p", "payload (kg)", "e*", "E/(m g x)", "P.I.", "motor", "g_p"),
        rows,
        table_id="cost-measures",
        numeric=(1, 2, 3, 4, 5, 6, 8),
    )
    p_grid = design.shapes.p.values if "p" in design.shapes.dims else np.array([design.optimum.p])
    edge = {m: o["p"] in (p_grid.min(), p_grid.max()) for m, o in design.cost_optima.items()}
    why = (
        "The paper's cost of locomotion e* = (E*/T*)(2p/Fr) (eq. 40) is the loss rate over the "
        "speed counted in body lengths, Fr/(2p): a shorter body is 'faster' by that count, so "
        "e* falls with p at any loss rate (at the pronk it is exactly proportional to p). The "
        "specific resistance E/(m g x) is the energy per weight and distance run, which is what "
        "a battery pays for; it does not carry the factor p, so its optimum is where the losses "
        "per metre and the drive's payload balance. "
        + (
            "The e* optimum lies on the grid's smallest p: a wider grid would move it further. "
            if edge.get("paper")
            else ""
        )
        + (
            "The specific-resistance optimum lies on a grid edge in p too. "
            if edge.get("specific_resistance")
            else "The specific-resistance optimum lies inside the grid. "
        )
    )
    return table + f"<p class='small'>{_e(why)}</p>"


def _comparison_html(design, comparison) -> str:
    rows = [
        (_e(r["label"]), _num(r["paper"]), _num(r["design"]), _e(r["unit"]), _num(r["ratio"], 3))
        for r in comparison["table"]
    ]
    table = _table(
        ("quantity", "paper (Table 4)", "this design", "unit", "design / paper"),
        rows,
        table_id="table4-comparison",
        numeric=(1, 2, 4),
    )
    note = (
        "<p class='small'>Paper values: Table 4 with the motor mass read as 0.190 kg "
        "(docs/errata.md#E9; printed 19.00e-3 kg).</p>"
    )
    out = table + note + "<h3>Why</h3>" + _why(design, comparison)
    check = comparison.get("catalogue") or []
    if check:
        rows = [
            (
                _e(c["label"]),
                _num(c["sizing"]),
                _num(c["catalogue"]),
                _num(c["demand"]),
                _e(c["unit"]),
            )
            for c in check
        ]
        short = [c["label"] for c in check[:2] if c["catalogue"] < c["demand"]]
        s = design.optimum
        verdict = (
            f"By its catalogue ratings the chosen pair falls short of the demand in: "
            f"{', '.join(short)}. The sizing used limits = '{design.inputs.limits}' with the "
            f"{design.inputs.factors} factors (docs/errata.md#E13); size with limits='catalogue' "
            "to hold every pair to its own ratings."
            if short
            else "By its catalogue ratings too, the chosen pair meets the hip demand."
        )
        out += (
            "<h3>The chosen drive against its catalogue ratings</h3>"
            + _table(
                (f"{s.motor} + {s.gearhead}", "sizing", "catalogue", "hip demand", "unit"),
                rows,
                table_id="catalogue-check",
                numeric=(1, 2, 3),
            )
            + f"<p>{_e(verdict)}</p>"
        )
    return out


def _inputs_rows(inputs: dict) -> list[tuple[str, str]]:
    rows = []
    for k, v in inputs.items():
        if k == "grid":
            for name, values in v.items():
                a = np.asarray(values, float)
                rows.append((f"grid {name}", f"{a.min():.4g} to {a.max():.4g} ({a.size} values)"))
        else:
            rows.append((k, _num(v) if isinstance(v, float | int) else str(v)))
    return [(_e(a), _e(b)) for a, b in rows]


def _not_orderable(pairs) -> str:
    """The catalogue rows of the pairs that cannot be ordered: counted, never recommended."""
    motors = np.unique(pairs.motor_index[~pairs.motor_orderable]).size
    gears = np.unique(pairs.gearhead_index[~pairs.gearhead_orderable]).size
    return (
        f"Excluded as not orderable (no part number, type code or designation): {motors} motor "
        f"and {gears} gearhead catalogue rows, in {int((~pairs.orderable).sum()):,} of the "
        f"{len(pairs):,} pairs. They count in the feasibility counts and fits but are never "
        "recommended."
    )
