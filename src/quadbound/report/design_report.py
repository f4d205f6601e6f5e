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

from ..design.checks import TorqueDemand
from ..design.details import STRIDES, OptimumDetails
from ..design.evaluations import write_evaluations
from ..design.honest import (
    honest_fields,
    sized_torque,
)
from ..drive import DriveLimits
from ..jit import can_fork
from ..page import Block, Figure, Html, Page, Part
from . import design_figures as figs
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
from .table4_comparison import compare_with_table4

GIF_FRAMES = 60  # at most, for the animation (size and write time)
GIF_DPI = 72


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
    images = clock.step("figures", _figures, design, chosen, out, animate)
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


# --- figures --------------------------------------------------------------------------------------


def _fig12_caption(design, chosen: OptimumDetails) -> str:
    s = design.optimum
    if figs.has_fig12(chosen.demand):
        return (
            "Fig. 12: the optimum gait's load curves over the Froude number (upper: varying L at "
            f"the optimum's M = {s.mass_ratio:.4g}; lower: varying M at its L = "
            f"{s.length_ratio:.4g}), the optimum's load point starred: its motor load "
            f"{s.motor_load:.4g} is the design sheet's, at the torque the sizing held "
            f"({sized_torque(design):.4g} N m per hip: {_demand_words(design)}; the curves take "
            "each Froude number's mean torque times the optimum's ratio of the two). "
            + _factors_note(design)
        )
    return (
        "The optimum's load point under the universal motor line, eq. (46): its motor load "
        f"{s.motor_load:.4g} is the design sheet's. " + _factors_note(design)
    )


def _demand_words(design) -> str:
    checks = getattr(design.inputs, "checks", None)
    sf = design.optimum.safety_factor
    if checks is not None and checks.torque == TorqueDemand.MEAN:
        return f"the mean stance torque x the safety factor {sf:g}"
    return f"the safety factor {sf:g} x max(RMS, peak x continuous / peak rating) over the stride"


def _factors_note(design) -> str:
    if design.inputs.limits == DriveLimits.CATALOGUE:
        return (
            "The load terms use the chosen pair's catalogue no-load speed and stall torque "
            "(limits = 'catalogue'), as its sizing did."
        )
    return f"The load terms use the {design.inputs.factors} scaling factors, as the sizing did."


def _drive_maps(design, chosen: OptimumDetails):
    return list(figs.drive_maps(design, chosen.load))


def _trajectory(design, chosen: OptimumDetails):
    from .trajectory import plot_trajectory

    return plot_trajectory(chosen.trajectory, chosen.robot)


CONTROL_FIGURE = "control_basin.png"


def _control_figure(design, chosen) -> list:
    """The stride controller's recovery basin (quadbound.control.plot_basin), or none where
    the controller did not run (the page's control block says why)."""
    from ..control import plot_basin

    if design.control is None or "stabilised" not in design.control.to_dict():
        return []
    return [plot_basin(design.control.basin)]


def _control_caption(design, chosen) -> str:
    limit = design.control.to_dict()["torque_limit"]
    return (
        "Discrete LQR on the apex-to-apex map linearised at the active gait, inputs the two "
        "touchdown angles and the stance hip torque, updated at each apex; the torque saturates "
        f"at the drive's peak rating over the safety factor ({limit:.3g} m g l0 per leg pair)."
    )


# (files, figure builder, title, caption): each builder returns one figure per file; the
# caption is a string or a function of (design, chosen)
FIGURES = (
    (
        ("pi_map.png",),
        lambda d, c: figs.index_map(d),
        "Performance index map (Fig. 17)",
        "Cost of locomotion, the best drive's payload and the P.I. of eq. (56) over the shape "
        "grid; the red star is the optimum. Hatched: no feasible design.",
    ),
    (
        ("machine_demand.png",),
        lambda d, c: figs.machine_demand_maps(d),
        "The machine model's demand over the template's",
        "At every shape the machine model evaluated (its screen or its full orbit), the ratio "
        "of its orbit's hip demand per physical hip to the massless-leg template's with the "
        "same drive's rotor: where the template's sizing falls short. Hatched: not evaluated "
        "(no gait, no drive, or no screened orbit); the red star is the optimum.",
    ),
    (
        ("energetics.png",),
        lambda d, c: figs.energetics_maps(d),
        "Energetics over the shape grid",
        "Mechanical (leg friction), ground and overall cost of locomotion; white stars: the "
        "minimum over p for each r, hollow star: the global minimum, red star: the design's "
        "optimum.",
    ),
    (
        ("motor_load.png",),
        lambda d, c: figs.motor_load_figure(d, c.load, c.demand),
        "Motor load (Fig. 12)",
        _fig12_caption,
    ),
    (
        ("fig15_mass_ratio.png", "fig16_payload.png"),
        _drive_maps,
        (
            "Mass ratio over motor size and reduction (Fig. 15)",
            "Payload over motor size and reduction (Fig. 16)",
        ),
        "At the optimum shape's hip demand; the star is the chosen drive.",
    ),
    (
        ("pareto.png",),
        lambda d, c: figs.pareto_figure(d),
        "Pareto front: payload against cost",
        "Every feasible shape with its best drive (grey); the non-dominated front (blue); "
        "the optimum (red star).",
    ),
    (
        ("sensitivity.png",),
        lambda d, c: figs.sensitivity_figure(d),
        "Sensitivity to weights and density",
        "Left: the optimum's r and p as the cost weight w_e varies at the same total weight "
        "(dotted: the design's w_e). Right: the optimum's payload and leg length as the body "
        "density rho varies (dotted: the design's rho).",
    ),
    (
        ("gait.gif",),
        None,
        "Animation of the chosen robot's gait",
        f"{STRIDES} strides of the passive gait in SI units.",
    ),
    (
        ("trajectory.png",),
        _trajectory,
        "Trajectory of the chosen robot",
        f"{STRIDES} strides of its passive gait, SI units.",
    ),
    (
        (CONTROL_FIGURE,),
        _control_figure,
        "Recovery basin of the stride controller",
        _control_caption,
    ),
)
_JOB: tuple = ()  # (design, chosen, out) for the forked figure processes
# drawn first: measured on the default design, the gif 0.65 s, Figs. 15/16 0.6 s, the control
# basin 0.45 s, each of the others 0.1-0.3 s
SLOWEST_FIGURES = ("gait.gif", "fig15_mass_ratio.png", CONTROL_FIGURE)


def _draw(k: int) -> list[Figure]:
    """Draw and save the figures of FIGURES[k] (or the animation); their page Figures."""
    design, chosen, out = _JOB
    names, build, title, caption = FIGURES[k]
    if build is None:
        _animation(chosen, out / names[0])
    else:
        built = build(design, chosen)  # a list: one figure per file, or none (not drawn)
        if isinstance(built, list) and not built:
            return []
        for name, fig in zip(names, built if isinstance(built, list) else [built], strict=True):
            figs.save(fig, out / name, dpi=100)
    titles = title if isinstance(title, tuple) else (title,) * len(names)
    text = caption(design, chosen) if callable(caption) else caption
    return [Figure(n, t, text) for n, t in zip(names, titles, strict=True)]


def _figures(design, chosen: OptimumDetails, out: Path, animate: bool) -> list[Figure]:
    """Every figure of the report, drawn on two forked processes where the platform forks
    (they are independent; matplotlib's rendering dominates the report's time), the longest
    first (SLOWEST_FIGURES) so that neither process is left with one at the end."""
    global _JOB
    tasks = [k for k, f in enumerate(FIGURES) if animate or f[1] is not None]
    tasks.sort(key=lambda k: FIGURES[k][0][0] not in SLOWEST_FIGURES)  # (a stable sort)
    _JOB = (design, chosen, out)
    try:
        if can_fork():
            import multiprocessing as mp

            with mp.get_context("fork").Pool(2) as pool:
                drawn = pool.map(_draw, tasks, chunksize=1)
        else:
            drawn = [_draw(k) for k in tasks]
    finally:
        _JOB = ()
    return [image for images in drawn for image in images]


def _animation(chosen: OptimumDetails, path: Path) -> None:
    from .trajectory import animate_trajectory

    animate_trajectory(
        chosen.trajectory,
        path,
        chosen.robot,
        fps=20,
        min_frames=30,
        max_frames=GIF_FRAMES,
        dpi=GIF_DPI,
    )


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
    note = _control_caption(design, None)
    html = f"<h2>Stride control</h2><p id='control'>{_e(text)}</p><p class='small'>{_e(note)}</p>"
    return (html, *figures)
