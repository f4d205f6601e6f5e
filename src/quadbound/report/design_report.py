"""The design report: one self-contained HTML page (inline CSS, images as data URIs) with the
optimum's Table-4 sheet, its comparison with the paper's Table 4, the maps and figures of
section 10, an animation of the chosen robot's gait, the feasibility counts, the inputs and the
timings; beside it design.json (``Design.to_dict()``, NaN as null), every image as a file and
page.json, the page as a model (quadbound/page.py) that ``quadbound verify`` renders again.

    from quadbound.design import design
    from quadbound.report import write_report
    write_report(design(), "out/design")          # writes out/design/index.html, ...
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from ..design.details import OptimumDetails
from ..design.evaluations import write_evaluations
from ..design.honest import honest_fields
from ..page import Block, Figure, Html, Page, Part
from .html_parts import (
    CSS,
    _comparison_html,
    _cost_measures_html,
    _e,
    _headline,
    _inputs_rows,
    _not_orderable,
    _num,
    _table,
    _title,
    _warnings,
)
from .report_figures import CONTROL_FIGURE, control_caption, draw_figures
from .table4_comparison import compare_with_table4

STEPS = {
    "gait": "the optimum's gait, run and demand as the design computed them",
    "figures": "drawing the figures and the gait's animation",
    "comparison": "the comparison with Table 4",
    "html": "the page (page.json, index.html)",
}


class _Clock:
    def __init__(self, progress):
        self.timings: dict[str, float] = {}
        self.progress = _progress(progress)
        self.t0 = time.perf_counter()

    def step(self, name: str, fn, *args, **kwargs):
        begin = getattr(self.progress, "begin", None)  # a heartbeat: what is being done now
        if begin is not None:
            begin(f"report: {STEPS.get(name, name)}")
        t = time.perf_counter()
        out = fn(*args, **kwargs)
        self.timings[name] = time.perf_counter() - t
        if self.progress is not None:
            self.progress(f"report: {name} {self.timings[name]:.2f} s")
        return out

    def total(self) -> float:
        return time.perf_counter() - self.t0


def _progress(progress) -> Callable[[str], None] | None:
    """One line per step: a callable receives it; True prints to stderr, None does so only on
    a terminal (as the sweep's progress bar), False is silent."""
    import sys

    if callable(progress):
        return progress
    if progress is None:
        progress = sys.stderr.isatty()
    return (lambda line: print(line, file=sys.stderr, flush=True)) if progress else None


def write_report(design, out_dir, *, animate: bool = True, progress=None) -> Path:
    """Write the report of ``design`` (a :class:`quadbound.design.Design`) into ``out_dir``:
    index.html, page.json, design.json and the PNG (and, with ``animate``, GIF) files.
    ``progress``: a callable receiving one line per step with its time, True (stderr), False,
    or None (stderr when it is a terminal). Returns the folder; the step timings are in the
    page and in design.json."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    clock = _Clock(progress)
    chosen = clock.step("gait", chosen_robot, design)
    images = clock.step("figures", draw_figures, design, chosen, out, animate)
    comparison = clock.step("comparison", compare_with_table4, design, chosen)
    timings = {"design": dict(design.timings), "report": clock.timings}
    page = clock.step("html", _page, design, chosen, images, comparison, timings, out)
    timings["report"]["total"] = clock.total()
    index = page.with_block(_timings_block(timings)).write(out)
    (out / "design.json").write_text(design.to_json(timings=timings, **honest_fields(design)))
    write_evaluations(design, out)  # every shape's payload and costs, for the explorer
    if clock.progress is not None:
        clock.progress(f"report: total {timings['report']['total']:.2f} s -> {index}")
    return out


# --- the chosen robot ---------------------------------------------------------------------------


def chosen_robot(design) -> OptimumDetails:
    """The optimum as the design computed it for the report (:class:`OptimumDetails`)."""
    if design.details is None:
        raise ValueError("the design has no details of its optimum: make it with design()")
    return design.details


# --- the comparison with Table 4 ------------------------------------------------------------------


def _page(design, chosen, figures: list[Figure], comparison, timings, out: Path) -> Page:
    """The report's page: the design's blocks in order, the verdict box after the headline."""
    s = design.optimum
    by_name = {f.file: f for f in figures}
    fig = lambda name: (by_name[name],) if name in by_name else ()  # noqa: E731
    body = (
        _block("headline", f"<p class='headline' id='headline'>{_headline(design)}</p>"),
        _block("warnings", _warnings(design)),
        _block(
            "about",
            "<p class='small'>Chatzakos &amp; Papadopoulos, section 10: the performance index "
            "P.I. = w_e min(e*)/e* + w_p m_p/max(m_p) (eq. 56, maximised) over the shape grid "
            f"and the {design.inputs.pairs:,} compatible catalogue motor/gearhead pairs.</p>",
            f"<p class='small' id='not-orderable'>{_not_orderable(design.pairs)}</p>",
        ),
        _block("sheet", "<h2>Design sheet (Table 4)</h2>", _sheet_table(s)),
        _block("cost-measures", "<h2>Two cost measures</h2>", _cost_measures_html(design)),
        _block(
            "comparison",
            "<h2>How this compares with the paper's Table 4</h2>",
            _comparison_html(design, comparison),
        ),
        _block("pi-map", "<h2>Performance index map (Fig. 17)</h2>", *fig("pi_map.png")),
        _block("energetics", "<h2>Energetics</h2>", *fig("energetics.png")),
        _block("motor-load", "<h2>Motor load (Fig. 12)</h2>", *fig("motor_load.png")),
        _block(
            "drive-maps",
            "<h2>Drive design maps (Figs. 15 and 16)</h2>",
            *fig("fig15_mass_ratio.png"),
            *fig("fig16_payload.png"),
        ),
        _block("pareto", "<h2>Pareto front</h2>", *fig("pareto.png")),
        _block(
            "sensitivity",
            "<h2>Sensitivity</h2>",
            *fig("sensitivity.png"),
            "<h3>Weights</h3>",
            _weights_table(design),
            "<h3>Body density</h3>",
            _density_table(design),
        ),
        _block(
            "gait",
            "<h2>The chosen robot's gait</h2>",
            *fig("gait.gif"),
            *fig("trajectory.png"),
        ),
        _block("control", *_control_parts(design, fig(CONTROL_FIGURE))),
        _block("machine", *_machine_parts(design, fig("machine_demand.png"))),
        _block("screening", _screening_html(design)),
        _block("feasibility", *_feasibility_parts(design)),
        _block(
            "inputs",
            "<h2>Inputs</h2>",
            _table(("input", "value"), _inputs_rows(design.inputs.to_dict()), table_id="inputs"),
        ),
        _timings_block(timings),
        _block(
            "files",
            "<p class='small'>Files beside this page: design.json, page.json (this page's "
            "model, which <code>quadbound verify</code> renders again) and every image.</p>",
        ),
    )
    return Page(
        title=f"quadbound design, {s.robot_mass:.4g} kg",
        heading=_title(design),
        style=CSS,
        body=body,
        verdict_after="headline",
    )


def _block(name: str, *parts: str | Part) -> Block:
    """A body block of HTML strings and page parts."""
    return Block(name, tuple(Html(p) if isinstance(p, str) else p for p in parts))


def _sheet_table(sheet) -> str:
    return _table(
        ("Parameter", "Symbol", "Value", "Unit"),
        [tuple(_e(c) for c in row) for row in sheet.rows()],
        table_id="design-sheet",
        numeric=(2,),
    )


def _weights_table(design) -> str:
    from ..design.checks import COSTS

    w = design.weight_sensitivity
    used = COSTS[design.inputs.cost]  # the cost measure of the index
    return _table(
        (
            "w_e",
            "r",
            "p",
            "payload (kg)",
            "e*" if used == "cost_of_locomotion" else "E/(m g x)",
            "motor",
            "g_p",
        ),
        [
            tuple(_num(w[k].values[i]) for k in ("w_e", "r", "p", "payload", used))
            + (_e(w.motor.values[i]), _num(w.reduction.values[i]))
            for i in range(w.sizes["w_e"])
        ],
        table_id="weight-sensitivity",
        numeric=(0, 1, 2, 3, 4, 6),
    )


def _density_table(design) -> str:
    d = design.density_sensitivity
    return _table(
        ("rho (kg/m^3)", "r", "p", "payload (kg)", "l_0 (mm)", "motor", "g_p"),
        [
            tuple(_num(d[k].values[i]) for k in ("rho", "r", "p", "payload"))
            + (
                _num(d.leg_length.values[i] * 1e3),
                _e(d.motor.values[i]),
                _num(d.reduction.values[i]),
            )
            for i in range(d.sizes["rho"])
        ],
        table_id="density-sensitivity",
        numeric=(0, 1, 2, 3, 4, 6),
    )


def _feasibility_parts(design) -> tuple[str, ...]:
    total = sum(design.counts.values())
    counts = _table(
        ("reason", "evaluations", "share"),
        [(_e(k), _num(v), f"{v / total:.2%}" if total else "") for k, v in design.counts.items()],
        table_id="feasibility",
        numeric=(1, 2),
    )
    return (
        "<h2>Feasibility</h2>",
        f"<p>{total:,} (shape, drive pair) evaluations; first failing reason per evaluation.</p>",
        counts,
    )


def _timings_block(timings) -> Block:
    """The timings table of every step timed so far (the report's total once known)."""
    rows = [(f"design: {_e(k)}", f"{v:.2f}") for k, v in timings["design"].items()]
    rows += [(f"report: {_e(k)}", f"{v:.2f}") for k, v in timings["report"].items()]
    return _block(
        "timings",
        "<h2>Timings (s)</h2>",
        _table(("step", "seconds"), rows, table_id="timings", numeric=(1,)),
    )


def _screening_html(design) -> str:
    """The candidates the design put to its MuJoCo check, best first by eq. (56)."""
    if not design.screening:
        return ""
    rows = [
        (
            str(c.rank),
            f"{c.sheet.r:g}",
            f"{c.sheet.p:g}",
            _e(c.sheet.motor),
            _e(c.sheet.gearhead),
            f"{c.performance_index:.4g}",
            "passed" if r.passed else ("failed" if r.run else "not needed"),
            _e("; ".join(r.reasons) or r.summary),
        )
        for c, r in design.screening
    ]
    verdict = "the design is the best that passed"
    if not design.verified:
        verdict = "none passed: the design shown is the best by eq. (56), and it FAILS in MuJoCo"
    return (
        "<h2 id='candidates'>The candidates in MuJoCo</h2>"
        f"<p>The best designs by eq. (56), each run in MuJoCo (verify, its default stride law: "
        f"the machine model's orbit under the drive's limits and its whole-state LQR): "
        f"{verdict}.</p>"
        + _table(
            ("rank", "r", "p", "motor", "gearhead", "P.I.", "MuJoCo", "why"),
            rows,
            table_id="candidates-table",
            numeric=(0, 1, 2, 5),
        )
    )


def _machine_parts(design, figures: tuple[Figure, ...] = ()) -> tuple[str | Part, ...]:
    """The shapes evaluated in full on the machine model (design/on_machine.py), in the order
    run, after a sentence on the screen of every shape and ``figures`` (its demand maps)."""
    if not design.machine:
        return ()
    full = [ev for ev in design.machine.values() if not ev.screened]
    screen = design.machine_screen
    rows = []
    for ev in full:
        d = ev.to_dict()
        si = d["demand_si"] or {}
        rows.append(
            (
                f"{d['r']:g}",
                f"{d['p']:g}",
                _e(d["motor"]),
                _e(d["status"]),
                str(d["strides"]),
                f"{d['seconds']:.2f}",
                *(
                    f"{si[k]:.4g}" if k in si else "-"
                    for k in ("torque_rms", "torque_peak", "speed_peak")
                ),
            )
        )
    o = design.optimum
    sheet = (
        f"The design's sheet is the machine model's: RMS / peak hip torque "
        f"{o.hip_torque_rms:.4g} / {o.hip_torque_peak:.4g} N m, peak speed "
        f"{o.hip_speed:.4g} rad/s (the template's {o.template_hip_torque_rms:.4g} / "
        f"{o.template_hip_torque_peak:.4g} N m, {o.template_hip_speed:.4g} rad/s)."
        if o.demand_model == "machine model"
        else "The design's sheet is the TEMPLATE's: its shape was not evaluated."
    )
    about = (
        "Every shape with a gait and a drive was first screened on the machine model (of "
        f"those not evaluated in full, {screen['orbits']} of {screen['shapes']} with an orbit; "
        f"{screen['strides']} strides, {screen['seconds']:.1f} s CPU): a ranking's orbit "
        "(residual 1e-4, the demand to ~3e-4) whose demand replaced the template's there, "
        "every drive sized again on it. The shapes whose screen found no orbit rank by the "
        "template's demand scaled by the machine's median ratio to it (RMS torque, peak "
        "torque, peak speed). The best were then evaluated in full (the table)."
        if screen
        else "The template ranks every shape; the best are evaluated on the machine model, "
        "the shapes not evaluated ranked by the template's demand scaled by the machine's "
        "median ratio to it (RMS torque, peak torque, peak speed)."
    )
    return (
        "<h2 id='machine-model'>The shapes on the machine model</h2>"
        "<p>The machine model is the compiled multibody robot of robot.xml (legs with mass, "
        "the rotors, the swing servo, the ground): its periodic bound at the design's leg mass, "
        f"whose stride's hip demand replaces the template's. {_e(about)} {_e(sheet)}</p>",
        *figures,
        _table(
            (
                "r",
                "p",
                "motor",
                "orbit",
                "strides",
                "CPU s",
                "RMS torque N m",
                "peak torque N m",
                "peak speed rad/s",
            ),
            rows,
            table_id="machine-table",
            numeric=(0, 1, 4, 5, 6, 7, 8),
        ),
    )


def _control_parts(design, figures: tuple[Figure, ...] = ()) -> tuple[str | Part, ...]:
    """The stride controller of the chosen gait: verdict and basin plot (quadbound.control;
    ``figures``: the plot, drawn with the report's others)."""
    c = design.control.to_dict()
    if "stabilised" not in c:
        return (f"<h2>Stride control</h2><p>{_e(c.get('message', ''))}</p>",)
    yes = {True: "yes", False: "no"}
    rows = c["basin"]["table"]
    recovers = "; ".join(
        f"{r['perturbation'].replace('_', ' ')} {r['range']}: {r['recovered']:.0%}" for r in rows
    )
    text = (
        f"stable open loop: {yes[c['stable_open_loop']]}; stabilised with feedback: "
        f"{yes[c['stabilised']]}, closed-loop radius {c['closed_loop_radius']:.3g} (open loop "
        f"{c['open_loop_radius']:.3g}); recovers (apex error to {c['basin']['tolerance']:g} "
        f"within {c['basin']['strides']} strides, share of starts) from {recovers}."
    )
    note = control_caption(design, None)
    html = f"<h2>Stride control</h2><p id='control'>{_e(text)}</p><p class='small'>{_e(note)}</p>"
    return (html, *figures)
