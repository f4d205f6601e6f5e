"""verify's figures: the apexes, the hip torque and speed, the motor's torque-speed plane, the
frames of the last strides drawn from the body poses and rendered by MuJoCo (render.py)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .model import Machine, MachineModel

FIGURES = (
    "verify_apex.png",
    "verify_hip.png",
    "verify_motor.png",
    "verify_frames.png",
    "verify_render.png",
)
ANIMATION = "verify_run.gif"  # the last strides by MuJoCo's renderer


def figures(folder: Path, out, result: dict, machine: Machine, spec) -> None:
    """Every figure of a verify run into ``folder`` (a note in the result where MuJoCo cannot
    render)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = (
        "height y / l0",
        "pitch theta (rad)",
        "speed xdot / sqrt(g l0)",
        "pitch rate thetadot sqrt(l0/g)",
    )
    apexes = np.asarray(out.apexes, dtype=float).reshape(-1, 4)
    nominal = np.asarray(result["template_apex"])
    fixed = np.asarray(result["fixed_point_apex"])
    mujoco_fp = result.get("calibration") is not None
    fig, axes = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True)
    for k, ax in enumerate(axes.flat):
        ax.plot(np.arange(len(apexes)), apexes[:, k], "o-", ms=3, label="MuJoCo")
        ax.axhline(nominal[k], color="k", ls="--", lw=1, label="template fixed point")
        if mujoco_fp:
            ax.axhline(
                fixed[k], color="tab:red", ls=":", lw=1.2, label="MuJoCo fixed point (the law's)"
            )
        ax.set_ylabel(names[k])
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("apex (stride)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(
        f"Apex states per stride ({result['strides_completed']} strides, {run_status(result)}; "
        f"law: {result['law']}, swing: {result['swing']})",
        fontsize=10,
    )
    save_figure(fig, folder / FIGURES[0], plt)

    t = np.asarray(out.t)
    tq = np.asarray(out.torque, dtype=float).reshape(-1, 2)
    sp = np.asarray(out.speed, dtype=float).reshape(-1, 2)
    stance = np.asarray(out.stance, dtype=bool).reshape(-1, 2)
    # the last three strides (the whole run is too dense to read); the peaks are the run's
    keep = _last_three_strides(out)
    t, tq, sp, stance = t[keep], tq[keep], sp[keep], stance[keep]
    lim = result["limits"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    cmd = np.asarray(out.torque_commanded, dtype=float).reshape(-1, 2)[keep]
    for i, name in enumerate(("back", "front")):
        a1.plot(
            t, cmd[:, i], lw=1.0, ls="-.", color=("navy", "darkred")[i], label=f"{name} commanded"
        )
        a1.plot(t, tq[:, i], lw=0.9, color=f"C{i}", label=f"{name} hip")
        line = a2.plot(t, sp[:, i], lw=0.9, color=f"C{i}", label=f"{name} hip")[0]
        a2.fill_between(
            t,
            -0.5,
            0.5,
            where=stance[:, i],
            color=line.get_color(),
            alpha=0.5,
            lw=0,
            label=f"{name} stance",
        )
    pairs = (
        (a1, lim["torque_continuous"], lim["torque_peak"], "N m"),
        (a2, lim["speed_continuous"], lim["speed_peak"], "rad/s"),
    )
    for a, cont, peak, unit in pairs:
        limits = (
            (cont, "continuous", {"color": "tab:orange", "ls": "--", "lw": 1}),
            (peak, "peak", {"color": "tab:red", "ls": ":", "lw": 1.2}),
        )
        for sgn in (1, -1):
            for value, name, style in limits:
                label = f"{name} {value:.3g} {unit}" if sgn > 0 else None
                a.axhline(sgn * value, **style, label=label)
        a.grid(alpha=0.3)
        a.legend(fontsize=7, ncol=6, loc="upper center", bbox_to_anchor=(0.5, 1.02))
    a1.set_ylabel("hip torque per physical hip (N m)")
    peak_cmd = max(lim["torque_peak"] * 1.6, 1e-9) if math.isfinite(lim["torque_peak"]) else None
    if peak_cmd is not None and np.abs(cmd).max() > peak_cmd:  # a spike would flatten the rest
        a1.set_ylim(-peak_cmd, peak_cmd)
    a2.set_ylabel("hip speed (rad/s)")
    a2.set_xlabel("time (s)")
    fig.suptitle(
        f"Hip torque (applied; dash-dot: commanded) and speed per physical hip, the last "
        f"strides\n(whole run, commanded: peak {result['hip_torque_peak']:.3g} N m, rms "
        f"{result['hip_torque_rms']:.3g} N m; speed peak {result['hip_speed_peak']:.3g}, "
        f"rms {result['hip_speed_rms']:.3g} rad/s)",
        fontsize=10,
    )
    save_figure(fig, folder / FIGURES[1], plt)

    motor_figure(folder / FIGURES[2], out, result, plt)
    _strip(folder / FIGURES[3], out, machine, plt)
    why = rendered(folder, out, machine)
    if why:
        result["notes"].append(
            f"MuJoCo's renderer: {why}; verify_frames.png draws the frames "
            "from the body poses instead"
        )


def run_status(result: dict) -> str:
    """How the run ended, for a figure's title."""
    return "fell: " + result["reason"] if result["fell"] else "ran all strides"


def save_figure(fig, path: Path, plt, **savefig) -> None:
    """Lay out, write (at the figures' 90 dpi) and close ``fig``."""
    fig.tight_layout()
    fig.savefig(path, dpi=90, **savefig)
    plt.close(fig)


def _last_three_strides(out) -> np.ndarray:
    """Which samples of the run are in its last three strides (all of a shorter run)."""
    times = out.apex_times
    return np.asarray(out.t) >= (times[-4] if len(times) > 3 else 0.0)


def _last_strides(out, strides: float = 1.5) -> list:
    """The run's frames (t, qpos) over its last ``strides`` stride times."""
    frames = out.frames
    if not frames:
        return []
    span = strides * (out.apex_times[-1] - out.apex_times[-2]) if len(out.apex_times) > 1 else 0.5
    return [f for f in frames if f[0] >= frames[-1][0] - span] or frames


def rendered(
    folder: Path, out, machine: MachineModel, strip: str = FIGURES[4], animation: str = ANIMATION
) -> str:
    """The strip (10 frames of the last stride and a half, verify_render.png) and the animation
    (the last three strides, verify_run.gif) by MuJoCo's renderer; "" or why there are none (no
    headless GL)."""
    from .render import evenly, render_frames, save_gif, save_strip

    frames, last = _last_strides(out, 3.0), _last_strides(out)
    movie, why = render_frames(machine.m, frames)  # one renderer, each frame drawn once
    if movie is None:
        return why
    first = len(frames) - len(last)  # the strip's frames end the animation's
    save_strip([movie[first + k] for k in evenly(len(last), 10)], folder / strip)
    save_gif(movie, folder / animation, fps=15.0)  # half speed
    return ""


def motor_figure(path: Path, out, result: dict, plt) -> None:
    """The motor's torque-speed plane (SI, at the motor shaft): the continuous region (the
    continuous torque and speed ratings), the intermittent one (the peak torque under the
    torque-speed line, the intermittent speed), the run's operating points (every sample of the
    last strides, applied; commanded beyond the drive's reach in red) and the RMS and peak
    points of MuJoCo's run and of the design model."""
    mot, lim, model = result["electrical"]["motor"], result["limits"], result.get("model") or {}
    g, n = mot["reduction"], mot["efficiency"]
    to_motor = 1.0 / (g * n)  # hip torque -> motor torque
    tc, tp = lim["torque_continuous"] * to_motor, lim["torque_peak"] * to_motor
    wc, wp = lim["speed_continuous"] * g, lim["speed_peak"] * g
    stall, w0 = mot.get("stall_torque", math.nan) * to_motor, mot.get("no_load_speed", math.nan) * g
    keep = _last_three_strides(out)
    tq = np.abs(np.asarray(out.torque, dtype=float).reshape(-1, 2)[keep]) * to_motor
    cmd = np.abs(np.asarray(out.torque_commanded, dtype=float).reshape(-1, 2)[keep]) * to_motor
    sp = np.abs(np.asarray(out.speed, dtype=float).reshape(-1, 2)[keep]) * g
    fig, ax = plt.subplots(figsize=(11, 5.2))
    w_top = np.nanmax([wp, wc, sp.max() if sp.size else 0.0]) * 1.1
    w = np.linspace(0.0, w_top, 400)
    known = math.isfinite(stall) and math.isfinite(w0)
    line = stall * (1.0 - w / w0) if known else np.full_like(w, np.inf)
    inter = np.where(w <= wp, np.minimum(tp, np.maximum(line, 0.0)), 0.0)
    ax.fill_between(
        w,
        0.0,
        inter,
        color="tab:orange",
        alpha=0.18,
        lw=0,
        label=f"intermittent: peak {tp:.3g} N m under the motor line, <= {wp:.4g} rad/s",
    )
    cont = np.where(w <= wc, np.minimum(tc, inter), 0.0)
    ax.fill_between(
        w,
        0.0,
        cont,
        color="tab:green",
        alpha=0.3,
        lw=0,
        label=f"continuous: {tc:.3g} N m, <= {wc:.4g} rad/s",
    )
    if np.isfinite(line).any():
        ax.plot(w, line, color="0.4", lw=0.8, ls="--", label="motor torque-speed line")
    ax.plot(
        sp.ravel(),
        tq.ravel(),
        ".",
        ms=1.5,
        color="tab:blue",
        alpha=0.5,
        label="MuJoCo, applied (last strides)",
    )
    beyond = cmd > tq + 1e-12
    if beyond.any():
        ax.plot(
            sp[beyond],
            cmd[beyond],
            ".",
            ms=2.5,
            color="tab:red",
            label="MuJoCo, commanded beyond the drive",
        )
    m = result["margins"]
    _rms_and_peaks(
        ax,
        (m["speed_rms"]["value"] * g, m["torque_rms"]["value"] * to_motor),
        (m["speed_peak"]["value"] * g, result["hip_torque_applied_peak"] * to_motor),
        "tab:blue",
        ("MuJoCo RMS point (commanded torque)", "MuJoCo peaks (applied)"),
    )
    if math.isfinite(model.get("hip_torque_rms", math.nan)):
        _rms_and_peaks(
            ax,
            (model.get("hip_speed_rms", math.nan) * g, model["hip_torque_rms"] * to_motor),
            (model["hip_speed"] * g, model["hip_torque_peak"] * to_motor),
            "tab:purple",
            ("model RMS point", "model peaks"),
        )
    top = np.nanmax([tp, tc]) * 1.5
    ax.set_xlim(0.0, w_top)
    ax.set_ylim(0.0, top)
    ax.set_xlabel("motor speed |omega_m| (rad/s)")
    ax.set_ylabel("motor torque |tau_m| (N m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(
        f"The motor's operating points (SI, at the motor shaft): hip torque / (g_p n_g), "
        f"hip speed x g_p (g_p {g:.4g}, n_g {n:.3g})",
        fontsize=10,
    )
    save_figure(fig, path, plt, bbox_inches="tight")


def _rms_and_peaks(ax, rms, peaks, color: str, labels: tuple[str, str]) -> None:
    """One run's RMS point (a star) and peaks (a triangle), each (speed, torque) at the motor."""
    for (speed, torque), marker, ms, label in zip(
        (rms, peaks), ("*", "^"), (13, 9), labels, strict=True
    ):
        ax.plot([speed], [torque], marker, ms=ms, color=color, mec="k", label=label)


def _strip(path: Path, out, machine: Machine, plt, count: int = 10) -> None:
    """Frames of the last simulated stride(s), drawn from the MuJoCo states."""
    chosen = _last_strides(out)
    if not chosen:
        return
    idx = np.linspace(0, len(chosen) - 1, min(count, len(chosen))).astype(int)
    l0 = machine.l0
    fig, ax = plt.subplots(figsize=(11, 2.8))
    xs = []
    for k, j in enumerate(idx):
        tt, q = chosen[j]
        shade = 0.25 + 0.75 * k / max(len(idx) - 1, 1)
        x, z, th = q[0], q[1], q[2]
        hips = [(x + h * math.cos(th), z + h * math.sin(th)) for h in machine.hx]
        ax.plot(
            [hips[0][0], hips[1][0]],
            [hips[0][1], hips[1][1]],
            "-",
            lw=4,
            color=(0.2, 0.35, 0.7, shade),
        )
        for i, (hx, hz) in enumerate(hips):
            gam = q[3 + 2 * i] + th
            lc = machine.l_center + q[4 + 2 * i]
            tx, tz = hx + lc * math.sin(gam), hz - lc * math.cos(gam)
            ax.plot([hx, tx], [hz, tz], "-", lw=1.5, color=(0.1, 0.1, 0.1, shade))
            ax.plot([tx], [tz], "o", ms=3, color=(0.8, 0.3, 0.1, shade))
        xs.append(x)
    ax.axhline(0.0, color="0.4", lw=1)
    ax.set_aspect("equal")
    ax.set_xlim(min(xs) - 1.2 * l0, max(xs) + 1.2 * l0)
    ax.set_ylim(-0.1 * l0, 1.6 * l0)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(
        "The robot in MuJoCo: frames of its last stride(s), light to dark in time "
        "(a swinging toe below the ground: its contact is off, as a folded leg)",
        fontsize=9,
    )
    save_figure(fig, path, plt)
