"""Stride-level feedback: u = sat(u* - K (x - x*)), updated at every apex.

The gain is the discrete LQR of the linearised map (scipy.linalg.solve_discrete_are) with
diagonal weights on the four apex coordinates (y, theta, xdot, thetadot) and the three inputs
(gamma_back, gamma_front, tau). All four apex coordinates are kept: the passive map's energy
multiplier 1 (and the apex height direction) is reached only through tau, which enters B, so the
pair (A, B) is stabilisable whenever every multiplier |lambda| >= 1 passes the PBH test
rank [A - lambda I, B] = 4; this is checked numerically before the Riccati equation is solved.
Default weights Q = diag(100, 10, 100, 10), R = I: with equal weights the closed loop keeps a
slow multiplier (0.77 at the design gait; three inputs for four states); weighting the apex
height and speed, i.e. the energy, ten times the pitch and pitch rate brings it to 0.34.

Saturation: the touchdown angles are clipped to ``angle_limits`` (rad), the leg-pair torque
magnitude to [-torque_limit, torque_limit] (a negative magnitude reverses the nominal torques,
i.e. brakes). From a design sheet, the limit is 2 hip_torque_limit / (m g l0): the sheet's limit
is per physical hip, the model's torque that of a leg pair.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
import scipy.linalg

from ..errors import ParameterError, _as_float
from ..gait import _kernel as k
from ..gait.fixedpoint import STABLE_BELOW
from ..gait.status import WithStatus
from ..status import TextStatus, of_stage
from ._linear import APEX_NAMES, INPUT_NAMES, StrideLinearisation, linearise, stride_rows

STATE_WEIGHTS = (100.0, 10.0, 100.0, 10.0)  # y (l0), theta (rad), xdot (Froude), thetadot
INPUT_WEIGHTS = (1.0, 1.0, 1.0)  # gamma_back, gamma_front (rad), tau (m g l0)
ANGLE_LIMITS = (0.0, math.radians(45.0))  # rad, both touchdown angles
UNCONTROLLABLE_BELOW = 1e-6  # PBH smallest singular value / ||[A B]||: FD noise ~1e-6


# a stride law's status (StrideController.status: "ok", "not stabilisable", "not stabilised"),
# from the one status table (quadbound/status.py); StrideController.message gives the reason
@of_stage("control", ok_message="closed-loop spectral radius < 1")
class ControlStatus(TextStatus):
    """The control stage's status codes (quadbound/status.py); ``.message`` says each."""

    OK = "ok"
    NOT_STABILISABLE = "not stabilisable"
    NOT_STABILISED = "not stabilised"
    NO_GAIT = "no gait"
    LAW_FAILED = "law failed"


@dataclass(frozen=True, eq=False)
class StrideController(WithStatus):
    """Discrete stride-to-stride feedback of a gait, and its closed loop on the template.

    ``gain`` K (3, 4); ``nominal_apex`` x* (4,); ``nominal_inputs`` u* (3,): gamma_back,
    gamma_front (rad), leg-pair hip torque magnitude (m g l0), applied with ``torque_sign``;
    ``closed_loop_multipliers``: eigenvalues of A - B K; ``spectral_radius`` their largest
    magnitude; ``status`` (ControlStatus) "ok", "not stabilisable" or "not stabilised",
    ``message`` why.
    """

    linearisation: StrideLinearisation
    gain: np.ndarray
    law: LQR | Deadbeat
    torque_limit: float
    angle_limits: tuple[float, float]
    closed_loop_multipliers: tuple[complex, ...]
    spectral_radius: float
    status: ControlStatus  # given as a member or its text
    message: str
    controllability: tuple[float, ...] = ()
    riccati: np.ndarray | None = field(default=None, repr=False)
    STATUS = ControlStatus

    @property
    def method(self) -> str:
        return self.law.name

    @property
    def state_weights(self) -> tuple[float, ...]:
        """The LQR's Q diagonal (y, theta, xdot, thetadot); none for a deadbeat law."""
        return self.law.state_weights if isinstance(self.law, LQR) else ()

    @property
    def input_weights(self) -> tuple[float, ...]:
        """The LQR's R diagonal (gamma_back, gamma_front, tau); none for a deadbeat law."""
        return self.law.input_weights if isinstance(self.law, LQR) else ()

    @property
    def stable(self) -> bool:
        return self.ok and self.spectral_radius < STABLE_BELOW

    @property
    def nominal_apex(self) -> np.ndarray:
        return self.linearisation.nominal_apex.copy()

    @property
    def nominal_inputs(self) -> np.ndarray:
        return self.linearisation.nominal_inputs.copy()

    @property
    def torque_sign(self) -> tuple[float, float]:
        return self.linearisation.torque_sign

    @property
    def open_loop_radius(self) -> float:
        return self.linearisation.open_loop_radius

    def _lower_upper(self):
        lo, hi = self.angle_limits
        lim = self.torque_limit
        return np.array([lo, lo, -lim]), np.array([hi, hi, lim])

    def unsaturated_inputs(self, apex) -> np.ndarray:
        """u* - K (x - x*) for apex (4,) or (m, 4), before the limits."""
        x = np.asarray(apex, float)
        return self.linearisation.nominal_inputs + (x - self.linearisation.nominal_apex) @ (
            -self.gain.T
        )

    def _solve(self, apex):
        """(inputs, which were clipped) for apex rows. Where the torque is clipped (LQR), the
        angles are re-optimised for the clipped torque: they minimise the one-stride LQR cost
        da' R_a da + x+' P x+ with x+ = A dx + B_a da + b_tau dtau (P the Riccati solution), which
        is the LQR's own angle part whenever the torque is not clipped."""
        x = np.atleast_2d(np.asarray(apex, float))
        lin = self.linearisation
        raw = self.unsaturated_inputs(x)
        lower, upper = self._lower_upper()
        u = np.clip(raw, lower, upper)
        sat = (raw < lower) | (raw > upper)
        rows = np.flatnonzero(sat[:, 2])
        if self.riccati is not None and len(rows):
            P, A, B = self.riccati, lin.A, lin.B
            Ba, bt = B[:, :2], B[:, 2]
            H = np.diag(self.input_weights[:2]) + Ba.T @ P @ Ba
            dx = x[rows] - lin.nominal_apex
            dtau = u[rows, 2] - lin.nominal_inputs[2]
            rhs = Ba.T @ P @ (A @ dx.T + np.outer(bt, dtau))
            angles = lin.nominal_inputs[:2] - np.linalg.solve(H, rhs).T
            u[rows, :2] = np.clip(angles, lower[:2], upper[:2])
            sat[rows, :2] = (angles < lower[:2]) | (angles > upper[:2])
        return u, sat

    def inputs(self, apex) -> np.ndarray:
        """Saturated stride inputs for the apex state(s) (y, theta, xdot, thetadot).

        Returns (gamma_back rad, gamma_front rad, leg-pair hip torque magnitude in m g l0), shape
        (3,) for one apex, (m, 3) for (m, 4); the torques applied are torque_sign * tau. Inside
        the limits this is u* - K (x - x*); the torque is clipped to |tau| <= torque_limit (and
        then, for the LQR, the angles re-optimised for it), the angles to angle_limits.
        """
        u, _ = self._solve(apex)
        return u[0] if np.ndim(apex) == 1 else u

    def saturated(self, apex) -> np.ndarray:
        """Which inputs the limits clip, (3,) or (m, 3) booleans."""
        _, sat = self._solve(apex)
        return sat[0] if np.ndim(apex) == 1 else sat

    def advance(self, apex, ground_step=0.0, *, inputs=None):
        """One batched stride from apex rows (m, 4); the ground of this stride is raised by
        ``ground_step`` (m,) (l0). The inputs are the law's (from the apex as measured before
        the step) unless ``inputs`` (m, 3) is given. Returns (next apex measured from the new
        ground (m, 4), NaN where it failed; status (m,); saturated (m, 3))."""
        apex = np.atleast_2d(np.asarray(apex, float))
        m = len(apex)
        if inputs is None:
            u, sat = self._solve(apex)
        else:
            u, sat = np.broadcast_to(inputs, (m, 3)), np.zeros((m, 3), bool)
        start = apex.copy()
        start[:, 0] -= np.broadcast_to(np.asarray(ground_step, float), (m,))
        lin = self.linearisation
        out, status = stride_rows(lin.operating_point, start, u, rtol=lin.rtol, atol=lin.atol)
        return out, status, sat

    def step(self, apex, ground_step: float = 0.0) -> np.ndarray:
        """Run one closed-loop template stride from ``apex`` (4,) or (m, 4).

        The law sets the inputs from the apex; the stride's ground is ``ground_step`` (l0) above
        the previous one, so the stride starts ``ground_step`` lower relative to it. Returns the
        next apex (same shape), measured from the new ground; NaN where the stride failed.
        """
        one = np.ndim(apex) == 1
        out, _, _ = self.advance(apex, ground_step)
        return out[0] if one else out

    def to_dict(self) -> dict:
        return {
            "status": str(self.status),
            "message": self.message,
            "stable": self.stable,
            "gain": self.gain.tolist(),
            "state_names": list(APEX_NAMES),
            "input_names": list(INPUT_NAMES),
            "nominal_apex": self.nominal_apex.tolist(),
            "nominal_inputs": self.nominal_inputs.tolist(),
            "torque_sign": list(self.torque_sign),
            "state_weights": list(self.state_weights),
            "input_weights": list(self.input_weights),
            "torque_limit": self.torque_limit,
            "angle_limits": list(self.angle_limits),
            "closed_loop_multipliers": [[v.real, v.imag] for v in self.closed_loop_multipliers],
            "spectral_radius": self.spectral_radius,
            "open_loop_radius": self.open_loop_radius,
            "controllability": list(self.controllability),
            "method": self.method,
            "linearisation": self.linearisation.to_dict(),
        }

    def to_xarray(self):
        ds = self.linearisation.to_xarray()
        eig = np.asarray(self.closed_loop_multipliers)
        ds["gain"] = (("input", "state"), self.gain)
        ds["closed_loop_real"] = (("mode",), eig.real)
        ds["closed_loop_imag"] = (("mode",), eig.imag)
        ds.attrs.update(
            status=str(self.status),
            message=self.message,
            spectral_radius=self.spectral_radius,
            torque_limit=self.torque_limit,
            angle_limits=list(self.angle_limits),
            state_weights=list(self.state_weights),
            input_weights=list(self.input_weights),
        )
        return ds


def _weights(name: str, values, n: int) -> tuple[float, ...]:
    try:
        w = tuple(_as_float(name, v) for v in values)
    except TypeError:
        raise ParameterError(f"{name} = {values!r} is invalid: it must be {n} numbers") from None
    if len(w) != n or not all(math.isfinite(v) and v > 0 for v in w):
        raise ParameterError(f"{name} = {values!r} is invalid: it must be {n} finite numbers > 0")
    return w


def _limits(torque_limit, angle_limits, nominal):
    lim = _as_float("torque_limit", torque_limit)
    if not lim > 0:
        raise ParameterError(f"torque_limit = {torque_limit!r} is invalid: it must be > 0")
    try:
        lo, hi = (_as_float("angle_limits", a) for a in angle_limits)
    except (TypeError, ValueError):
        raise ParameterError(
            f"angle_limits = {angle_limits!r} is invalid: it must be (low, high) in rad"
        ) from None
    if not (-math.pi / 2 < lo < hi < math.pi / 2):
        raise ParameterError(
            f"angle_limits = {angle_limits!r} is invalid: it must satisfy -pi/2 < low < high < pi/2"
        )
    gb, gf, tau = nominal
    if not (lo <= gb <= hi and lo <= gf <= hi):
        raise ParameterError(
            f"angle_limits = ({math.degrees(lo):.3g}, {math.degrees(hi):.3g}) deg exclude the "
            f"nominal touchdown angles ({math.degrees(gb):.3g}, {math.degrees(gf):.3g}) deg"
        )
    if abs(tau) > lim:
        raise ParameterError(
            f"torque_limit = {lim:.4g} is below the nominal leg-pair torque {abs(tau):.4g} "
            "(m g l0): the drive cannot hold the gait"
        )
    return lim, (lo, hi)


def controllability(A, B) -> tuple[tuple[complex, float], ...]:
    """PBH margins of the multipliers |lambda| >= 1: (lambda, smallest singular value of
    [A - lambda I, B] over ||[A B]||). A margin ~0 means that mode cannot be steered."""
    scale = max(np.linalg.norm(np.hstack([A, B]), 2), 1.0)
    out = []
    for lam in np.linalg.eigvals(A):
        if abs(lam) < STABLE_BELOW:
            continue
        m = np.hstack([A - lam * np.eye(len(A)), B])
        out.append((complex(lam), float(np.linalg.svd(m, compute_uv=False)[-1] / scale)))
    return tuple(out)


def lqr_solution(A, B, Q, R) -> tuple[np.ndarray, np.ndarray]:
    """(K, P): K = (R + B' P B)^-1 B' P A, P the solution of the discrete algebraic Riccati eq."""
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    return np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A), P


def deadbeat_gain(A, B) -> np.ndarray:
    """A two-stride deadbeat gain: (A - B K)^2 = 0.

    With n the unit normal of range(B) (three inputs, four states), K = B^+ A + k n'A gives
    A - B K = (n - B k) n'A, a rank-one matrix v w' that is nilpotent when w'v = 0, i.e.
    n'A B k = n'A n; k is its least-norm solution. Exists when n'A B != 0 (else ValueError).
    """
    u, sv, _ = np.linalg.svd(B)
    if sv[-1] < UNCONTROLLABLE_BELOW * max(sv[0], 1.0):
        raise ValueError("B has rank < 3")
    n = u[:, -1]
    row = n @ A @ B
    if np.linalg.norm(row) < UNCONTROLLABLE_BELOW * max(np.linalg.norm(A) * sv[0], 1.0):
        raise ValueError("n'A B = 0: the direction outside range(B) is not reached in two strides")
    k = row * (n @ A @ n) / (row @ row)
    return np.linalg.pinv(B) @ A + np.outer(k, n @ A)


@dataclass(frozen=True)
class LQR:
    """The discrete LQR stride law: Q = diag(state_weights) on (y, theta, xdot, thetadot),
    R = diag(input_weights) on (gamma_back, gamma_front, tau), each weight finite and > 0."""

    state_weights: tuple[float, ...] = STATE_WEIGHTS
    input_weights: tuple[float, ...] = INPUT_WEIGHTS
    name: ClassVar[str] = "lqr"
    failure: ClassVar[str] = "the Riccati equation has no stabilising solution"

    def __post_init__(self):
        object.__setattr__(self, "state_weights", _weights("state_weights", self.state_weights, 4))
        object.__setattr__(self, "input_weights", _weights("input_weights", self.input_weights, 3))

    def gain(self, A, B) -> tuple[np.ndarray, np.ndarray | None]:
        """(K, the Riccati solution P)."""
        return lqr_solution(A, B, np.diag(self.state_weights), np.diag(self.input_weights))


@dataclass(frozen=True)
class Deadbeat:
    """The two-stride deadbeat law (:func:`deadbeat_gain`): it has no weights."""

    name: ClassVar[str] = "deadbeat"
    failure: ClassVar[str] = "no two-stride deadbeat law"

    def gain(self, A, B) -> tuple[np.ndarray, np.ndarray | None]:
        """(K, None: no Riccati solution)."""
        return deadbeat_gain(A, B), None


METHODS = ("lqr", "deadbeat")


def law_of(method: str | None, state_weights=None, input_weights=None) -> LQR | Deadbeat:
    """The law a ``method`` name (and LQR weights) stands for; weights given to a deadbeat law
    are bad input (it would not use them)."""
    if method in (None, "lqr"):
        weights = {"state_weights": state_weights, "input_weights": input_weights}
        return LQR(**{k: v for k, v in weights.items() if v is not None})
    if method == "deadbeat":
        given = [
            n
            for n, v in (("state_weights", state_weights), ("input_weights", input_weights))
            if v is not None
        ]
        if given:
            raise ParameterError(f"{given[0]} is invalid with method 'deadbeat': it has no weights")
        return Deadbeat()
    raise ParameterError(f"method = {method!r} is invalid: it must be one of {METHODS}")


def stride_controller(
    gait,
    losses=None,
    *,
    targets=None,
    law: LQR | Deadbeat | None = None,
    torque_limit: float = math.inf,
    angle_limits: tuple[float, float] = ANGLE_LIMITS,
    linearisation: StrideLinearisation | None = None,
    method: str | None = None,
    state_weights=None,
    input_weights=None,
) -> StrideController:
    """Discrete stride controller of a gait (the LQR by default).

    Parameters
    ----------
    gait : FixedPoint or ActiveGait
        As in :func:`linearise` (ignored when ``linearisation`` is given).
    losses : Losses, optional
        Default none (the passive gait, tau* = 0); with leg friction the active gait.
    torque_limit : float
        Largest leg-pair hip torque magnitude, m g l0 (2 x a physical hip's limit).
    angle_limits : (float, float)
        Touchdown angle range, rad, for both legs.
    law : LQR or Deadbeat
        The discrete LQR with its weights (default ``LQR()``), or the two-stride deadbeat law.
    linearisation : StrideLinearisation, optional
        Reuse one instead of linearising again.
    method, state_weights, input_weights
        The law by name instead: "lqr" with the diagonals of Q (4 floats > 0) and R (3), or
        "deadbeat" (no weights); not with ``law``.

    Returns
    -------
    StrideController
        ``status`` "ok" when the closed loop's spectral radius is < 1; "not stabilisable" (a
        multiplier |lambda| >= 1 fails the PBH test) or "not stabilised" otherwise, with the
        reason in ``message`` (the gain is then zero or the unstable one).
    """
    by_name = (method, state_weights, input_weights)
    if law is None:
        law = law_of(*by_name)
    elif any(v is not None for v in by_name):
        raise ParameterError("give the law as law= or by method= and its weights, not both")
    lin = linearisation if linearisation is not None else linearise(gait, losses, targets=targets)
    lim, angles = _limits(torque_limit, angle_limits, lin.nominal_inputs)
    A, B = lin.A, lin.B
    margins = controllability(A, B)
    base = dict(
        linearisation=lin,
        law=law,
        torque_limit=lim,
        angle_limits=angles,
        controllability=tuple(m for _, m in margins),
    )

    def without_law(status: ControlStatus, message: str) -> StrideController:
        """No gain: the open loop's multipliers, with the reason."""
        return StrideController(
            gain=np.zeros((3, 4)),
            closed_loop_multipliers=tuple(complex(v) for v in np.linalg.eigvals(A)),
            spectral_radius=lin.open_loop_radius,
            status=status,
            message=message,
            **base,
        )

    weak = [lam for lam, m in margins if m < UNCONTROLLABLE_BELOW]
    if weak:
        magnitudes = ", ".join(f"{abs(v):.4g}" for v in weak)
        why = f"multipliers of magnitude {magnitudes} cannot be steered by the inputs (PBH test)"
        return without_law(ControlStatus.NOT_STABILISABLE, why)
    try:
        K, P = law.gain(A, B)
    except (np.linalg.LinAlgError, ValueError) as exc:
        return without_law(ControlStatus.NOT_STABILISED, f"{law.failure}: {exc}")
    values = np.linalg.eigvals(A - B @ K)
    values = values[np.argsort(-np.abs(values))]
    radius = float(np.max(np.abs(values)))
    ok = radius < STABLE_BELOW
    return StrideController(
        gain=K,
        riccati=P,
        closed_loop_multipliers=tuple(complex(v) for v in values),
        spectral_radius=radius,
        status=ControlStatus.OK if ok else ControlStatus.NOT_STABILISED,
        message=ControlStatus.OK.message
        if ok
        else f"closed-loop spectral radius {radius:.4g} >= 1",
        **base,
    )


def stride_ok(status) -> np.ndarray:
    return np.asarray(status) == k.OK
