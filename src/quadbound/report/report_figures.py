"""The design report's figures (report/design_report.py places them on its page): the maps
and figures of section 10, the optimum's motor load, drive maps, Pareto front, sensitivities,
the gait's animation and trajectory and the stride controller's basin, each drawn and saved by
a builder of FIGURES, on two forked processes where the platform forks."""

from __future__ import annotations

from pathlib import Path

from ..design.checks import TorqueDemand
from ..design.details import STRIDES, OptimumDetails
from ..design.honest import sized_torque
from ..drive import DriveLimits
from ..jit import can_fork
from ..page import Figure
from . import design_figures as figs

GIF_FRAMES = 60  # at most, for the animation (size and write time)
GIF_DPI = 72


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


def control_caption(design, chosen) -> str:
    """The stride controller's basin caption (under the figure and in the page's control
    block): the law and its torque limit."""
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
        control_caption,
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


def draw_figures(design, chosen: OptimumDetails, out: Path, animate: bool) -> list[Figure]:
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
