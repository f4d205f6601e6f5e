"""The stride law calibrated on the MuJoCo robot's own apex-to-apex map.

The template's law (quadbound.control.stride_controller) linearises the template's map; the
MuJoCo robot differs (legs with ~8 % of the body's pitch inertia at p = 0.25 swinging on their
hips, the compliant ground fed back, the leg damping), so its orbit and its Jacobians differ.
Here both are measured on MuJoCo strides (run.run, the swing servo in flight):

* The map. F(x, u; S): one MuJoCo stride from the apex x (y, theta, xdot, thetadot) with the
  inputs u (gamma_back, gamma_front, tau) held, the legs, contacts and servos starting in the
  state S they had at an apex of the run (a snapshot; the torso is overwritten with x). Both
  legs lift off within a stride, so S is nearly the orbit's own after one stride.
* The fixed point. The unknowns the template uses, z = (theta, gamma_back, gamma_front, tau),
  at the design's apex targets (y*, xdot*, thetadot*): Newton on F(x(z), u(z)) - x(z), S and
  the servo's nominal swing (Timing) updated from each stride; first with the template's
  Jacobians (to |r|_inf < NEAR), then with MuJoCo's central differences below (to ``tol``).
  Each stage stops after MAX_ITERATIONS. The law's Jacobians are then measured again at the
  fixed point, with the S and timing of the orbit there: the map depends on S (the legs' state),
  and Jacobians from the S of an earlier iterate are not the orbit's (measured, 10 kg design
  with 1 % legs: d theta'/d theta 1.685 with an earlier S against 0.393 with the orbit's own;
  the LQR on the first fell within 6 strides, on the second it ran 30). Where it ends, on the
  10 kg design (r 25, p 0.25) with heavier legs, measured: from the template's guess the
  fixed point is found up to 2 % legs; at 3 % the template's inputs pitch the body by -0.62
  rad in a stride and the first Newton stride falls. A continuation in leg mass from the
  neighbour's orbit failed at 1.25-1.5 %: S taken from each stride is an iteration on S beside
  Newton's, and it diverged (residual 0.016 -> 0.33). Newton on the whole map (unknowns theta,
  S, u; equations (x', S') = (x, S)) converged there, and the 4-state law's closed loop on the
  whole map (x, S) had radius 0.55, 0.51, 0.70, 0.91 at 0.5, 1, 1.5, 2 % legs (the run at 2 %
  fell after 28 strides); an LQR on (x, S) did worse in the runs than this one (S moved
  without its swing's reference is not how the orbit moves). Not used: with the snapshot's
  other parts held its orbit was not the run's, and the FD Jacobians (entries +-0.2 from the
  map's jumps) made the closed loop's radius vary between calibrations (0.59-0.88 on the
  default design).
* The Jacobians. A = dF/dx, B = dF/du by central differences (14 strides) with steps STEP =
  1e-2 (5e-3 on tau). The map is smooth between events but jumps by up to ~4e-3 (measured on
  theta and thetadot) where a contact event (a foot's touchdown transient, a joint limit)
  moves by one time step; a small step (1e-5 .. 3e-4) sees the smooth slope only, or a jump
  over 2 h, and gives columns off by O(1) (measured: the theta column -4.1 at 1e-5, +1.8 at
  3e-4, -0.15 at 1e-3 and 2e-3), and an LQR on them that does not hold the robot. At 1e-2 the
  map is linear to a few percent (F - F* at 3e-3 and 1e-2 scale within 3 %) and a jump costs
  ~0.2 on an entry. The same jumps set the residual's floor: TOL = 2e-3 is reached in
  ~22-24 strides in all on the default designs (residual 1.4e-3, 1.5e-3).
* The law. quadbound.control.linearisation_from_jacobians + stride_controller: the control
  package's own LQR (weights, saturation) on MuJoCo's A, B, x*, u*.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..errors import check_member
from ..numerics import leg_pair, newton
from .run import FlightServo, OpenLoop, run
from .servo import Timing

if TYPE_CHECKING:
    from ..control import StrideController

STEP = np.array([1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 5e-3])  # x (4), u (3): FD steps
TOL = 2e-3  # |F(x*, u*) - x*|_inf (the map jumps by up to ~4e-3: module docstring)
MAX_ITERATIONS = 6  # per stage
STRIDE_FAILED = "a MuJoCo stride of the Newton iteration failed"
NEAR = 5e-2  # the first stage's tolerance (the template's Jacobians)


@dataclass(frozen=True)
class Calibration:
    """MuJoCo's orbit near the template's and its linearisation; ``law`` the LQR on it."""

    apex: np.ndarray  # x* (4,)
    inputs: np.ndarray  # u* (3,)
    residual: np.ndarray  # F(x*, u*) - x*
    A: np.ndarray
    B: np.ndarray
    timing: Timing
    snapshot: dict
    template_apex: np.ndarray
    template_inputs: np.ndarray
    iterations: int
    strides: int  # MuJoCo strides run
    wall_time: float
    law: StrideController | None = None
    history: list = field(default_factory=list)  # |residual|_inf per Newton iteration
    cached: bool = False  # read from the design folder's cache (no strides run)

    def to_dict(self) -> dict:
        law = self.law
        return {
            "apex": self.apex.tolist(),
            "inputs": self.inputs.tolist(),
            "residual": self.residual.tolist(),
            "residual_norm": float(np.max(np.abs(self.residual))),
            "template_apex": self.template_apex.tolist(),
            "template_inputs": self.template_inputs.tolist(),
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "open_loop_multipliers": [[v.real, v.imag] for v in np.linalg.eigvals(self.A)],
            "closed_loop_multipliers": (
                [[v.real, v.imag] for v in law.closed_loop_multipliers] if law else []
            ),
            "spectral_radius": float(getattr(law, "spectral_radius", math.nan)),
            "gain": np.asarray(law.gain).tolist() if law is not None else [],
            "swing_time": list(self.timing.swing_time),
            "theta_touchdown": list(self.timing.theta_touchdown),
            "iterations": self.iterations,
            "residual_history": self.history,
            "strides": self.strides,
            "wall_time": self.wall_time,
            "cached": self.cached,
        }


def timing_from_events(events, apex_time: float, stride_time: float, pair=(0, 1)) -> Timing | None:
    """The nominal swing from one stride's touchdown and liftoff events (run.Run.events),
    per pair of legs (``pair``: each leg's; a pair's first leg down and its first up)."""
    td: dict[int, tuple[float, float]] = {}  # pair -> its first touchdown's (time, pitch)
    lo: dict[int, float] = {}  # pair -> the time of its first liftoff after that touchdown
    for i, kind, t, th in events:
        leg = pair[i]
        if kind == "touchdown" and leg not in td:
            td[leg] = (t, th)
        elif kind == "liftoff" and leg in td and leg not in lo:
            lo[leg] = t
    if len(td) < 2 or len(lo) < 2:
        return None
    return Timing(
        leg_pair(stride_time - (lo[i] - td[i][0]) for i in range(2)),
        leg_pair(td[i][1] for i in range(2)),
        leg_pair(td[i][0] - apex_time for i in range(2)),
    )


class MujocoMap:
    """F(x, u; S), one MuJoCo stride (module docstring); counts the strides it runs."""

    def __init__(
        self,
        machine,
        limits,
        torque_sign,
        stride_time,
        timing,
        swing=FlightServo.PROFILE,
        run_options=None,
    ):
        self.machine, self.limits, self.sign = machine, limits, tuple(torque_sign)
        self.run_options = run_options or {}
        self.swing = check_member("swing", swing, FlightServo)
        self.stride_time, self.timing = stride_time, timing
        self.snapshot = None
        self.strides = 0

    def warm_up(self, apex, inputs):
        """One stride from the apex with the legs at rest: the snapshot S of the next apex."""
        out = self._run(apex, inputs, None)
        if out.fell or out.snapshot is None:
            raise RuntimeError(f"the MuJoCo warm-up stride failed: {out.reason}")
        self.snapshot = out.snapshot
        return out

    def _run(self, apex, inputs, snapshot):
        self.strides += 1
        law = OpenLoop(np.asarray(inputs, float), np.asarray(apex, float))
        return run(
            self.machine,
            law,
            1,
            self.limits,
            self.sign,
            first_apex=apex,
            resume=snapshot,
            stride_time=self.stride_time,
            timing=self.timing,
            swing=self.swing,
            record_every=50,
            frame_rate=1e-6,
            **self.run_options,
        )

    def __call__(self, apex, inputs):
        """(next apex or NaNs, the Run)."""
        out = self._run(apex, inputs, self.snapshot)
        if out.fell or out.strides < 1:
            return np.full(4, np.nan), out
        return np.asarray(out.apexes[1], float), out

    def jacobians(self, apex, inputs, step=STEP, central=True):
        """(A, B) by finite differences at (apex, inputs)."""
        z = np.r_[apex, inputs]
        base = None if central else self(apex, inputs)[0]
        cols = []
        for k in range(7):
            e = np.zeros(7)
            e[k] = step[k]
            up = self(*np.split(z + e, [4]))[0]
            down = self(*np.split(z - e, [4]))[0] if central else base
            cols.append((up - down) / ((2.0 if central else 1.0) * step[k]))
        jac = np.array(cols).T
        if not np.all(np.isfinite(jac)):
            raise RuntimeError("a perturbed MuJoCo stride failed (the steps are too large)")
        return jac[:, :4], jac[:, 4:]


def calibrate(
    machine,
    template_law,
    limits,
    torque_sign,
    stride_time: float,
    timing: Timing,
    *,
    torque_limit: float,
    tol: float = TOL,
    max_iterations: int = MAX_ITERATIONS,
    step=STEP,
    swing: FlightServo | str = FlightServo.PROFILE,
    snapshot: dict | None = None,
    run_options: dict | None = None,
    keep_best: bool = False,
) -> Calibration:
    """MuJoCo's fixed point near the template law's, its Jacobians and the LQR on them.
    ``snapshot``: the legs', contacts' and servos' state to start from (else one warm-up
    stride from rest); ``run_options``: more of run.run's arguments (the 3-D robot's lateral
    laws); ``keep_best``: each Newton stage ends at its iterate of least residual, not its
    last."""
    t0 = time.perf_counter()
    x0 = np.asarray(template_law.nominal_apex, float)
    u0 = np.asarray(template_law.nominal_inputs, float)
    fmap = MujocoMap(machine, limits, torque_sign, stride_time, timing, swing, run_options)
    if snapshot is None:
        fmap.warm_up(x0, u0)
    else:
        fmap.snapshot = snapshot

    def point(z):
        return np.array([x0[0], z[0], x0[2], x0[3]]), np.asarray(z[1:], float)

    def evaluate(z):
        x, u = point(z)
        nxt, out = fmap(x, u)
        if np.all(np.isfinite(nxt)):
            fmap.snapshot = out.snapshot
            period = out.apex_times[1] - out.apex_times[0]
            new = timing_from_events(out.events, out.apex_times[0], period, machine.pair)
            if new is not None:
                fmap.timing = new
        return nxt - x

    def chord(z, r, J, tol, limit):
        """Newton (numerics.newton) with the one matrix J, every step taken, from z at r; with
        ``keep_best`` it ends at its iterate of least residual (the map's jumps can carry the
        last iterate off the best one)."""
        best = [z, r, fmap.snapshot, fmap.timing]

        def with_matrix(v):
            r = evaluate(v)
            if not np.all(np.isfinite(r)):
                return STRIDE_FAILED
            if np.max(np.abs(r)) < np.max(np.abs(best[1])):
                best[:] = [v, r, fmap.snapshot, fmap.timing]
            return r, J

        found = newton(
            with_matrix, z, tol=tol, max_iterations=limit, line_search=False, start=(r, J)
        )
        if found.reason not in ("", "too many iterations"):  # at the limit, the next stage goes on
            raise RuntimeError(found.reason)
        history.extend(found.history)
        if (
            keep_best
            and found.residual is not None
            and (np.max(np.abs(best[1])) < np.max(np.abs(found.residual)))
        ):
            z, r, fmap.snapshot, fmap.timing = best
            return z, r, len(found.history) - 1
        return found.x, found.residual, len(found.history) - 1

    def newton_matrix(A, B):
        return np.column_stack([A[:, 1] - np.eye(4)[:, 1], B])

    history: list[float] = []
    z = np.r_[x0[1], u0]
    r = evaluate(z)
    if not np.all(np.isfinite(r)):
        raise RuntimeError(STRIDE_FAILED)
    # near: the template's own Jacobians (free; measured, 24 strides in all against 32 with
    # forward differences on MuJoCo at the template's orbit, and a smaller final residual)
    lin = getattr(template_law, "linearisation", None)
    if lin is not None:
        A, B = np.asarray(lin.A, float), np.asarray(lin.B, float)
    else:
        A, B = fmap.jacobians(x0, u0, step, central=False)
    z, r, k1 = chord(z, r, newton_matrix(A, B), NEAR, max_iterations)
    # there: central differences (the law's), and Newton on them to the tolerance
    x, u = point(z)
    A, B = fmap.jacobians(x, u, step, central=True)
    z, r, k2 = chord(z, r, newton_matrix(A, B), tol, max_iterations)
    iterations = k1 + k2
    x, u = point(z)
    if k2 > 0:  # the law's Jacobians at the fixed point, with the orbit's own legs (S, timing)
        A, B = fmap.jacobians(x, u, step, central=True)
    law = _law_on_mujoco(template_law, (A, B), (x, u, r), float(step[0]), torque_limit)
    return Calibration(
        apex=x,
        inputs=u,
        residual=r,
        A=A,
        B=B,
        timing=fmap.timing,
        snapshot=fmap.snapshot,
        template_apex=x0,
        template_inputs=u0,
        iterations=iterations,
        strides=fmap.strides,
        wall_time=time.perf_counter() - t0,
        law=law,
        history=history,
    )


def _law_on_mujoco(template_law, jacobians, point, step: float, torque_limit: float):
    """The stride law (its LQR) on MuJoCo's Jacobians (A, B) at its fixed point (x, u, residual)."""
    from quadbound.control import linearisation_from_jacobians, stride_controller

    (A, B), (x, u, r) = jacobians, point
    lin = linearisation_from_jacobians(
        template_law.linearisation, A, B, x, u, residual=r, step=step, source="MuJoCo stride map"
    )
    return stride_controller(None, linearisation=lin, torque_limit=torque_limit)


# -- cache -------------------------------------------------------------------------------------
CACHE = "verify_calibration.json"
CACHE_VERSION = 3  # bump when the map (run.run) or the calibration changes


def cache_key(*parts) -> str:
    """A hash of what the calibration depends on (the model file's text, the sheet, settings)."""
    import hashlib
    import json

    h = hashlib.sha256()
    settings = (CACHE_VERSION, TOL, NEAR, MAX_ITERATIONS, STEP.tolist())
    for part in (settings, *parts):
        h.update(part if isinstance(part, bytes) else json.dumps(part, default=str).encode())
    return h.hexdigest()


def save(cal: Calibration, path, key: str) -> None:
    """Write the calibration ``cal`` to ``path`` as JSON under ``key`` (its cache entry)."""
    import json
    from pathlib import Path

    snap = dict(cal.snapshot)
    snap["state"] = np.asarray(snap["state"]).tolist()
    snap["pair_margin"] = np.asarray(snap["pair_margin"]).tolist()
    data = {
        "key": key,
        **cal.to_dict(),
        "apex_to_touchdown": list(cal.timing.apex_to_touchdown),
        "snapshot": snap,
    }
    Path(path).write_text(json.dumps(data))


def load(path, key: str, template_law, *, torque_limit: float) -> Calibration | None:
    """The calibration stored at ``path`` when its key matches, its law rebuilt; else None."""
    import json
    from pathlib import Path

    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("key") != key:
        return None
    try:
        snap = dict(data["snapshot"])
        snap["state"] = np.asarray(snap["state"], float)
        snap["pair_margin"] = np.asarray(snap["pair_margin"], float)
        x, u = np.asarray(data["apex"], float), np.asarray(data["inputs"], float)
        A, B = np.asarray(data["A"], float), np.asarray(data["B"], float)
        r = np.asarray(data["residual"], float)
        timing = Timing(
            tuple(data["swing_time"]),
            tuple(data["theta_touchdown"]),
            tuple(data["apex_to_touchdown"]),
        )
    except (KeyError, TypeError, ValueError):
        return None
    return Calibration(
        apex=x,
        inputs=u,
        residual=r,
        A=A,
        B=B,
        timing=timing,
        snapshot=snap,
        template_apex=np.asarray(data["template_apex"], float),
        template_inputs=np.asarray(data["template_inputs"], float),
        iterations=int(data["iterations"]),
        strides=0,
        wall_time=0.0,
        law=_law_on_mujoco(template_law, (A, B), (x, u, r), float(STEP[0]), torque_limit),
        history=list(data["residual_history"]),
        cached=True,
    )
