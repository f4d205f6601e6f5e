"""verify's section of the design report's page ("mujoco") and its verdict, which the page draws
in its title, its h1 and its summary box (quadbound/page.py)."""

from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np

from ..page import Html, Part, Verdict, drawn_figures, update_page
from . import verdict as vd
from .verify_figures import ANIMATION, FIGURES

SECTION = "mujoco"  # the page's section of the planar run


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


def section_parts(folder: Path, result: dict) -> tuple[Part, ...]:
    """The page's "Run in MuJoCo" section for the verify ``result`` in ``folder``."""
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
            + (f"; {vd.band_words(r['apex_error_band'])}" if "apex_error_band" in r else ""),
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
    cls = "passed" if r["passed"] else "failed"
    text = (
        f"<h2>Run in MuJoCo</h2><p class='verdict {cls}'><b>{html.escape(verdict)}.</b></p>"
        f"{reasons}<p>The robot of robot.xml (MJCF) from the template's "
        "apex, the swing servo in flight (the design's minimum-jerk swing), the stride law at "
        "each apex (by default the LQR on the whole apex state of the machine model's orbit; "
        "<code>--law calibrated</code>: the LQR calibrated on MuJoCo's own stride map) "
        "(<code>quadbound verify</code>; numbers in verify.json). The torques are those "
        f"commanded, before the drive's limits clip them.</p>{checks}<table>{table}</table>"
    )
    return (Html(text), *drawn_figures(folder, (*FIGURES, ANIMATION)))


def _at(xs, k) -> float:
    try:
        return float(xs[k])
    except IndexError:
        return math.nan


def write_section(folder: Path, result: dict) -> str | None:
    """The run's verdict and section on DIR's page, index.html rendered again; None, or the
    one line saying why the page was not updated."""
    verdict = Verdict(vd.summary_line(result), bool(result["passed"]))
    section = section_parts(folder, result)
    return update_page(
        folder, lambda page: page.with_verdict(verdict).with_section(SECTION, section)
    )
