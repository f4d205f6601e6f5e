"""verify's section of the design report (index.html), the verdict in its title and summary box
(the page's marked regions, quadbound/page.py)."""

from __future__ import annotations

import base64
import html
import math
import re
from pathlib import Path

import numpy as np

from ..page import (
    TITLE_END,
    TITLE_START,
    VERDICT_CSS,
    VERDICT_END,
    VERDICT_START,
    between,
    title_verdict,
    verdict_box,
)
from . import verdict as vd
from .verify_figures import ANIMATION, FIGURES

SECTION_START = "<!-- quadbound verify: start -->"
SECTION_END = "<!-- quadbound verify: end -->"


def _row_value(x, unit="", digits=4) -> str:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    return "n/a" if not math.isfinite(x) else f"{x:.{digits}g}{' ' + unit if unit else ''}"


def _left(use) -> str:
    if not (isinstance(use, int | float) and math.isfinite(use)):
        return "n/a"
    return f"{1 - use:.0%} left" if use <= 1 else f"{use - 1:.0%} OVER"


def verdict_rows(result: dict) -> list[tuple[str, str, str, str]]:
    """(quantity, MuJoCo, the design model's prediction, rating) for the report's table."""
    r, m, model = result, result["margins"], result.get("model") or {}
    el = result["electrical"]
    run_el, mod_el, mot = el["mujoco"], el.get("model") or {}, el["motor"]
    rows = []
    names = {
        "torque_rms": ("RMS hip torque (commanded)", "hip_torque_rms"),
        "torque_peak": ("Peak hip torque (commanded)", "hip_torque_peak"),
        "speed_rms": ("RMS hip speed", "hip_speed_rms"),
        "speed_peak": ("Peak hip speed", "hip_speed"),
    }
    for check, (label, key) in names.items():
        g = m[check]
        rows.append(
            (
                label,
                f"{_row_value(g['value'], g['unit'])} ({_left(g['use'])})",
                _row_value(model.get(key), g["unit"]),
                f"{_row_value(g['limit'], g['unit'])} "
                f"({'continuous' if 'rms' in check else 'peak'})",
            )
        )
    sat = r["saturated_fraction"]
    rows.append(
        (
            "Steps at a drive limit (back / front hip)",
            f"{sat[0]:.2%} / {sat[1]:.2%}",
            "0 (the model is not clipped)",
            f"at most {vd.SATURATED_MAX:.0%}",
        )
    )
    gait = r["gait"]
    for name, label in (
        ("apex_height", "Apex height y/l0"),
        ("froude", "Froude number"),
        ("pitch_rate", "Apex pitch rate (sqrt(l0/g))"),
    ):
        tol = gait["tolerance"][name]
        rows.append(
            (
                f"{label}, last {gait['strides']} strides",
                _row_value(gait["settled"].get(name)),
                f"{_row_value(gait['targets'][name])} (the design's target)",
                f"within {tol:.0%}" if vd.GAIT_RELATIVE[name] else f"within {tol:g}",
            )
        )
    rows += [
        (
            "Motor current RMS / peak",
            f"{_row_value(run_el['current_rms'])} / {_row_value(run_el['current_peak'], 'A')}",
            f"{_row_value(mod_el.get('current_rms'))} / "
            f"{_row_value(mod_el.get('current_peak'), 'A')}",
            f"k_t {_row_value(mot['torque_constant'], 'N m/A')}",
        ),
        (
            "Voltage needed (k_e omega + R I)",
            _row_value(run_el["voltage_needed"], "V"),
            _row_value(mod_el.get("voltage_needed"), "V") + " (both peaks at once)",
            f"{_row_value(mot['voltage'], 'V')} nominal",
        ),
        (
            "Electrical power, four motors",
            _row_value(run_el["electrical_power"], "W")
            + f" (mech. {_row_value(run_el['mechanical_power'], 'W')}, I^2R "
            f"{_row_value(run_el['copper_loss'], 'W')})",
            _row_value(mod_el.get("electrical_power"), "W"),
            "",
        ),
        (
            "Run time per 100 Wh",
            _row_value(run_el["run_time_100wh"], "min"),
            _row_value(mod_el.get("run_time_100wh"), "min"),
            "",
        ),
    ]
    return rows


def section_html(folder: Path, result: dict) -> str:
    """The report's "Run in MuJoCo" section for the verify ``result`` in ``folder``."""
    r = result
    verdict = vd.summary_line(r)
    loss = r["template_loss_per_stride"]
    work = r["energy_per_stride"]
    rows = [
        ("Stride law", r["controller"]),
        ("Stride law; swing servo", f"{r.get('law', '')}; {r.get('swing', '')}"),
        (
            "Strides run",
            f"{r['strides_completed']} of {r['strides_requested']}"
            + (f" (fell: {r['reason']})" if r["fell"] else ""),
        ),
        (
            "Apex error to the law's fixed point, stride 10 / last",
            f"{_at(r['apex_error_per_stride'], 9):.3g} / {_at(r['apex_error_per_stride'], -1):.3g}"
            + (
                f" (within {r['converged_below']:g} from stride {r['converged_after']})"
                if r.get("converged_after")
                else ""
            ),
        ),
        ("Timestep", f"{r['timestep']:.3g} s ({r['steps_per_second']:.3g} steps/s)"),
        ("Passive first stride, error vs the template", f"{r['passive_first_stride_error']:.3g}"),
        ("First stride with the nominal inputs, error", f"{r['first_stride_error']:.3g}"),
        (
            "Hip work per stride (mean) / template loss",
            f"{np.mean(work) if work else float('nan'):.4g} / {loss:.4g} J",
        ),
        (
            "Leg mass per physical leg; rotor inertia",
            f"{r['leg_mass']:.3g} kg; {r['rotor_inertia']}",
        ),
    ]
    table = "".join(f"<tr><th>{html.escape(a)}</th><td>{html.escape(b)}</td></tr>" for a, b in rows)
    checks = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
        for row in verdict_rows(r)
    )
    checks = (
        "<table id='mujoco-checks'><thead><tr><th>quantity</th><th>MuJoCo</th>"
        "<th>design model (the sheet)</th><th>rating / target</th></tr></thead>"
        f"<tbody>{checks}</tbody></table>"
    )
    reasons = "".join(f"<li>{html.escape(x)}</li>" for x in r["reasons"])
    reasons = f"<ul id='mujoco-reasons'>{reasons}</ul>" if reasons else ""
    imgs = []
    for name in (*FIGURES, ANIMATION):
        p = folder / name
        if p.is_file():
            data = base64.b64encode(p.read_bytes()).decode()
            kind = "gif" if name.endswith(".gif") else "png"
            imgs.append(
                f"<figure><img src='data:image/{kind};base64,{data}' alt='{name}' "
                f"style='max-width:100%'><figcaption>{name}</figcaption></figure>"
            )
    cls = "passed" if r["passed"] else "failed"
    return (
        f"{SECTION_START}\n<section id='mujoco'><h2>Run in MuJoCo</h2>"
        f"<p class='verdict {cls}'><b>{html.escape(verdict)}.</b></p>{reasons}"
        "<p>The robot of robot.xml (MJCF) from the template's "
        "apex, the swing servo in flight (the design's minimum-jerk swing), the stride law at "
        "each apex (by default the LQR calibrated on MuJoCo's own stride map) "
        "(<code>quadbound verify</code>; numbers in verify.json). The torques are those "
        "commanded, before the drive's limits clip them.</p>"
        f"{checks}<table>{table}</table>{''.join(imgs)}</section>\n{SECTION_END}\n"
    )


def _at(xs, k) -> float:
    try:
        return float(xs[k])
    except IndexError:
        return math.nan


def write_section(folder: Path, result: dict) -> None:
    """Splice the run into DIR/index.html: its section (before </body>), the verdict in the
    summary box and in the title (between the report's markers; a page without them gets the
    box after its first heading)."""
    index = folder / "index.html"
    if not index.is_file():
        return
    text = index.read_text()
    a, b = text.find(SECTION_START), text.find(SECTION_END)
    if a >= 0 and b > a:  # replace an earlier run's section
        text = text[:a] + text[b + len(SECTION_END) :].lstrip("\n")
    section = section_html(folder, result)
    k = text.lower().rfind("</body>")
    text = text[:k] + section + text[k:] if k >= 0 else text + section
    box = verdict_box(vd.summary_line(result), result["passed"])
    text, found = between(text, VERDICT_START, VERDICT_END, box)
    if not found:  # an older page: the box after its first heading
        h = text.find("</h1>")
        at = h + len("</h1>") if h >= 0 else text.lower().find("<body>") + len("<body>")
        text = text[:at] + box + text[at:]
    text, _ = between(text, TITLE_START, TITLE_END, title_verdict(result["passed"]))
    text = re.sub(
        r"<title>(.*?)(?: \((?:passed|FAILED) in MuJoCo\))?</title>",
        lambda mt: (
            f"<title>{mt.group(1)} ({'passed' if result['passed'] else 'FAILED'} in MuJoCo)</title>"
        ),
        text,
        count=1,
        flags=re.S,
    )
    if "verdict.passed{" not in text:
        h = text.lower().find("</head>")
        text = text[:h] + VERDICT_CSS + text[h:] if h >= 0 else VERDICT_CSS + text
    index.write_text(text)
