"""The 3-D verify's figures: the apexes and the lateral state (roll, yaw, lateral position) per
stride, and the last strides rendered by MuJoCo (render.py) as a strip and a GIF."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .verify_figures import rendered, run_status, save_figure

FIGURES_3D = ("verify3d_state.png", "verify3d_render.png")
ANIMATION_3D = "verify3d_run.gif"


def figures(folder: Path, out, result: dict, machine) -> None:
    """verify3d_state.png, verify3d_render.png and verify3d_run.gif in ``folder`` (a note in
    the result where MuJoCo cannot render)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    apexes = np.asarray(out.apexes, dtype=float).reshape(-1, 4)
    t = np.asarray(out.t, dtype=float)
    lat = np.asarray(out.lateral, dtype=float).reshape(-1, 3)
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.5))
    names = ("height y / l0", "pitch theta (rad)", "speed xdot / sqrt(g l0)")
    fixed = np.asarray(result["fixed_point_apex"])
    for k, ax in enumerate(axes[0]):
        ax.plot(np.arange(len(apexes)), apexes[:, k], "o-", ms=3, label="3-D robot")
        ax.axhline(fixed[k], color="tab:red", ls=":", lw=1.2, label="the law's fixed point")
        ax.set_xlabel("apex (stride)")
        ax.set_ylabel(names[k])
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    lim = result.get("lateral_limit_deg", np.nan)
    rows = (
        (np.degrees(lat[:, 0]), "roll (deg)", lim),
        (np.degrees(lat[:, 1] - lat[0, 1]), "yaw - yaw at start (deg)", lim),
        (1e3 * (lat[:, 2] - lat[0, 2]), "lateral position (mm)", None),
    )
    for ax, (values, label, limit) in zip(axes[1], rows, strict=True):
        ax.plot(t[: len(values)], values, lw=0.9)
        if limit is not None:
            for sgn in (1, -1):
                ax.axhline(sgn * limit, color="tab:red", ls=":", lw=1.2)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"The 3-D robot, {result['strides_completed']} strides ({run_status(result)}): |roll| max "
        f"{result['roll_max_deg']:.3g} deg, yaw drift {result['yaw_drift_deg']:.3g} "
        f"deg, lateral drift {1e3 * result['lateral_drift_m']:.3g} mm",
        fontsize=10,
    )
    save_figure(fig, folder / FIGURES_3D[0], plt)
    why = rendered(folder, out, machine, FIGURES_3D[1], ANIMATION_3D)
    if why:
        result["notes"].append(f"MuJoCo's renderer: {why}; no pictures of the 3-D run")
