"""Nonlinear closed-loop runs from perturbed apex states: which starts recover, and how fast.

Every start advances one stride per batched kernel call (closed and open loop in the same call).
Perturbations of the nominal apex x* (each on its own, at ``levels`` amplitudes of each sign, and
all four together at full amplitude, 2^4 sign combinations):

* speed: xdot* (1 + a), a up to 10 %;
* pitch: theta* + a, a up to 5 deg;
* pitch rate: thetadot* + a max(|thetadot*|, 1), a up to 20 % (of 1 when thetadot* = 0);
* ground step: the first stride's ground is a (l0) higher, a up to 2 % l0, and stays there.
  The law sets that stride's inputs from the apex measured before the step; from then on the
  apex height is measured from the new ground.

Recovered: the apex error ||x_k - x*||_2 (dimensionless: l0, rad, Froude, rad/sqrt(l0/g))
drops to ``tolerance`` (1e-3) at some stride k <= ``strides`` (10). A start whose law clipped
an input at any stride counts as saturated; a stride that fails (a fall, no apex) ends a run.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_positive
from ._law import StrideController, stride_ok

KINDS = ("speed", "pitch", "pitch_rate", "ground_step", "combined")
AMPLITUDES = {"speed": 0.10, "pitch": math.radians(5.0), "pitch_rate": 0.20, "ground_step": 0.02}
UNITS = {
    "speed": "fraction of xdot*",
    "pitch": "rad",
    "pitch_rate": "fraction of max(|thetadot*|, 1)",
    "ground_step": "l0",
    "combined": "signs of the four at full amplitude",
}
TOLERANCE = 1e-3
STRIDES = 10
LEVELS = 4
DIVERGED = 1.0  # apex error norm beyond which a run is stopped as diverged


@dataclass(frozen=True, eq=False)
class RecoveryBasin:
    """Closed-loop (and open-loop, u = u*) runs from perturbed apex states.

    Per start (axis ``start``): ``kind``, ``amplitude`` (in UNITS[kind]; the combined starts have
    their four amplitudes in ``offsets``), ``error`` (start, stride 0..strides) the apex error
    norm closed loop and ``open_error`` open loop (NaN after a failed stride), ``recovered`` /
    ``open_recovered``, ``recovery_stride`` (first stride with error <= tolerance, -1 never),
    ``saturated_strides`` (strides with an input clipped), ``failed`` (a closed-loop stride
    failed), ``diverged`` (the closed-loop error passed DIVERGED and the run was stopped).
    """

    kind: np.ndarray
    amplitude: np.ndarray
    offsets: np.ndarray
    start: np.ndarray
    ground_step: np.ndarray
    error: np.ndarray
    open_error: np.ndarray
    recovered: np.ndarray
    open_recovered: np.ndarray
    recovery_stride: np.ndarray
    saturated_strides: np.ndarray
    failed: np.ndarray
    diverged: np.ndarray
    tolerance: float
    strides: int
    amplitudes: dict
    spectral_radius: float
    seconds: float = math.nan

    @property
    def fraction(self) -> float:
        """Fraction of all starts that recover closed loop."""
        return float(np.mean(self.recovered))

    def fractions(self) -> dict[str, float]:
        """Recovered fraction per kind of perturbation (closed loop)."""
        return {kind: float(np.mean(self.recovered[self.kind == kind])) for kind in KINDS}

    def table(self) -> list[dict]:
        """One row per kind: starts, recovered fraction closed and open loop, saturated and
        failed and diverged fractions, the slowest recovery (strides)."""
        rows = []
        for kind in KINDS:
            sel = self.kind == kind
            rec = self.recovery_stride[sel & self.recovered]
            rows.append(
                {
                    "perturbation": kind,
                    "range": _range(kind, self.amplitudes),
                    "starts": int(sel.sum()),
                    "recovered": float(np.mean(self.recovered[sel])),
                    "open_loop_recovered": float(np.mean(self.open_recovered[sel])),
                    "saturated": float(np.mean(self.saturated_strides[sel] > 0)),
                    "failed": float(np.mean(self.failed[sel])),
                    "diverged": float(np.mean(self.diverged[sel])),
                    "slowest_recovery": int(rec.max()) if len(rec) else -1,
                }
            )
        return rows

    def to_dict(self) -> dict:
        return {
            "tolerance": self.tolerance,
            "strides": self.strides,
            "error_norm": "2-norm of (y, theta, xdot, thetadot) - nominal, dimensionless",
            "amplitudes": dict(self.amplitudes),
            "units": dict(UNITS),
            "fraction": self.fraction,
            "fractions": self.fractions(),
            "table": self.table(),
            "spectral_radius": self.spectral_radius,
            "starts": len(self.kind),
            "seconds": self.seconds,
        }

    def to_xarray(self):
        import xarray as xr

        return xr.Dataset(
            {
                "kind": (("start",), self.kind.astype(str)),
                "amplitude": (("start",), self.amplitude),
                "offsets": (("start", "perturbation"), self.offsets),
                "start_apex": (("start", "state"), self.start),
                "ground_step": (("start",), self.ground_step),
                "error": (("start", "stride"), self.error),
                "open_loop_error": (("start", "stride"), self.open_error),
                "recovered": (("start",), self.recovered),
                "open_loop_recovered": (("start",), self.open_recovered),
                "recovery_stride": (("start",), self.recovery_stride),
                "saturated_strides": (("start",), self.saturated_strides),
                "failed": (("start",), self.failed),
                "diverged": (("start",), self.diverged),
            },
            coords={
                "start": np.arange(len(self.kind)),
                "stride": np.arange(self.strides + 1),
                "perturbation": list(AMPLITUDES),
                "state": ["y", "theta", "xdot", "thetadot"],
            },
            attrs={
                "tolerance": self.tolerance,
                "strides": self.strides,
                "spectral_radius": self.spectral_radius,
                "error_norm": "2-norm of the apex error, dimensionless",
            },
        )


def _range(kind: str, amplitudes: dict) -> str:
    if kind == "combined":
        return "all four, full"
    a = amplitudes[kind]
    if kind == "pitch":
        return f"+-{math.degrees(a):.3g} deg"
    if kind == "ground_step":
        return f"+-{a:.3g} l0"
    return f"+-{100 * a:.3g} %"


def perturbed_starts(controller: StrideController, amplitudes: dict, levels: int):
    """(kind, amplitude, offsets (n, 4), start apex (n, 4), first-stride ground step (n,))."""
    x = controller.nominal_apex
    names = list(AMPLITUDES)
    offsets, kinds, amps = [], [], []
    steps = np.arange(1, levels + 1) / levels
    for q, name in enumerate(names):
        for a in np.r_[-steps[::-1], steps] * amplitudes[name]:
            row = np.zeros(4)
            row[q] = a
            offsets.append(row)
            kinds.append(name)
            amps.append(a)
    for signs in itertools.product((-1.0, 1.0), repeat=4):
        offsets.append(np.array(signs) * np.array([amplitudes[n] for n in names]))
        kinds.append("combined")
        amps.append(math.nan)
    off = np.array(offsets)
    start = np.tile(x, (len(off), 1))
    start[:, 2] *= 1.0 + off[:, 0]
    start[:, 1] += off[:, 1]
    start[:, 3] += off[:, 2] * max(abs(x[3]), 1.0)
    return np.array(kinds), np.array(amps), off, start, off[:, 3].copy()


def _first_below(err, tol):
    below = err[:, 1:] <= tol
    first = np.where(below.any(axis=1), np.argmax(below, axis=1) + 1, -1)
    return first >= 0, first


def recovery_basin(
    controller: StrideController,
    *,
    strides: int = STRIDES,
    tolerance: float = TOLERANCE,
    levels: int = LEVELS,
    amplitudes: dict | None = None,
) -> RecoveryBasin:
    """Closed- and open-loop nonlinear runs of the template from perturbed apex states.

    Parameters
    ----------
    controller : StrideController
    strides : int
        Strides per run (10).
    tolerance : float
        Apex error norm that counts as recovered (1e-3).
    levels : int
        Amplitudes per sign of each single perturbation (evenly up to the full amplitude).
    amplitudes : dict, optional
        Full amplitudes, keys speed, pitch (rad), pitch_rate, ground_step (l0); default
        AMPLITUDES (10 %, 5 deg, 20 %, 2 % l0).

    Returns
    -------
    RecoveryBasin
    """
    import time

    if not isinstance(controller, StrideController):
        raise ParameterError("controller is invalid: it must be a StrideController")
    if int(strides) != strides or strides < 1:
        raise ParameterError(f"strides = {strides!r} is invalid: it must be an integer >= 1")
    if int(levels) != levels or levels < 1:
        raise ParameterError(f"levels = {levels!r} is invalid: it must be an integer >= 1")
    check_positive("tolerance", tolerance)
    amps = dict(AMPLITUDES)
    for name, value in (amplitudes or {}).items():
        if name not in AMPLITUDES:
            raise ParameterError(f"amplitudes: {name!r} is not one of {tuple(AMPLITUDES)}")
        amps[name] = check_positive(f"amplitudes[{name!r}]", value, allow_zero=True)
    t0 = time.perf_counter()
    kinds, amp, off, start, ground = perturbed_starts(controller, amps, int(levels))
    n = len(start)
    x_star = controller.nominal_apex
    u_star = controller.nominal_inputs
    err = np.full((2, n, strides + 1), np.nan)
    state = np.stack([start, start])  # closed, open
    alive = np.ones((2, n), bool)
    failed = np.zeros(n, bool)
    diverged = np.zeros(n, bool)
    saturated = np.zeros(n, np.int64)
    err[:, :, 0] = np.linalg.norm(start - x_star, axis=1)
    for s in range(strides):
        idx = [np.flatnonzero(alive[0]), np.flatnonzero(alive[1])]
        if not (len(idx[0]) or len(idx[1])):
            break
        apex = np.vstack([state[0, idx[0]], state[1, idx[1]]])
        closed_u = controller.inputs(state[0, idx[0]])
        sat = controller.saturated(state[0, idx[0]]).any(axis=1)
        u = np.vstack([closed_u, np.broadcast_to(u_star, (len(idx[1]), 3))])
        g = ground[np.r_[idx[0], idx[1]]] if s == 0 else np.zeros(len(apex))
        out, status, _ = controller.advance(apex, g, inputs=u)
        ok = stride_ok(status)
        saturated[idx[0]] += sat
        for loop, (lo, hi) in enumerate(((0, len(idx[0])), (len(idx[0]), len(apex)))):
            rows = idx[loop]
            state[loop, rows] = out[lo:hi]
            good = ok[lo:hi]
            alive[loop, rows[~good]] = False
            if loop == 0:
                failed[rows[~good]] = True
            err[loop, rows[good], s + 1] = np.linalg.norm(out[lo:hi][good] - x_star, axis=1)
            # diverged runs (far outside the linear region) stop: no need to integrate a fall
            gone = rows[good][err[loop, rows[good], s + 1] > DIVERGED]
            alive[loop, gone] = False
            if loop == 0:
                diverged[gone] = True
    recovered, first = _first_below(np.nan_to_num(err[0], nan=np.inf), tolerance)
    open_recovered, _ = _first_below(np.nan_to_num(err[1], nan=np.inf), tolerance)
    return RecoveryBasin(
        kind=kinds,
        amplitude=amp,
        offsets=off,
        start=start,
        ground_step=ground,
        error=err[0],
        open_error=err[1],
        recovered=recovered,
        open_recovered=open_recovered,
        recovery_stride=first,
        saturated_strides=saturated,
        failed=failed,
        diverged=diverged,
        tolerance=float(tolerance),
        strides=int(strides),
        amplitudes=amps,
        spectral_radius=controller.spectral_radius,
        seconds=time.perf_counter() - t0,
    )


COLOURS = {
    "speed": "tab:blue",
    "pitch": "tab:orange",
    "pitch_rate": "tab:green",
    "ground_step": "tab:red",
    "combined": "tab:purple",
}


def _positive(err):
    """The error where > 0 (an unperturbed start, the ground-step runs, is not drawn)."""
    return np.where(err > 0, err, np.nan)


def plot_basin(basin: RecoveryBasin, title: str = ""):
    """Apex error norm against stride (closed loop solid, open loop dotted) and the recovered
    fractions per perturbation. Returns a matplotlib Figure."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [3, 2]})
    strides = np.arange(basin.strides + 1)
    floor = 1e-9
    for kind in KINDS:
        sel = np.flatnonzero(basin.kind == kind)
        for q, i in enumerate(sel):
            label = kind.replace("_", " ") if q == 0 else None
            ax.semilogy(
                strides, _positive(basin.error[i]), color=COLOURS[kind], lw=1.0, label=label
            )
            ax.semilogy(
                strides,
                _positive(basin.open_error[i]),
                color=COLOURS[kind],
                lw=0.6,
                ls=":",
                alpha=0.6,
            )
    ax.axhline(basin.tolerance, color="k", lw=0.8, ls="--", label=f"tolerance {basin.tolerance:g}")
    ax.set_ylim(floor, 2.0)
    ax.set_xlabel("stride")
    ax.set_ylabel("apex error ||x - x*|| (dimensionless)")
    ax.set_title("closed loop (solid), open loop u = u* (dotted)", fontsize=10)
    ax.legend(fontsize=8, loc="lower left")
    rows = basin.table()
    pos = np.arange(len(rows))
    bx.bar(pos - 0.2, [r["recovered"] for r in rows], 0.4, label="closed loop", color="tab:blue")
    bx.bar(
        pos + 0.2,
        [r["open_loop_recovered"] for r in rows],
        0.4,
        label="open loop",
        color="tab:gray",
    )
    bx.plot(pos - 0.2, [r["saturated"] for r in rows], "kv", ms=5, label="saturated (closed)")
    bx.set_xticks(pos, [r["perturbation"].replace("_", "\n") for r in rows], fontsize=8)
    bx.set_ylim(0, 1.3)
    bx.set_yticks(np.linspace(0, 1, 6))
    bx.set_ylabel(f"fraction recovered to {basin.tolerance:g} in {basin.strides} strides")
    bx.legend(fontsize=8, loc="upper center", ncol=3, handletextpad=0.3, columnspacing=0.8)
    fig.suptitle(
        title or f"recovery basin, closed-loop spectral radius {basin.spectral_radius:.3g}",
        fontsize=11,
    )
    fig.tight_layout()
    return fig
