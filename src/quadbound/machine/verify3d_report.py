"""The 3-D verify's section of the design report's page ("mujoco3d", "Run in MuJoCo, 3-D"),
drawn after the planar run's; the page's verdict stays the planar verify's
(quadbound/page.py)."""

from __future__ import annotations

import html
from pathlib import Path

from ..page import Html, Part, drawn_figures, update_page
from . import verdict as vd
from .verify3d_figures import ANIMATION_3D, FIGURES_3D

SECTION = "mujoco3d"  # the page's section of the 3-D run


def _table(header, rows, ident="") -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows
    )
    return (
        f"<table{f' id={ident!r}' if ident else ''}><thead><tr>{head}</tr></thead>"
        f"<tbody>{body}</tbody></table>"
    )


def basin_rows(result: dict) -> list[tuple]:
    """(start, strides run, |roll| max deg, yaw drift deg, lateral drift m) per basin start."""
    return [
        (
            b["start"],
            f"{b['strides']} of {result['strides_requested']}" + (" (fell)" if b["fell"] else ""),
            f"{b['roll_max_deg']:.3g}",
            f"{b['yaw_drift_deg']:.3g}",
            f"{b['lateral_drift_m']:.3g}",
        )
        for b in result.get("basin") or []
    ]


def section_parts(folder: Path, result: dict) -> tuple[Part, ...]:
    """The page's "Run in MuJoCo, 3-D" section for the 3-D verify ``result`` in ``folder``."""
    r = result
    rows = [
        (
            "Strides run",
            f"{r['strides_completed']} of {r['strides_requested']}"
            + (f" (fell: {r['reason']})" if r["fell"] else ""),
        ),
        ("|roll| max", f"{r['roll_max_deg']:.3g} deg (at most {r['lateral_limit_deg']:g})"),
        ("Yaw drift", f"{r['yaw_drift_deg']:.3g} deg (at most {r['lateral_limit_deg']:g})"),
        ("Lateral drift", f"{r['lateral_drift_m']:.3g} m"),
        (
            "Hip torque commanded, peak / rms",
            f"{r['hip_torque_peak']:.4g} / {r['hip_torque_rms']:.4g} N m per physical hip",
        ),
        ("Stride law", r["controller"] + "; per pair of legs (each leg half the stance torque)"),
    ]
    info = "".join(f"<tr><th>{html.escape(a)}</th><td>{html.escape(b)}</td></tr>" for a, b in rows)
    basin = basin_rows(r)
    header = ("start", "strides", "|roll| max (deg)", "yaw drift (deg)", "lateral drift (m)")
    basin_html = _table(header, basin, "mujoco3d-basin") if basin else ""
    reasons = "".join(f"<li>{html.escape(x)}</li>" for x in r["reasons"])
    cls = "passed" if r["passed"] else "failed"
    text = (
        "<h2>Run in MuJoCo, 3-D</h2>"
        f"<p class='verdict {cls}'><b>{html.escape(vd.summary_line(r))}.</b></p>"
        f"<ul>{reasons}</ul><p>The robot of robot3d.xml (four legs, roll and yaw free) under "
        "the planar robot's calibrated stride law, each pair of legs the virtual leg's inputs, "
        "started in the planar run's apex state (<code>quadbound verify DIR --model 3d</code>;"
        f" numbers in verify3d.json).</p><table>{info}</table>{basin_html}"
    )
    return (Html(text), *drawn_figures(folder, (*FIGURES_3D, ANIMATION_3D)))


def write_section(folder: Path, result: dict) -> str | None:
    """The 3-D run's section on DIR's page (an earlier one replaced), index.html rendered
    again; None, or the one line saying why the page was not updated."""
    section = section_parts(folder, result)
    return update_page(folder, lambda page: page.with_section(SECTION, section))
