"""The active gait: leg friction and constant hip torques fed back, its own periodic orbit.

This tests the paper's premise (sections 6, 9) that a robot whose hip motors apply constant
torques just replacing the losses runs very close to its passive gait.

Formulation. With friction and torques the stride no longer conserves energy, so the apex
height no longer returns by itself: the y equation is independent. The unknowns are the
passive ones, (theta*, gamma_b, gamma_f), plus the torque magnitude tau of the virtual legs,
applied as tau_i = s_i tau with s_i = sign(dphi_i) of the passive gait (each torque does
positive work over its stance). The four equations are the return of the whole apex state
(y, theta, xdot, thetadot) to the targets (y*, theta*, Fr, thetadot*). At zero losses the
solution is the passive gait with tau = 0 and the 4x4 Jacobian is regular whenever the passive
3x3 one is: the y row is then a combination of the others (energy) except in the tau column,
where dE/dtau = sum |dphi_i| != 0. Newton with a forward-difference Jacobian (all perturbed
strides in one batch call) solves it.

Distance from the passive gait. The residual G(u, lambda) is smooth in the loss parameters
lambda = (b*, f_c*), so by the implicit function theorem u(lambda) - u(0) = -G_u^-1 G_lambda
lambda + O(lambda^2): the touchdown angles, apex pitch and stride time move LINEARLY with the
losses. The torque itself is O(lambda) and the paper's estimate tau_est = E_m(passive) /
sum |dphi(passive)| differs from it by O(lambda^2), i.e. by a relative O(lambda).

Energy balance over the active orbit: the hip work sum_i tau_i int phidot_i dt (HIPWORK) equals
the viscous and Coulomb losses (b* VISC + f_c* PATH) plus the spring energy a leg still holds
when it lifts off (F = 0 there means r (1 - l_lo) = b* ldot + f_c*: the massless leg releases
r (1 - l_lo)^2 / 2, an O(lambda^2) loss), plus the change of the apex energy (zero on the orbit).

The ground compliance is not fed back on the body (the paper's approximation): the torque of
the active orbit replaces the leg friction only. The ground loss along the active orbit is
reported beside it, and ``hip_torque_with_ground`` is the torque that would also replace it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import check_member
from ..gait import _kernel as k
from ..gait.fixedpoint import FD_STEP, FixedPoint
from ..gait.status import StrideStatus, WithStatus, phase_string
from ..gait.stride import map_apex
from ..model import dynamics as dyn
from ..model.layout import A_TH, A_THD, A_XD, A_Y, N_APEX
from ..model.params import Shape
from ..numerics import newton
from ..serialize import record_dict
from ..status import TextStatus, of_stage
from ._energetics import (
    GroundMethod,
    _check_fixed_point,
    _legs,
    asymptotic_ground_loss,
    energetics,
    ground_method,
    ground_parameters,
)
from ._losses import Losses, check_losses
from ._stance import stance_quantities

TOLERANCE = 1e-9  # on the orbit's residual (its strides at INTEGRALS_TOL are good to ~1e-12)
MAX_ITERATIONS = 30
# The active orbit's strides run at this tolerance (Newton's and the integrals'): the
# residual's error is then ~1e-12, three orders under TOLERANCE. At the kernel's default 3e-11
# Newton converges as well and the hip work agrees with this tolerance's to ~4e-10 relative.
INTEGRALS_TOL = 1e-12
# the active stride integrates the ground as extra states (explicit steps of ~3 tau_g): below
# this tau_g* AUTO takes the ground expansion instead (error ~44 tau_g^2 < 4e-6)
EXTRA_STATE_GROUND_BELOW = 3e-4


# an active gait's status (ActiveGait.status: "ok", "not converged"), from the one status table
# (quadbound/status.py); ActiveGait.message gives the reason
@of_stage("active", ok_message="converged")
class ActiveStatus(TextStatus):
    """The active stage's status codes (quadbound/status.py); ``.message`` says each."""

    OK = "ok"
    NOT_CONVERGED = "not converged"


@dataclass(frozen=True)
class ActiveGait(WithStatus):
    """The periodic orbit of the robot with leg friction and constant hip torques.

    Same targets (apex height, Froude number, pitch rate) as the passive gait it starts from;
    unknowns (theta_apex, gamma_back, gamma_front, virtual_hip_torque). Energies in m g l0,
    torques in m g l0 (hip_torque per physical hip, virtual_hip_torque per leg pair).

    hip_work_leg: int tau_i phidot_i over each stance; viscous_loss_leg, coulomb_loss_leg:
    b* int ldot^2, f_c* int |ldot|; liftoff_loss_leg: r (1 - l_lo)^2 / 2; mechanical_loss: their
    sum; energy_residual: total hip work - mechanical_loss - apex energy change (0 up to the
    integration error); ground_loss: along this orbit, not fed back. Comparison with the
    passive gait: d_* = active - passive; hip_torque_estimate: the passive estimate
    E_m(passive) / (2 sum |dphi|) of hip_torque; orbit_distance: max |d| of the unknown angles.
    """

    shape: Shape
    losses: Losses
    status: ActiveStatus  # given as a member or its text ("ok", "not converged")
    message: str
    theta_apex: float = math.nan
    gamma_back: float = math.nan
    gamma_front: float = math.nan
    virtual_hip_torque: float = math.nan
    hip_torque: float = math.nan
    hip_torque_sign: tuple[float, float] = (math.nan, math.nan)
    stride_time: float = math.nan
    stance_time: tuple[float, float] = (math.nan, math.nan)
    liftoff_angle: tuple[float, float] = (math.nan, math.nan)
    phases: str = ""
    hip_rotation: tuple[float, float] = (math.nan, math.nan)
    hip_work_leg: tuple[float, float] = (math.nan, math.nan)
    viscous_loss_leg: tuple[float, float] = (math.nan, math.nan)
    coulomb_loss_leg: tuple[float, float] = (math.nan, math.nan)
    liftoff_loss_leg: tuple[float, float] = (math.nan, math.nan)
    hip_work: float = math.nan
    mechanical_loss: float = math.nan
    apex_energy_change: float = math.nan
    energy_residual: float = math.nan
    ground_loss: float = math.nan
    ground_method: str = ""
    hip_torque_with_ground: float = math.nan
    hip_speed_stance: tuple[float, float] = (math.nan, math.nan)
    residual: float = math.nan
    iterations: int = 0
    residual_history: tuple[float, ...] = field(default=(), repr=False)
    passive_unknowns: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    passive_stride_time: float = math.nan
    hip_torque_estimate: float = math.nan
    d_theta_apex: float = math.nan
    d_gamma_back: float = math.nan
    d_gamma_front: float = math.nan
    d_stride_time: float = math.nan
    orbit_distance: float = math.nan
    STATUS = ActiveStatus

    @property
    def unknowns(self) -> np.ndarray:
        return np.array(
            [self.theta_apex, self.gamma_back, self.gamma_front, self.virtual_hip_torque]
        )

    @property
    def torque_error(self) -> float:
        """Relative error of the passive estimate of the hip torque: estimate / active - 1."""
        return self.hip_torque_estimate / self.hip_torque - 1.0

    def to_dict(self) -> dict:
        return record_dict(
            self,
            shape=self.shape.to_dict(),
            losses=self.losses.to_dict(),
            status=str(self.status),
            ok=self.ok,
            torque_error=self.torque_error if self.ok else math.nan,
        )


def _energy(apex, shape):
    y, _, xd, thd = apex
    return y + 0.5 * xd * xd + 0.5 * shape.j * shape.p**2 * thd * thd


def _pack(shape, losses, sign, tau, **ground):
    return dyn.pack_parameters(
        shape.r,
        shape.p,
        shape.j,
        leg_damping=losses.leg_damping,
        coulomb=losses.coulomb,
        hip_torque=(sign[0] * tau, sign[1] * tau),
        **ground,
    )


def _evaluate(shape, losses, sign, targets, u, rtol, atol):
    """Residuals (rows of u: theta, gamma_b, gamma_f, tau) and statuses in one batch call."""
    u = np.atleast_2d(u)
    m = len(u)
    par = np.stack([_pack(shape, losses, sign, row[3]) for row in u])
    apex = np.empty((m, N_APEX))
    apex[:, A_Y] = targets.apex_height
    apex[:, A_TH] = u[:, 0]
    apex[:, A_XD] = targets.froude
    apex[:, A_THD] = targets.pitch_rate
    out, _, _, status, _, _ = map_apex(par, apex, u[:, 1:3], rtol=rtol, atol=atol)
    res = out - apex
    return res, status


def _newton(shape, losses, sign, targets, u0, tol, max_iterations, rtol, atol):
    """Newton (numerics.newton) on the orbit's residual; its Jacobian by forward differences,
    the four perturbations in one batch of strides at the accepted iterates only (a trial of
    the line search, most of a failing search's strides, costs one stride)."""

    def residual(v):
        res, status = _evaluate(shape, losses, sign, targets, v, rtol, atol)
        return StrideStatus(int(status[0])).message if status[0] != k.OK else (res[0], None)

    def jacobian(v, r):
        res, status = _evaluate(shape, losses, sign, targets, v + FD_STEP * np.eye(4), rtol, atol)
        if np.any(status != k.OK):
            return StrideStatus(int(np.max(status))).message
        return (res - r).T / FD_STEP

    return newton(residual, u0, tol=tol, max_iterations=max_iterations, jacobian=jacobian)


def active_gait(
    fixed_point: FixedPoint,
    losses: Losses | None = None,
    *,
    ground: GroundMethod | str = GroundMethod.AUTO,
    tol: float = TOLERANCE,
    max_iterations: int = MAX_ITERATIONS,
    rtol: float = INTEGRALS_TOL,
    atol: float = INTEGRALS_TOL,
) -> ActiveGait:
    """The periodic orbit of ``fixed_point``'s robot with ``losses`` and constant hip torques.

    Starts from the passive gait and the passive torque estimate; returns an ActiveGait whose
    status (ActiveStatus) is "ok" or "not converged" (with the reason). ``ground`` as in
    ``energetics`` (AUTO integrates the active orbit's ground above tau_g* =
    EXTRA_STATE_GROUND_BELOW).
    """
    fp = _check_fixed_point(fixed_point)
    losses = check_losses(losses)
    ground = check_member("ground", ground, GroundMethod)
    shape, targets = fp.shape, fp.targets
    passive = energetics(fp, losses, ground=ground, rtol=rtol, atol=atol)
    rotation = float(np.sum(np.abs(passive.hip_rotation)))
    sign = np.array(passive.hip_torque_sign)
    tau_est = passive.mechanical_loss / rotation
    base: dict[str, Any] = {
        "shape": shape,
        "losses": losses,
        "passive_unknowns": tuple(float(v) for v in fp.unknowns),
        "passive_stride_time": fp.stride_time,
        "hip_torque_estimate": 0.5 * tau_est,
        "hip_torque_sign": _legs(sign),
    }
    u0 = np.r_[fp.unknowns, tau_est]
    found = _newton(shape, losses, sign, targets, u0, tol, max_iterations, rtol, atol)
    u, history = found.x, found.history
    if not found.converged:
        return ActiveGait(
            status=ActiveStatus.NOT_CONVERGED,
            message=found.reason,
            residual=history[-1] if history else math.nan,
            iterations=max(len(history) - 1, 0),
            residual_history=tuple(history),
            **base,
        )
    tau = float(u[3])
    method = ground_method(losses, ground, below=EXTRA_STATE_GROUND_BELOW)
    ground_kw, ground_factor = ground_parameters(losses, method, shape.r, min(fp.stance_time))
    par = _pack(shape, losses, sign, tau, **ground_kw)
    apex = np.array([targets.apex_height, u[0], targets.froude, targets.pitch_rate])
    gtd = u[1:3].copy()
    tight = {"rtol": min(rtol, INTEGRALS_TOL), "atol": min(atol, INTEGRALS_TOL)}
    out, info, extra, status, phases, nph = map_apex(
        par[None], apex[None], gtd[None], n_states=dyn.N_FULL, **tight
    )
    x = extra[0]
    visc = x[dyn.VISC - 6 : dyn.VISC - 4]
    path = x[dyn.PATH - 6 : dyn.PATH - 4]
    work = x[dyn.HIPWORK - 6 : dyn.HIPWORK - 4]
    T = float(info[0, k.I_TIME])
    kin = stance_quantities(_pack(shape, losses, sign, tau), apex, gtd, rtol=rtol, atol=atol)
    liftoff = 0.5 * shape.r * (1.0 - kin["length_liftoff"]) ** 2
    viscous = losses.leg_damping * visc
    coulomb = losses.coulomb * path
    mechanical = float(np.sum(viscous + coulomb + liftoff))
    d_energy = _energy(out[0], shape) - _energy(apex, shape)
    if method == "integrated":
        ground_loss = ground_factor * float(np.sum(x[dyn.GROUND - 6 : dyn.GROUND - 4]))
    elif method == "asymptotic":
        ground_loss = float(
            np.sum(
                asymptotic_ground_loss(
                    losses.ground_time_constant,
                    losses.ground_stiffness,
                    shape.r,
                    visc,
                    kin["ldot_touchdown"],
                    kin["ldot_liftoff"],
                )
            )
        )
    else:
        ground_loss = 0.0
    dphi = kin["hip_angle_liftoff"] - kin["hip_angle_touchdown"]
    rot_active = float(np.sum(np.abs(dphi)))
    du = u[:3] - fp.unknowns
    return ActiveGait(
        status=ActiveStatus.OK,
        message=ActiveStatus.OK.message,
        theta_apex=float(u[0]),
        gamma_back=float(u[1]),
        gamma_front=float(u[2]),
        virtual_hip_torque=tau,
        hip_torque=0.5 * tau,
        stride_time=T,
        stance_time=_legs(info[0, k.I_LO : k.I_LO + 2] - info[0, k.I_TD : k.I_TD + 2]),
        liftoff_angle=_legs(info[0, k.I_GLO : k.I_GLO + 2]),
        phases=phase_string(phases[0], nph[0]),
        hip_rotation=_legs(dphi),
        hip_work_leg=_legs(work),
        viscous_loss_leg=_legs(viscous),
        coulomb_loss_leg=_legs(coulomb),
        liftoff_loss_leg=_legs(liftoff),
        hip_work=float(np.sum(work)),
        mechanical_loss=mechanical,
        apex_energy_change=float(d_energy),
        energy_residual=float(np.sum(work) - mechanical - d_energy),
        ground_loss=ground_loss,
        ground_method=method,
        hip_torque_with_ground=0.5 * (float(np.sum(work)) + ground_loss) / rot_active,
        hip_speed_stance=_legs(kin["hip_speed_stance"]),
        residual=history[-1],
        iterations=len(history) - 1,
        residual_history=tuple(history),
        d_theta_apex=float(du[0]),
        d_gamma_back=float(du[1]),
        d_gamma_front=float(du[2]),
        d_stride_time=T - fp.stride_time,
        orbit_distance=float(np.max(np.abs(du))),
        **base,
    )
