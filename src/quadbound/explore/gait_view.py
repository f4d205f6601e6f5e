"""The gait view: inputs, the live passive gait, its stride, multipliers, cost and hip demand.

Each accepted change solves the gait from the last good one (``solve.solve_gait``) and redraws;
when no gait exists the status says why and the last good gait stays on the page, greyed.
"""

from __future__ import annotations

import html
import math
import time
import warnings

import panel as pn
from bokeh.models import Div
from panel.io import hold

from quadbound.errors import ParameterError, ParameterRangeWarning
from quadbound.gait.fixedpoint import GAIT_TYPES

from .gait_figures import GaitFigures
from .inputs import Inputs
from .solve import SHAPE, GaitSnapshot, solve_gait


def _cell(key: str, value: float, text: str) -> str:
    return f'<td class="qb-num" data-key="{key}" data-value="{value!r}">{html.escape(text)}</td>'


def _g(value: float, digits: int = 6) -> str:
    if not math.isfinite(value):
        return "-"
    return f"{0.0 if abs(value) < 1e-7 else value:.{digits}g}"  # (solver noise around 0)


def _energetics_row(
    e, si: dict, label: str, key: str, si_key: str = "", unit: str = ""
) -> tuple[str, tuple[str, float], str, str]:
    """numbers_html's row of the energetics' ``key``: its value to 4 digits, in SI beside it
    (``si_key`` of ``si``, in ``unit``) where a robot is given."""
    value = getattr(e, key)
    return (label, (key, value), _g(value, 4), f"{si[si_key]:.4g} {unit}" if si and si_key else "")


def numbers_html(snapshot: GaitSnapshot, robot=None) -> str:
    """The numbers of a good snapshot as a table; each value cell carries ``data-key`` (the
    ``quadbound gait --json`` key) and ``data-value`` (full precision, that key's unit)."""
    fp, e = snapshot.found()
    si = e.to_si(robot) if robot is not None else {}
    deg = math.degrees
    rows = [
        ("gait", None, GAIT_TYPES.get(fp.gait, fp.gait), fp.phases),
        ("apex pitch (deg)", ("theta_apex", fp.theta_apex), _g(deg(fp.theta_apex)), ""),
        ("touchdown angle back (deg)", ("gamma_back", fp.gamma_back), _g(deg(fp.gamma_back)), ""),
        (
            "touchdown angle front (deg)",
            ("gamma_front", fp.gamma_front),
            _g(deg(fp.gamma_front)),
            "",
        ),
        (
            "stride time / sqrt(l0/g)",
            ("stride_time", fp.stride_time),
            _g(fp.stride_time),
            f"{si['stride_time_s']:.4g} s" if si else "",
        ),
        (
            "largest |multiplier| (energy mode aside)",
            ("spectral_radius", fp.spectral_radius),
            _g(fp.spectral_radius, 4),
            "stable" if fp.stable else "unstable",
        ),
        _energetics_row(e, si, "loss per stride / (m g l0)", "total_loss", "total_loss_j", "J"),
        _energetics_row(e, si, "cost of locomotion e*, eq. (40)", "cost_of_locomotion"),
        _energetics_row(e, si, "specific resistance E/(m g x)", "specific_resistance"),
        _energetics_row(
            e, si, "hip torque per hip / (m g l0)", "hip_torque", "hip_torque_n_m", "N m"
        ),
        _energetics_row(
            e, si, "max hip speed / sqrt(g/l0)", "hip_speed_max", "hip_speed_max_rad_s", "rad/s"
        ),
    ]
    body = []
    for label, keyed, text, extra in rows:
        value = _cell(*keyed, text) if keyed else f"<td>{html.escape(text)}</td>"
        body.append(f"<tr><th>{html.escape(label)}</th>{value}<td>{html.escape(extra)}</td></tr>")
    start = "continued from the last gait" if snapshot.start == "continued" else "from the pronk"
    return (
        '<table class="qb-numbers" style="font-size:13px">' + "".join(body) + "</table>"
        f'<div style="font-size:11px;color:#555">solved {start}: residual {fp.residual:.1e}, '
        f"{fp.iterations} Newton iterations</div>"
    )


OK_STYLE = "background:#d4edda;color:#155724"
FAIL_STYLE = "background:#fff3cd;color:#856404"


def _banner(text: str, style: str, css_class: str = "qb-gait-found") -> str:
    return (
        f'<div class="{css_class}" style="{style};padding:8px 12px;border-radius:4px;'
        f'font-size:14px">{html.escape(text)}</div>'
    )


class GaitView:
    """The gait view of one browser session."""

    def __init__(self, robot_of=None, values: dict | None = None):
        self.robot_of = robot_of  # shape -> Robot (SI axes) or None
        self.figures = GaitFigures()
        self.inputs = Inputs(self.update, values)
        # plain Bokeh Divs: one property change per update (a Panel pane restyles on each)
        # fixed sizes: new text re-lays out nothing around them
        self.status = Div(text="", css_classes=["qb-status"], width=760, height=40)
        self.numbers = Div(text="", css_classes=["qb-numbers-pane"], width=440, height=330)
        self.last_good: GaitSnapshot | None = None
        self.last: GaitSnapshot | None = None
        self.solve_ms = math.nan

    def update(self, values: dict, guess=None) -> GaitSnapshot | None:
        """Solve for ``values`` (from ``guess``, else the last good gait) and redraw (the
        changes go to the browser as one message)."""
        with hold():
            try:
                return self._update(values, guess)
            except (ParameterError, ValueError, RuntimeError) as exc:  # shown, never a traceback
                self.figures.grey(True)
                self.status.text = _banner(f"not solved: {exc}", FAIL_STYLE, "qb-no-gait")
                return None

    def _update(self, values: dict, guess) -> GaitSnapshot:
        if guess is None and self.last_good is not None:
            guess = self.last_good.found()[0].unknowns
        t0 = time.perf_counter()
        snap = solve_gait(values, guess)
        self.solve_ms = 1e3 * (time.perf_counter() - t0)
        self.last = snap
        if snap.ok:
            self.last_good = snap
            fp = snap.found()[0]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ParameterRangeWarning)
                robot = self.robot_of(fp.shape) if self.robot_of else None
            self.figures.show(snap, robot)
            self.numbers.text = numbers_html(snap, robot)
            self.numbers.styles = {"opacity": "1"}
            gait = GAIT_TYPES.get(fp.gait, fp.gait)
            self.status.text = _banner(f"gait found: {gait} ({self.solve_ms:.0f} ms)", OK_STYLE)
        else:
            self.figures.grey(True)
            self.numbers.styles = {"opacity": "0.45"}
            kept = " The last good gait is shown greyed." if self.last_good else ""
            text = f"No gait at these inputs ({snap.status}: {snap.message}).{kept}"
            self.status.text = _banner(text, FAIL_STYLE, "qb-no-gait")
        return snap

    def load(self, values: dict, guess=None) -> GaitSnapshot | None:
        """Show the gait of ``values`` (a map cell, a design) starting from ``guess``."""
        self.inputs.set({k: v for k, v in values.items() if k in self.inputs.fields})
        return self.update(self.inputs.values(), guess)

    def layout(self):
        shape = ", ".join(SHAPE)
        side = pn.Column(self.inputs.layout(), width=430)
        main = pn.Column(
            self.status,
            pn.Row(self.figures.animation, self.figures.multipliers),
            pn.Row(
                pn.Column(*self.figures.histories, sizing_mode="stretch_width"),
                self.numbers,
                sizing_mode="stretch_width",
            ),
            sizing_mode="stretch_width",
        )
        note = f"Drag a slider or type a value: the passive gait of ({shape}) follows live."
        return pn.Row(pn.Column(note, side), main, sizing_mode="stretch_width")
