"""The design report: one self-contained HTML page (inline CSS, images as data URIs) with the
optimum's Table-4 sheet, its comparison with the paper's Table 4, the maps and figures of
section 10, an animation of the chosen robot's gait, the feasibility counts, the inputs and the
timings; beside it design.json (``Design.to_dict()``, NaN as null) and every image as a file.

    from quadbound.design import design
    from quadbound.report import write_report
    write_report(design(), "out/design")          # writes out/design/index.html, ...
"""

from __future__ import annotations

import base64
import html
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..design.honest import (
    catalogue_ratings,
    honest_fields,
    ratings_message,
    sized_torque,
    target_check,
)
from ..jit import can_fork
from . import design_figures as figs

GIF_FRAMES = 60  # at most, for the animation (size and write time)
GIF_DPI = 72
STRIDES = 3


@dataclass(frozen=True)
class Chosen:
    """The optimum's gait re-solved, its energetics, the SI robot, a run and the load point."""

    shape: object
    fixed_point: object
    energetics: object
    robot: object
    trajectory: object
    load: figs.LoadPoint
    demand: object  # GaitDemand over the Froude number, or None


@dataclass(frozen=True)
class Image:
    name: str
    title: str
    caption: str


STEPS = {
    "gait": "the optimum's gait again, and its hip demand over the Froude number (Fig. 12)",
    "figures": "drawing the figures and the gait's animation",
    "comparison": "the comparison with Table 4",
    "html": "index.html",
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
    index.html, design.json and the PNG (and, with ``animate``, GIF) files. ``progress``: a
    callable receiving one line per step with its time, True (stderr), False, or None (stderr
    when it is a terminal). Returns the folder; the step timings are in the page and in
    design.json."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    clock = _Clock(progress)
    chosen = clock.step("gait", chosen_robot, design)
    images = clock.step("figures", _figures, design, chosen, out, animate)
    comparison = clock.step("comparison", compare_with_table4, design, chosen)
    timings = {"design": dict(design.timings), "report": clock.timings}
    page = clock.step("html", _html, design, chosen, images, comparison, timings, out)
    timings["report"]["total"] = clock.total()
    index = out / "index.html"
    index.write_text(page.replace("%REPORT_TOTAL%", f"{timings['report']['total']:.2f}"),
                     encoding="utf-8")  # fmt: skip
    (out / "design.json").write_text(design.to_json(timings=timings, **honest_fields(design)))
    if clock.progress is not None:
        clock.progress(f"report: total {timings['report']['total']:.2f} s -> {index}")
    return out


# --- the chosen robot ---------------------------------------------------------------------------


def optimum_parameters(design) -> dict[str, float]:
    """r, p, j and the gait targets of the optimum (grid values or the fixed inputs)."""
    ds = design.shapes
    point = ds.isel({k: v for k, v in design.optimum_index.items() if k in ds.status.dims})
    g = design.inputs.gait
    fixed = dict(j=design.inputs.j, apex_height=g.apex_height, froude=g.froude,
                 pitch_rate=g.pitch_rate)  # fmt: skip
    out = {}
    for name in ("r", "p", "j", "apex_height", "froude", "pitch_rate"):
        if name in point.coords:
            out[name] = float(point[name])
        else:
            out[name] = float(ds.attrs.get(name, fixed.get(name, math.nan)))
    for name in ("theta_apex", "gamma_back", "gamma_front"):
        out[name] = float(point[name])
    return out


def chosen_robot(design) -> Chosen:
    """Re-solve the optimum's gait from the sweep's solution, its energetics, the SI robot and a
    run of a few strides; the Froude-number demand for Fig. 12 when the drive module has it."""
    import quadbound as qb

    from .. import drive
    from ..errors import ParameterRangeWarning

    v = optimum_parameters(design)
    s = design.optimum
    shape = qb.Shape(v["r"], v["p"], v["j"])
    args = (shape, v["apex_height"], v["froude"], v["pitch_rate"])
    losses = design.inputs.losses
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterRangeWarning)
        fp, en = design.fixed_point, design.energetics
        if fp is None or en is None:  # a Design built by hand: solve the optimum's gait again
            fp = qb.find_gait(*args, guess=(v["theta_apex"], v["gamma_back"], v["gamma_front"]))
            if not fp.ok:
                raise RuntimeError(f"the optimum's gait did not re-converge: {fp.message}")
            en = qb.energetics(fp, losses)
        traj = qb.simulate(shape, *fp.apex, fp.gamma_back, fp.gamma_front, strides=STRIDES)
        demand = None
        gait_demand = getattr(drive, "gait_demand", None)
        if gait_demand is not None:
            froude = np.union1d(np.linspace(0.6, 2.4, 10), [v["froude"]])
            demand = gait_demand(shape, froude, v["apex_height"], v["pitch_rate"], losses)
    robot = shape.robot(mass=s.robot_mass, leg_length=s.leg_length, gravity=s.gravity)
    # the torque the sizing held (the sheet's motor load is at it), in m g l0
    sized = sized_torque(design) / (s.robot_mass * s.gravity * s.leg_length)
    load = figs.load_point(design, sized, en.hip_speed_max)
    if demand is not None and en.hip_torque > 0:  # Fig. 12's curves at the same demand
        demand = replace(demand, hip_torque=demand.hip_torque * (sized / en.hip_torque))
    return Chosen(shape, fp, en, robot, traj, load, demand)


# --- figures --------------------------------------------------------------------------------------


def _fig12_caption(design, chosen: Chosen) -> str:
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
    if checks is not None and checks.torque == "mean":
        return f"the mean stance torque x the safety factor {sf:g}"
    return f"the safety factor {sf:g} x max(RMS, peak x continuous / peak rating) over the stride"


def _factors_note(design) -> str:
    if design.inputs.limits == "catalogue":
        return (
            "The load terms use the chosen pair's catalogue no-load speed and stall torque "
            "(limits = 'catalogue'), as its sizing did."
        )
    return f"The load terms use the {design.inputs.factors} scaling factors, as the sizing did."


def _drive_maps(design, chosen: Chosen):
    return list(figs.drive_maps(design, chosen.load))


def _trajectory(design, chosen: Chosen):
    from .trajectory import plot_trajectory

    return plot_trajectory(chosen.trajectory, chosen.robot)


# (files, figure builder, title, caption): each builder returns one figure per file; the
# caption is a string or a function of (design, chosen)
FIGURES = (
    (("pi_map.png",), lambda d, c: figs.index_map(d), "Performance index map (Fig. 17)",
     "Cost of locomotion, the best drive's payload and the P.I. of eq. (56) over the shape "
     "grid; the red star is the optimum. Hatched: no feasible design."),
    (("energetics.png",), lambda d, c: figs.energetics_maps(d), "Energetics over the shape grid",
     "Mechanical (leg friction), ground and overall cost of locomotion; white stars: the "
     "minimum over p for each r, hollow star: the global minimum, red star: the design's "
     "optimum."),
    (("motor_load.png",), lambda d, c: figs.motor_load_figure(d, c.load, c.demand),
     "Motor load (Fig. 12)", _fig12_caption),
    (("fig15_mass_ratio.png", "fig16_payload.png"), _drive_maps,
     ("Mass ratio over motor size and reduction (Fig. 15)",
      "Payload over motor size and reduction (Fig. 16)"),
     "At the optimum shape's hip demand; the star is the chosen drive."),
    (("pareto.png",), lambda d, c: figs.pareto_figure(d), "Pareto front: payload against cost",
     "Every feasible shape with its best drive (grey); the non-dominated front (blue); "
     "the optimum (red star)."),
    (("sensitivity.png",), lambda d, c: figs.sensitivity_figure(d),
     "Sensitivity to weights and density",
     "Left: the optimum's r and p as the cost weight w_e varies at the same total weight "
     "(dotted: the design's w_e). Right: the optimum's payload and leg length as the body "
     "density rho varies (dotted: the design's rho)."),
    (("gait.gif",), None, "Animation of the chosen robot's gait",
     f"{STRIDES} strides of the passive gait in SI units."),
    (("trajectory.png",), _trajectory, "Trajectory of the chosen robot",
     f"{STRIDES} strides of its passive gait, SI units."),
)  # fmt: skip
_JOB: tuple = ()  # (design, chosen, out) for the forked figure processes


def _draw(k: int) -> list[Image]:
    """Draw and save the figures of FIGURES[k] (or the animation); their Image entries."""
    design, chosen, out = _JOB
    names, build, title, caption = FIGURES[k]
    if build is None:
        _animation(chosen, out / names[0])
        fig_list = [None]
    else:
        fig_list = build(design, chosen)
        for name, fig in zip(names, fig_list if isinstance(fig_list, list) else [fig_list],
                             strict=True):  # fmt: skip
            figs.save(fig, out / name, dpi=100)
    titles = title if isinstance(title, tuple) else (title,) * len(names)
    text = caption(design, chosen) if callable(caption) else caption
    return [Image(n, t, text) for n, t in zip(names, titles, strict=True)]


def _figures(design, chosen: Chosen, out: Path, animate: bool) -> list[Image]:
    """Every figure of the report, drawn on two forked processes where the platform forks
    (they are independent; matplotlib's rendering dominates the report's time)."""
    global _JOB
    tasks = [k for k, f in enumerate(FIGURES) if animate or f[1] is not None]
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


def _animation(chosen: Chosen, path: Path) -> None:
    from .trajectory import animate_trajectory

    animate_trajectory(chosen.trajectory, path, chosen.robot, fps=20, min_frames=30,
                       max_frames=GIF_FRAMES, dpi=GIF_DPI)  # fmt: skip


# --- the comparison with Table 4 ------------------------------------------------------------------


def compare_with_table4(design, chosen: Chosen) -> dict:
    """Where the optimum differs from the paper's Table 4, and what the design's own data say
    about why: the ranges of cost and payload over the feasible shapes, the P.I. terms' spans,
    e* along p, the paper's shape on this grid and the paper's drive at the optimum's demand."""
    from ..drive import TABLE4_PRINTED, size
    from ..drive.table4 import TABLE4_MOTOR_MASS

    s, sh, inputs = design.optimum, design.shapes, design.inputs
    t4 = {**TABLE4_PRINTED, "motor_mass": TABLE4_MOTOR_MASS}
    rows = [
        ("r", "leg relative stiffness r", t4["r"], s.r, "-"),
        ("p", "hip separation p", t4["p"], s.p, "-"),
        ("motor_mass", "motor mass m_m", t4["motor_mass"], s.motor_mass, "kg"),
        ("motor_size", "motor size s_m", t4["motor_size"] * 1e3, s.motor_size * 1e3, "mm"),
        ("reduction", "reduction g_p", t4["reduction"], s.reduction, "-"),
        ("payload", "payload m_p", t4["payload"], s.payload, "kg"),
        ("leg_length", "leg length l_0", t4["leg_length"] * 1e3, s.leg_length * 1e3, "mm"),
        ("leg_stiffness", "leg stiffness k (one leg)", t4["leg_stiffness"], s.leg_stiffness,
         "N/m"),
        ("body_length", "body length, hip to hip", t4["body_length"] * 1e3, s.body_length * 1e3,
         "mm"),
        ("inertia", "pitch inertia J = j m d^2, d = p l0 (paper: its printed m (2d)^2 = "
         f"{t4['inertia']:g} kg m^2 / 4, j = 1)", t4["inertia"] / 4, s.inertia, "kg m^2"),
    ]  # fmt: skip
    table = [
        dict(key=k, label=label, paper=a, design=b, unit=u, ratio=b / a if a else math.nan)
        for k, label, a, b, u in rows
    ]
    cost = sh.cost_of_locomotion.where(np.isfinite(sh.payload))
    payload = sh.payload
    c = cost.values[np.isfinite(cost.values)]
    m = payload.values[np.isfinite(payload.values)]
    w_e, w_p = inputs.weights
    facts = dict(
        n_feasible=int(c.size),
        n_shapes=int(sh.status.size),
        cost_min=float(c.min()),
        cost_max=float(c.max()),
        payload_min=float(m.min()),
        payload_max=float(m.max()),
        payload_spread=float(m.max() / m.min() - 1),
        cost_spread=float(c.max() / c.min() - 1),
        cost_term_span=float(w_e * (1 - c.min() / c.max())),
        payload_term_span=float(w_p * (1 - m.min() / m.max())),
        w_e=w_e,
        w_p=w_p,
    )
    facts.update(_along_p(design, cost))
    facts.update(_paper_shape(design, cost))
    facts.update(_paper_drive(design, chosen, size, t4))
    return dict(table=table, facts=facts, catalogue=catalogue_check(design))


def catalogue_check(design) -> list[dict]:
    """The chosen pair's hip limits by the sizing (scaling laws or ratings, as ``limits``) and
    by its catalogue ratings (motor continuous torque x reduction x efficiency, max input
    speed / reduction), against the hip demand."""
    s, pairs = design.optimum, design.pairs
    i = design.optimum_index.get("pair")
    if i is None:
        return []
    i_g, n_g = float(pairs.reduction[i]), float(pairs.efficiency[i])
    law_gear_mass = s.drive_mass / 4 - s.motor_mass
    return [
        dict(label="continuous hip torque limit (demand: the torque the sizing held)",
             unit="N m", sizing=s.hip_torque_limit,
             catalogue=float(pairs.max_cont_torque_Nm[i]) * i_g * n_g,
             demand=sized_torque(design)),
        dict(label="hip speed limit", unit="rad/s", sizing=s.hip_speed_limit,
             catalogue=float(pairs.max_input_speed_rad_s[i]) / i_g, demand=s.hip_speed),
        dict(label="gearhead efficiency", unit="-", sizing=s.efficiency, catalogue=n_g,
             demand=math.nan),
        dict(label="gearhead mass", unit="kg", sizing=law_gear_mass,
             catalogue=float(pairs.gearhead_mass_kg[i]), demand=math.nan),
    ]  # fmt: skip


def _along_p(design, cost) -> dict:
    """e* along p: its ratio between the largest and the smallest p of the grid at the
    optimum's r, against the ratio of p (the 2p factor of eq. 40), and how often it rises."""
    sh = design.shapes
    if "p" not in sh.status.dims or sh.sizes["p"] < 2:
        return {}
    rising = np.diff(cost.transpose(..., "p").values, axis=-1)
    ok = np.isfinite(rising)
    at_r = {"r": design.optimum.r} if "r" in sh.status.dims else {}
    row = cost.sel(at_r, method="nearest") if at_r else cost
    row = row.squeeze()
    good = np.isfinite(row.values)
    if good.sum() < 2:
        return {}
    pv, ev = row.p.values[good], row.values[good]
    rate = sh.total_loss / sh.stride_time
    rate = (rate.sel(at_r, method="nearest") if at_r else rate).squeeze().values[good]
    return dict(
        p_steps=int(ok.sum()),
        p_steps_rising=int((rising[ok] > 0).sum()),
        p_low=float(pv[0]),
        p_high=float(pv[-1]),
        cost_ratio_p=float(ev[-1] / ev[0]),
        power_ratio_p=float(rate[-1] / rate[0]),
        p_ratio=float(pv[-1] / pv[0]),
        optimum_at_p_edge=bool(np.isclose(design.optimum.p, sh.p.values.min())),
        grid_p_min=float(sh.p.values.min()),
    )


def _paper_shape(design, cost) -> dict:
    """The grid point nearest the paper's (r, p) = (25, 0.7431): its cost, payload, P.I., rank."""
    from ..drive import TABLE4_PRINTED

    sh = design.shapes
    if not {"r", "p"} <= set(sh.status.dims):
        return {}
    near = sh.sel(r=TABLE4_PRINTED["r"], p=TABLE4_PRINTED["p"], method="nearest")
    pi = sh.performance_index.values
    value = float(near.performance_index)
    rank = int((pi[np.isfinite(pi)] > value).sum()) + 1 if math.isfinite(value) else -1
    return dict(
        near_r=float(near.r),
        near_p=float(near.p),
        near_cost=float(cost.sel(r=near.r, p=near.p)),
        near_payload=float(near.payload),
        near_pi=value,
        near_rank=rank,
    )


def _paper_drive(design, chosen: Chosen, size, t4) -> dict:
    """The paper's drive (0.190 kg, 34.08 mm, g_p 43, mass law 54) sized at the optimum."""
    s, inputs, v = design.optimum, design.inputs, chosen.shape
    z = size(inputs.target_mass, t4["motor_mass"], t4["motor_size"], t4["reduction"],
             hip_torque=chosen.load.hip_torque, hip_speed=chosen.load.hip_speed, r=v.r, p=v.p,
             j=v.j, factors=inputs.factors, rho=inputs.rho, g=inputs.g)  # fmt: skip
    f = {k: float(np.ravel(getattr(z, k))[0]) for k in ("payload", "robot_mass", "motor_load")}
    return dict(
        paper_drive_payload=f["payload"],
        paper_drive_mass=f["robot_mass"] - f["payload"],
        paper_drive_robot_mass=f["robot_mass"],
        paper_drive_load=f["motor_load"],
        drive_mass=s.drive_mass,
        torque_use=s.torque_use,
        speed_use=s.speed_use,
        rated_torque_use=(catalogue_ratings(design) or {}).get("torque_use", math.nan),
        rated_speed_use=(catalogue_ratings(design) or {}).get("speed_use", math.nan),
    )


# --- html ---------------------------------------------------------------------------------------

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


def _data_uri(path: Path) -> str:
    mime = "image/gif" if path.suffix.lower() == ".gif" else "image/png"
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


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


def _why(design, comparison) -> str:
    f = comparison["facts"]
    s = design.optimum
    items = [
        f"Over the {f['n_feasible']} feasible shapes (of {f['n_shapes']}), the payload of the "
        f"best drive ranges only from {f['payload_min']:.4g} to {f['payload_max']:.4g} kg "
        f"({f['payload_spread']:.2%} spread), while the cost of locomotion e* ranges from "
        f"{f['cost_min']:.4g} to {f['cost_max']:.4g} (a factor {1 + f['cost_spread']:.3g}).",
        f"So in the P.I. of eq. (56) the cost term w_e min(e*)/e* spans "
        f"{f['cost_term_span']:.3g} across shapes and the payload term w_p m_p/max(m_p) only "
        f"{f['payload_term_span']:.3g} (w_e = {f['w_e']:g}, w_p = {f['w_p']:g}): "
        + (
            "the index is decided by the cost, i.e. it picks the shape of least e*."
            if f["cost_term_span"] > f["payload_term_span"]
            else "the payload term varies more, so the index follows the payload."
        ),
    ]
    if "p_steps" in f:
        items.append(
            f"e* = (E*/T*)(2p/Fr) (eq. 40) carries the factor 2p: it rises with p in "
            f"{f['p_steps_rising']} of {f['p_steps']} steps along p of the grid. At the "
            f"optimum's r, going from p = {f['p_low']:.4g} to {f['p_high']:.4g} (x"
            f"{f['p_ratio']:.3g}) multiplies e* by {f['cost_ratio_p']:.3g}, of which the loss "
            f"rate E*/T* contributes x{f['power_ratio_p']:.3g}."
            + (" Hence the smallest p wins." if f["p_steps_rising"] == f["p_steps"] else "")
        )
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
            f"p = {f['near_p']:.4g}, has e* = {_num(f['near_cost'])}, payload "
            f"{_num(f['near_payload'])} kg and P.I. {_num(f['near_pi'])} ({rank} of "
            f"{f['n_feasible']}), against the optimum's e* = {s.cost_of_locomotion:.4g}, "
            f"payload {s.payload:.4g} kg, P.I. {s.performance_index:.4g}."
        )
    items.append(
        f"Drive: the paper's motor (0.190 kg, 34.08 mm, g_p 43) sized at the optimum's shape "
        f"and hip demand by the same equations gives a payload of "
        f"{_num(f['paper_drive_payload'])} kg (drives {_num(f['paper_drive_mass'])} kg, motor "
        f"load {_num(f['paper_drive_load'])}); the catalogue's best drive here weighs "
        f"{f['drive_mass']:.4g} kg for four hips and gives {s.payload:.4g} kg. The payload "
        "m - 4(m_m + m_g) rewards the lightest drive that still meets the hip demand: the chosen "
        f"one uses {f['torque_use']:.1%} of its continuous torque limit and "
        f"{f['speed_use']:.1%} of its speed limit"
        + (
            "."
            if design.inputs.limits == "catalogue"
            else f", as the {design.inputs.factors} scaling laws set them (limits = 'factors'); "
            f"by its own catalogue ratings it uses {f['rated_torque_use']:.1%} of its continuous "
            f"torque and {f['rated_speed_use']:.1%} of its max input speed."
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
        rows.append((_e(measure.replace("_", " ") + (" (used)" if measure == used else "")),
                     *(_num(o[k]) for k in ("r", "p", "payload", "cost_of_locomotion",
                                            "specific_resistance", "performance_index")),
                     _e(o["motor"]), _num(o["reduction"])))  # fmt: skip
    table = _table(
        ("cost measure", "r", "p", "payload (kg)", "e*", "E/(m g x)", "P.I.", "motor", "g_p"),
        rows, table_id="cost-measures", numeric=(1, 2, 3, 4, 5, 6, 8),
    )  # fmt: skip
    p_grid = design.shapes.p.values if "p" in design.shapes.dims else np.array([design.optimum.p])
    edge = {m: o["p"] in (p_grid.min(), p_grid.max()) for m, o in design.cost_optima.items()}
    why = (
        "The paper's cost of locomotion e* = (E*/T*)(2p/Fr) (eq. 40) is the loss rate over the "
        "speed counted in body lengths, Fr/(2p): a shorter body is 'faster' by that count, so "
        "e* falls with p at any loss rate (at the pronk it is exactly proportional to p). The "
        "specific resistance E/(m g x) is the energy per weight and distance run, which is what "
        "a battery pays for; it does not carry the factor p, so its optimum is where the losses "
        "per metre and the drive's payload balance. "
        + ("The e* optimum lies on the grid's smallest p: a wider grid would move it further. "
           if edge.get("paper") else "")
        + ("The specific-resistance optimum lies on a grid edge in p too. "
           if edge.get("specific_resistance") else
           "The specific-resistance optimum lies inside the grid. ")
    )  # fmt: skip
    return table + f"<p class='small'>{_e(why)}</p>"


def _comparison_html(design, comparison) -> str:
    rows = [
        (_e(r["label"]), _num(r["paper"]), _num(r["design"]), _e(r["unit"]), _num(r["ratio"], 3))
        for r in comparison["table"]
    ]
    table = _table(("quantity", "paper (Table 4)", "this design", "unit", "design / paper"),
                   rows, table_id="table4-comparison", numeric=(1, 2, 4))  # fmt: skip
    note = (
        "<p class='small'>Paper values: Table 4 with the motor mass read as 0.190 kg "
        "(docs/errata.md#E9; printed 19.00e-3 kg).</p>"
    )
    out = table + note + "<h3>Why</h3>" + _why(design, comparison)
    check = comparison.get("catalogue") or []
    if check:
        rows = [
            (_e(c["label"]), _num(c["sizing"]), _num(c["catalogue"]), _num(c["demand"]),
             _e(c["unit"]))
            for c in check
        ]  # fmt: skip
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
            )  # fmt: skip
            + f"<p>{_e(verdict)}</p>"
        )
    return out


def _figure_html(image: Image, out: Path) -> str:
    return (
        f"<figure><img src='{_data_uri(out / image.name)}' alt='{_e(image.title)}' "
        f"data-file='{_e(image.name)}'><figcaption><b>{_e(image.title)}.</b> "
        f"{_e(image.caption)} <span class='small'>({_e(image.name)})</span></figcaption>"
        "</figure>"
    )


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


def _html(design, chosen, images, comparison, timings, out: Path) -> str:
    s = design.optimum
    by_name = {i.name: i for i in images}
    sheet = _table(("Parameter", "Symbol", "Value", "Unit"),
                   [tuple(_e(c) for c in row) for row in s.rows()], table_id="design-sheet",
                   numeric=(2,))  # fmt: skip
    total = sum(design.counts.values())
    counts = _table(
        ("reason", "evaluations", "share"),
        [(_e(k), _num(v), f"{v / total:.2%}" if total else "") for k, v in design.counts.items()],
        table_id="feasibility",
        numeric=(1, 2),
    )
    w = design.weight_sensitivity
    weights = _table(
        ("w_e", "r", "p", "payload (kg)", "e*", "motor", "g_p"),
        [
            tuple(_num(w[k].values[i]) for k in ("w_e", "r", "p", "payload", "cost_of_locomotion"))
            + (_e(w.motor.values[i]), _num(w.reduction.values[i]))
            for i in range(w.sizes["w_e"])
        ],
        table_id="weight-sensitivity",
        numeric=(0, 1, 2, 3, 4, 6),
    )
    d = design.density_sensitivity
    density = _table(
        ("rho (kg/m^3)", "r", "p", "payload (kg)", "l_0 (mm)", "motor", "g_p"),
        [
            tuple(_num(d[k].values[i]) for k in ("rho", "r", "p", "payload"))
            + (
                _num(d.leg_length.values[i] * 1e3),
                _e(d.motor.values[i]),
                _num(d.reduction.values[i]),
            )  # fmt: skip
            for i in range(d.sizes["rho"])
        ],
        table_id="density-sensitivity",
        numeric=(0, 1, 2, 3, 4, 6),
    )
    timing_rows = [(f"design: {_e(k)}", f"{v:.2f}") for k, v in timings["design"].items()]
    timing_rows += [(f"report: {_e(k)}", f"{v:.2f}") for k, v in timings["report"].items()]
    timing_rows.append(("report: total", "%REPORT_TOTAL%"))
    fig = lambda name: _figure_html(by_name[name], out) if name in by_name else ""  # noqa: E731
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>quadbound design, {s.robot_mass:.4g} kg</title><style>{CSS}</style></head><body>",
        f"<h1>{_e(_title(design))}</h1>",
        f"<p class='headline' id='headline'>{_headline(design)}</p>",
        _warnings(design),
        "<p class='small'>Chatzakos &amp; Papadopoulos, section 10: the performance index "
        "P.I. = w_e min(e*)/e* + w_p m_p/max(m_p) (eq. 56, maximised) over the shape grid and "
        f"the {design.inputs.pairs:,} compatible catalogue motor/gearhead pairs.</p>",
        f"<p class='small' id='not-orderable'>{_not_orderable(design.pairs)}</p>",
        "<h2>Design sheet (Table 4)</h2>",
        sheet,
        "<h2>Two cost measures</h2>",
        _cost_measures_html(design),
        "<h2>How this compares with the paper's Table 4</h2>",
        _comparison_html(design, comparison),
        "<h2>Performance index map (Fig. 17)</h2>",
        fig("pi_map.png"),
        "<h2>Energetics</h2>",
        fig("energetics.png"),
        "<h2>Motor load (Fig. 12)</h2>",
        fig("motor_load.png"),
        "<h2>Drive design maps (Figs. 15 and 16)</h2>",
        fig("fig15_mass_ratio.png"),
        fig("fig16_payload.png"),
        "<h2>Pareto front</h2>",
        fig("pareto.png"),
        "<h2>Sensitivity</h2>",
        fig("sensitivity.png"),
        "<h3>Weights</h3>",
        weights,
        "<h3>Body density</h3>",
        density,
        "<h2>The chosen robot's gait</h2>",
        fig("gait.gif"),
        fig("trajectory.png"),
        _control_html(design, out),
        "<h2>Feasibility</h2>",
        f"<p>{total:,} (shape, drive pair) evaluations; first failing reason per evaluation.</p>",
        counts,
        "<h2>Inputs</h2>",
        _table(("input", "value"), _inputs_rows(design.inputs.to_dict()), table_id="inputs"),
        "<h2>Timings (s)</h2>",
        _table(("step", "seconds"), timing_rows, table_id="timings", numeric=(1,)),
        "<p class='small'>Files beside this page: design.json and every image.</p>",
        "</body></html>",
    ]
    return "\n".join(parts)


def _control_html(design, out: Path) -> str:
    """The stride controller of the chosen gait: verdict and basin plot (quadbound.control)."""
    from ..control import design_control, plot_basin
    from ..control._design import design_controller

    c = design_control(design)
    if "stabilised" not in c:
        return f"<h2>Stride control</h2><p>{_e(c.get('message', ''))}</p>"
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
    note = (
        "Discrete LQR on the apex-to-apex map linearised at the active gait, inputs the two "
        "touchdown angles and the stance hip torque, updated at each apex; the torque saturates "
        f"at the drive's peak rating over the safety factor ({c['torque_limit']:.3g} m g l0 per "
        "leg pair)."
    )
    html = f"<h2>Stride control</h2><p id='control'>{_e(text)}</p><p class='small'>{_e(note)}</p>"
    _, basin = design_controller(design)
    fig = plot_basin(basin)
    fig.savefig(out / "control_basin.png", dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    image = Image("control_basin.png", "Recovery basin of the stride controller", note)
    return html + _figure_html(image, out)
