"""The apex-to-apex map with stride inputs, its operating point and its linearisation.

Apex state x = (y, theta, xdot, thetadot) (dimensionless: l0, rad, Froude number, rad per
sqrt(l0/g)); stride inputs u = (gamma_back, gamma_front, tau): the two absolute touchdown angles
(rad) and the virtual-leg (leg pair) hip torque magnitude tau (m g l0), applied in stance as
tau_i = s_i tau with s_i the torque sign of the nominal gait (each nominal torque does positive
work). The model is the template with leg friction (b*, f_c*) and these torques, as in the active
gait (``quadbound.energetics.active_gait``); the ground compliance is not fed back on the body.

Operating point: with leg friction the active gait (its torque replaces the friction); without
(b* = f_c* = 0) the passive gait with tau = 0 (the map then conserves the apex energy
E = y + xdot^2/2 + j p^2 thetadot^2/2 at fixed tau = 0, so grad E is a left eigenvector of A with
multiplier 1, and grad E . B = (0, 0, sum |dphi_i|): energy is steered by the torque only).

Jacobians: central differences of the compiled batch map, all 14 perturbed strides (and the
nominal one) in ONE call. Passive map: step 1e-5 (measured: within 1e-8 of the same at
rtol = atol = 1e-12, within 6e-8 of the scipy reference's central differences at h = 1e-4).
With leg friction the general (lossy) stride's liftoff times carry sporadic errors of ~5e-7
(single strides off a smooth curve by that much even at rtol = atol = 1e-12), so the step is
5e-4 there: ~5e-4 absolute on entries up to ~15 (against h = 1e-3 at 1e-12).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..energetics import ActiveGait, Losses, active_gait, energetics
from ..energetics._losses import check_losses
from ..errors import ParameterError, check_positive
from ..gait import _kernel as k
from ..gait.fixedpoint import FixedPoint, GaitTargets
from ..gait.status import StrideStatus
from ..gait.stride import ATOL, RTOL, map_apex
from ..model import dynamics as dyn
from ..model.params import Shape
from ..numerics import leg_pair

APEX_NAMES = ("y", "theta", "xdot", "thetadot")
INPUT_NAMES = ("gamma_back", "gamma_front", "tau")
JACOBIAN_STEP = 1e-5  # passive map
LOSSY_JACOBIAN_STEP = 5e-4  # with leg friction (see the module docstring)


@dataclass(frozen=True)
class OperatingPoint:
    """A periodic orbit of the map with inputs: F(apex, inputs) = apex.

    ``model_losses`` are the losses fed back on the body (leg friction only); ``torque_sign`` the
    (back, front) signs s_i of the leg-pair torques; ``source`` "active gait" or "passive gait".
    """

    shape: Shape
    losses: Losses
    model_losses: Losses
    torque_sign: tuple[float, float]
    apex: np.ndarray
    inputs: np.ndarray
    source: str
    phases: str
    stride_time: float


def _has_friction(losses: Losses) -> bool:
    return losses.leg_damping > 0.0 or losses.coulomb > 0.0


def operating_point(gait, losses: Losses | None = None, *, targets=None) -> OperatingPoint:
    """The nominal apex and inputs of a FixedPoint (with ``losses``) or an ActiveGait.

    An ActiveGait does not carry its gait targets: give ``targets`` (GaitTargets, or the
    FixedPoint it came from). With leg friction the operating point is the active gait; with
    none, the passive gait with tau = 0. Raises ParameterError (bad input) or RuntimeError (the
    active gait does not converge).
    """
    if isinstance(gait, ActiveGait):
        if isinstance(targets, FixedPoint):
            targets = targets.targets
        if not isinstance(targets, GaitTargets):
            raise ParameterError(
                "an ActiveGait needs targets= (GaitTargets or its FixedPoint): it does not "
                "carry the apex height, Froude number and pitch rate"
            )
        if not gait.ok:
            raise ParameterError(f"the active gait is not usable: {gait.message}")
        active = gait
        losses = gait.losses if losses is None else check_losses(losses)
    elif isinstance(gait, FixedPoint):
        if not gait.ok:
            raise ParameterError(f"the gait is not usable: {gait.status}: {gait.message}")
        losses = check_losses(losses)
        targets = gait.targets
        active = None
        if _has_friction(losses):
            active = active_gait(gait, losses)
            if not active.ok:
                raise RuntimeError(f"no active gait at these losses: {active.message}")
    else:
        raise ParameterError(
            f"gait = {type(gait).__name__} is invalid: it must be a FixedPoint or an ActiveGait"
        )
    model = Losses(leg_damping=losses.leg_damping, coulomb=losses.coulomb)
    if active is not None:
        theta, gb, gf, tau = active.unknowns
        sign = leg_pair(active.hip_torque_sign)
        source, phases, period = "active gait", active.phases, active.stride_time
    else:
        theta, gb, gf, tau = gait.theta_apex, gait.gamma_back, gait.gamma_front, 0.0
        sign = leg_pair(energetics(gait, Losses()).hip_torque_sign)
        source, phases, period = "passive gait", gait.phases, gait.stride_time
    apex = np.array([targets.apex_height, theta, targets.froude, targets.pitch_rate])
    return OperatingPoint(
        shape=gait.shape,
        losses=losses,
        model_losses=model,
        torque_sign=sign,
        apex=apex,
        inputs=np.array([gb, gf, tau], float),
        source=source,
        phases=phases,
        stride_time=float(period),
    )


def stride_rows(op: OperatingPoint, apex, inputs, *, rtol=RTOL, atol=ATOL):
    """Batch stride map with inputs: rows of apex (m, 4) and inputs (m, 3), one compiled call.

    Returns (next apex (m, 4), NaN where a stride fails; status (m,))."""
    apex = np.atleast_2d(np.asarray(apex, float))
    inputs = np.atleast_2d(np.asarray(inputs, float))
    m = len(apex)
    inputs = np.broadcast_to(inputs, (m, 3))
    sign = np.asarray(op.torque_sign)
    shape, model = op.shape, op.model_losses
    par = dyn.pack_parameters(
        shape.r,
        shape.p,
        shape.j,
        leg_damping=model.leg_damping,
        coulomb=model.coulomb,
        hip_torque=sign * inputs[:, 2:3],
    )
    par = np.broadcast_to(par, (m, dyn.N_PAR))
    out, _, _, status, _, _ = map_apex(par, apex, inputs[:, :2], rtol=rtol, atol=atol)
    return out, status


def energy_gradient(shape: Shape, apex) -> np.ndarray:
    """grad E of the apex energy E = y + xdot^2/2 + j p^2 thetadot^2/2 at ``apex``."""
    return np.array([1.0, 0.0, apex[2], shape.j * shape.p**2 * apex[3]])


@dataclass(frozen=True)
class StrideLinearisation:
    """x_{k+1} - x* = A (x_k - x*) + B (u_k - u*) at an operating point.

    A (4, 4) over (y, theta, xdot, thetadot); B (4, 3) over (gamma_back, gamma_front, tau);
    ``nominal_apex`` x*, ``nominal_inputs`` u* (rad, rad, m g l0 per leg pair, with the signs
    ``torque_sign``); ``residual``: F(x*, u*) - x* (the orbit's accuracy); ``eigenvalues`` of A
    (the open-loop multipliers at fixed inputs); ``energy_index``: the one whose left
    eigenvector is closest to grad E (1 for the passive map); ``open_loop_radius``: max |eig A|.
    """

    shape: Shape
    losses: Losses
    source: str
    phases: str
    torque_sign: tuple[float, float]
    nominal_apex: np.ndarray
    nominal_inputs: np.ndarray
    A: np.ndarray
    B: np.ndarray
    residual: np.ndarray
    step: float
    stride_time: float
    eigenvalues: tuple[complex, ...] = field(default=())
    energy_index: int = -1
    rtol: float = RTOL
    atol: float = ATOL

    @property
    def open_loop_radius(self) -> float:
        return float(max(abs(v) for v in self.eigenvalues))

    @property
    def energy_multiplier(self) -> complex:
        return self.eigenvalues[self.energy_index]

    @property
    def operating_point(self) -> OperatingPoint:
        return OperatingPoint(
            shape=self.shape,
            losses=self.losses,
            model_losses=Losses(self.losses.leg_damping, self.losses.coulomb),
            torque_sign=self.torque_sign,
            apex=self.nominal_apex,
            inputs=self.nominal_inputs,
            source=self.source,
            phases=self.phases,
            stride_time=self.stride_time,
        )

    def to_dict(self) -> dict:
        return {
            "shape": self.shape.to_dict(),
            "losses": self.losses.to_dict(),
            "source": self.source,
            "phases": self.phases,
            "torque_sign": list(self.torque_sign),
            "state_names": list(APEX_NAMES),
            "input_names": list(INPUT_NAMES),
            "nominal_apex": self.nominal_apex.tolist(),
            "nominal_inputs": self.nominal_inputs.tolist(),
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "residual": self.residual.tolist(),
            "step": self.step,
            "stride_time": self.stride_time,
            "eigenvalues": [[v.real, v.imag] for v in self.eigenvalues],
            "energy_multiplier": [self.energy_multiplier.real, self.energy_multiplier.imag],
            "open_loop_radius": self.open_loop_radius,
        }

    def to_xarray(self):
        import xarray as xr

        coords = {"state": list(APEX_NAMES), "to": list(APEX_NAMES), "input": list(INPUT_NAMES)}
        eig = np.asarray(self.eigenvalues)
        return xr.Dataset(
            {
                "A": (("to", "state"), self.A),
                "B": (("to", "input"), self.B),
                "nominal_apex": (("state",), self.nominal_apex),
                "nominal_inputs": (("input",), self.nominal_inputs),
                "residual": (("state",), self.residual),
                "eigenvalue_real": (("mode",), eig.real),
                "eigenvalue_imag": (("mode",), eig.imag),
            },
            coords={**coords, "mode": list(range(len(eig)))},
            attrs={
                **self.shape.to_dict(),
                **{f"loss_{n}": v for n, v in self.losses.to_dict().items()},
                "source": self.source,
                "phases": self.phases,
                "step": self.step,
                "energy_index": self.energy_index,
                "units": "dimensionless: l0, rad, Froude number, rad/sqrt(l0/g); tau in m g l0",
            },
        )


def _energy_index(shape, apex, A, values) -> int:
    vals, left = np.linalg.eig(A.T)
    grad = energy_gradient(shape, apex)
    grad = grad / np.linalg.norm(grad)
    left = left / np.linalg.norm(left, axis=0, keepdims=True)
    best = int(np.argmax(np.abs(left.conj().T @ grad)))
    # match the left eigenvalue to the right one (same set, maybe another order)
    return int(np.argmin(np.abs(np.asarray(values) - vals[best])))


def default_step(losses: Losses | None) -> float:
    """The central-difference step: 1e-5 for the passive map, 5e-4 with leg friction."""
    return LOSSY_JACOBIAN_STEP if _has_friction(check_losses(losses)) else JACOBIAN_STEP


def jacobians(op: OperatingPoint, *, step=JACOBIAN_STEP, rtol=RTOL, atol=ATOL):
    """(A, B, F(x*, u*) - x*) by central differences, the 15 strides in one batch call."""
    z = np.r_[op.apex, op.inputs]
    shift = step * np.eye(7)
    rows = np.vstack([z[None], z + shift, z - shift])
    out, status = stride_rows(op, rows[:, :4], rows[:, 4:], rtol=rtol, atol=atol)
    if np.any(status != k.OK):
        bad = int(status[status != k.OK][0])
        raise RuntimeError(
            f"a perturbed stride failed ({StrideStatus(bad).message}): the step {step:g} "
            "crosses a change of the phase sequence"
        )
    jac = (out[1:8] - out[8:15]).T / (2.0 * step)
    return jac[:, :4], jac[:, 4:], out[0] - op.apex


def linearise(
    gait,
    losses: Losses | None = None,
    *,
    targets=None,
    step: float | None = None,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> StrideLinearisation:
    """Linearise the apex-to-apex map in the apex state and the stride inputs at a gait.

    Parameters
    ----------
    gait : FixedPoint or ActiveGait
        The passive gait (with ``losses``: its active gait is solved) or an active gait (then
        ``targets``, its GaitTargets or FixedPoint, is needed).
    losses : Losses, optional
        Default none: the passive gait with tau = 0. Leg friction makes the operating point the
        active gait; the ground terms are not fed back on the body.
    step : float, optional
        Central-difference step on every state and input coordinate; default 1e-5 for the
        passive map, 5e-4 with leg friction (the lossy stride is noisier, module docstring).
    rtol, atol : float
        Integration tolerances of the strides.

    Returns
    -------
    StrideLinearisation
    """
    check_positive("rtol", rtol)
    check_positive("atol", atol)
    op = operating_point(gait, losses, targets=targets)
    step = default_step(op.losses) if step is None else check_positive("step", step)
    A, B, residual = jacobians(op, step=step, rtol=rtol, atol=atol)
    values = np.linalg.eigvals(A)
    order = np.argsort(-np.abs(values))
    values = values[order]
    return StrideLinearisation(
        shape=op.shape,
        losses=op.losses,
        source=op.source,
        phases=op.phases,
        torque_sign=op.torque_sign,
        nominal_apex=op.apex,
        nominal_inputs=op.inputs,
        A=A,
        B=B,
        residual=residual,
        step=float(step),
        stride_time=op.stride_time,
        eigenvalues=tuple(complex(v) for v in values),
        energy_index=_energy_index(op.shape, op.apex, A, values),
        rtol=float(rtol),
        atol=float(atol),
    )


def linearisation_from_jacobians(
    like: StrideLinearisation,
    A,
    B,
    nominal_apex,
    nominal_inputs,
    *,
    residual=None,
    step: float = float("nan"),
    source: str | None = None,
) -> StrideLinearisation:
    """A StrideLinearisation of another model's stride map (e.g. a MuJoCo robot's, identified
    by finite differences) at its own orbit x*, u*: A (4, 4), B (4, 3) in this module's
    coordinates and units, the rest (shape, losses, torque sign, phases) taken from ``like``.
    Hand it to ``stride_controller(..., linearisation=...)`` for the law."""
    A = np.asarray(A, float).reshape(4, 4)
    B = np.asarray(B, float).reshape(4, 3)
    apex = np.asarray(nominal_apex, float).reshape(4)
    inputs = np.asarray(nominal_inputs, float).reshape(3)
    values = np.linalg.eigvals(A)
    values = values[np.argsort(-np.abs(values))]
    return replace(
        like,
        nominal_apex=apex,
        nominal_inputs=inputs,
        A=A,
        B=B,
        residual=np.zeros(4) if residual is None else np.asarray(residual, float).reshape(4),
        step=float(step),
        source=like.source if source is None else source,
        eigenvalues=tuple(complex(v) for v in values),
        energy_index=_energy_index(like.shape, apex, A, values),
    )


def _fmt_complex(v: complex) -> str:
    if abs(v.imag) < 1e-12:
        return f"{v.real:.4g}"
    return f"{v.real:.4g}{'+' if v.imag >= 0 else '-'}{abs(v.imag):.4g}j"


def describe_multipliers(values) -> str:
    """'2.94, 0.59+0.1j, ...' with the magnitudes."""
    return ", ".join(f"{_fmt_complex(complex(v))} (|{abs(v):.4g}|)" for v in values)


__all__ = [
    "APEX_NAMES",
    "INPUT_NAMES",
    "OperatingPoint",
    "StrideLinearisation",
    "linearisation_from_jacobians",
    "linearise",
]
