"""Passive periodic gaits: fixed points of the apex return map, their stability and families.

For a shape (r, p, j) and gait targets (apex height y*, Froude number Fr, apex pitch rate
thetadot*), the unknowns are the apex pitch theta* and the two touchdown angles
(docs/conventions.md#fixed-points). The apex map F(y, theta, xdot, thetadot) has four
components but only three independent equations:
the passive stride conserves the energy E = xdot^2/2 + j p^2 thetadot^2/2 + y, which is linear
in y at an apex, so once theta, xdot and thetadot return, y returns too. Newton-Raphson solves
the three (theta, xdot, thetadot) equations; the y residual is checked afterwards.

Stability uses the exact monodromy matrix of the apex map (the variational equations and event
jumps of the compiled stride, gait/_sensitivity.py), of the map at rtol = atol = MULTIPLIER_TOL
at its fixed point (one Newton step from the solver's): the energy multiplier is then 1 to
~1e-10, where the derivative of the solver tolerance's integration error leaves it 1 to ~2e-8.
Central differences (STABILITY_STEP = 1e-5: truncation ~1e-10, noise ~1e-6) remain for a
given step and for models with losses.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import ParameterError, check_finite, check_positive
from ..model import dynamics as dyn
from ..model.layout import A_TH, A_THD, A_XD, A_Y, N_APEX
from ..model.params import Shape
from ..numerics import leg_pair
from ..pending import await_compiles
from ..status import TextStatus, of_stage, stage_codes
from ..status import message as status_message
from . import _kernel as k
from . import _solver
from ._monodromy import monodromy_rows, passive_rows
from .status import WithStatus, phase_string
from .stride import ATOL, RTOL, blank_failed, map_apex

FD_STEP = _solver.FD_STEP
STABILITY_STEP = 1e-5
# rtol = atol of the multipliers' stride (stability_rows): the energy multiplier is then 1 to
# ~1e-10 (at the solver's 3e-11, to ~2e-8: the derivative of the integration error)
MULTIPLIER_TOL = 1e-13
# the one stability threshold: a gait is stable when its multipliers but the energy one lie
# below it, a stride law (quadbound.control) when its closed loop's spectral radius does. The
# margin is the noise of central differences (~1e-6): the multipliers' where the exact ones
# fail, the control's linearisation's (control/_linear.py) always
STABLE_BELOW = 1.0 - 1e-6
TOLERANCE = 1e-10  # on the max-norm of the three residuals
MAX_ITERATIONS = 30

# joins of forked processes that compile monodromy_rows into numba's cache (quadbound.jit's
# warm-up), awaited before this process first calls it: it then loads the kernel instead of
# compiling it a second time beside them
GAIT_TYPES = {
    "pronk": "pronk (both leg pairs together)",
    "bound_double_stance": "bound with a double stance",
    "bound_back_first": "bound with two flight phases, back leg first",
    "bound_front_first": "bound with two flight phases, front leg first",
}


# a gait's status (FixedPoint.status: "ok", "no gait", "not converged"), from the one status
# table (quadbound/status.py); FixedPoint.message gives the reason, the solver's outcome
@of_stage("gait", ok_message="converged")
class GaitStatus(TextStatus):
    """The gait stage's status codes (quadbound/status.py); ``.message`` says each."""

    OK = "ok"
    NO_GAIT = "no gait"
    NOT_CONVERGED = "not converged"


@dataclass(frozen=True)
class GaitTargets:
    """Apex height y* (in l0), Froude number Fr (forward speed at apex) and apex pitch rate."""

    apex_height: float
    froude: float
    pitch_rate: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "apex_height", check_positive("apex_height", self.apex_height))
        object.__setattr__(self, "froude", check_finite("froude", self.froude))
        object.__setattr__(self, "pitch_rate", check_finite("pitch_rate", self.pitch_rate))


@dataclass(frozen=True)
class FixedPoint(WithStatus):
    """A passive periodic gait (or the reason none was found).

    Angles in rad; times in sqrt(l0/g). ``apex`` is (y, theta, xdot, thetadot) at the section;
    ``stance_time`` per leg (back, front); ``liftoff_angle`` the absolute leg angles at liftoff.
    ``eigenvalues`` of the 4x4 apex-map Jacobian at fixed touchdown angles, with the energy
    eigenvalue (= 1) at index ``energy_index``; ``stable`` judges the other three.
    ``multipliers_polished``: True where the multipliers are those at the point one Newton step
    nearer the fixed point of the map at MULTIPLIER_TOL (the energy multiplier then 1 to
    ~1e-10), False where that step failed and they are at the solver's point (1 to ~2e-8; see
    stability_rows), None where none were computed by the monodromy (no stability asked, no
    gait, or a row with losses).
    """

    shape: Shape
    targets: GaitTargets
    status: GaitStatus  # given as a member or its text ("ok", "no gait", "not converged")
    message: str
    theta_apex: float = math.nan
    gamma_back: float = math.nan
    gamma_front: float = math.nan
    stride_time: float = math.nan
    distance: float = math.nan
    stance_time: tuple[float, float] = (math.nan, math.nan)
    touchdown_time: tuple[float, float] = (math.nan, math.nan)
    liftoff_angle: tuple[float, float] = (math.nan, math.nan)
    phases: str = ""
    gait: str = ""
    residual: float = math.nan
    y_residual: float = math.nan
    iterations: int = 0
    residual_history: tuple[float, ...] = ()
    eigenvalues: tuple[complex, ...] = ()
    energy_index: int = -1
    stable: bool = False
    crossed: bool = False
    multipliers_polished: bool | None = None
    extra: dict = field(default_factory=dict, repr=False)
    STATUS = GaitStatus

    @property
    def unknowns(self) -> np.ndarray:
        return np.array([self.theta_apex, self.gamma_back, self.gamma_front])

    @property
    def apex(self) -> np.ndarray:
        return np.array(self.apex_state)

    @property
    def apex_state(self) -> tuple[float, float, float, float]:
        """The apex (y, theta, xdot, thetadot), as the arguments of ``simulate``."""
        t = self.targets
        return t.apex_height, self.theta_apex, t.froude, t.pitch_rate

    @property
    def spectral_radius(self) -> float:
        """Largest eigenvalue magnitude other than the energy eigenvalue."""
        others = [abs(v) for i, v in enumerate(self.eigenvalues) if i != self.energy_index]
        return max(others) if others else math.nan

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("extra")
        d["shape"] = self.shape.to_dict()
        d["targets"] = asdict(self.targets)
        d["eigenvalues"] = [[v.real, v.imag] for v in self.eigenvalues]
        d["status"] = str(self.status)
        d["ok"] = self.ok
        return d

    def to_xarray(self):
        import xarray as xr

        legs = ["back", "front"]
        data = {
            name: getattr(self, name)
            for name in ("theta_apex", "gamma_back", "gamma_front", "stride_time", "residual")
        }
        ds = xr.Dataset(
            {
                **{n: ((), v) for n, v in data.items()},
                "stance_time": (("leg",), list(self.stance_time)),
                "liftoff_angle": (("leg",), list(self.liftoff_angle)),
                "eigenvalue_real": (("mode",), [v.real for v in self.eigenvalues]),
                "eigenvalue_imag": (("mode",), [v.imag for v in self.eigenvalues]),
            },
            coords={"leg": legs, "mode": list(range(len(self.eigenvalues)))},
            attrs={
                **self.shape.to_dict(),
                **asdict(self.targets),
                "status": str(self.status),
                "message": self.message,
                "phases": self.phases,
                "gait": self.gait,
                "stable": int(self.stable),
            },
        )
        return ds


# --- evaluation of the apex map at many unknowns in one compiled call ---------------------------


def _strides(par, targets: GaitTargets, unknowns: np.ndarray):
    """Map apex states built from rows of unknowns (theta, gamma_b, gamma_f)."""
    u = np.atleast_2d(unknowns)
    m = len(u)
    apex = np.empty((m, N_APEX))
    apex[:, A_Y] = targets.apex_height
    apex[:, A_TH] = u[:, 0]
    apex[:, A_XD] = targets.froude
    apex[:, A_THD] = targets.pitch_rate
    rows = np.broadcast_to(par, (m, dyn.N_PAR))
    return map_apex(rows, apex, u[:, 1:3], rtol=RTOL, atol=ATOL)


def _residuals(targets, unknowns, out_apex):
    """(theta, xdot, thetadot) residuals of each row; NaN where the stride failed."""
    r = np.empty((len(out_apex), 3))
    r[:, 0] = out_apex[:, A_TH] - np.atleast_2d(unknowns)[:, 0]
    r[:, 1] = out_apex[:, A_XD] - targets.froude
    r[:, 2] = out_apex[:, A_THD] - targets.pitch_rate
    return r


def _residual_and_jacobian(par, targets, u):
    """Residuals and Jacobian at u (compiled), or (None, None) where the stride fails."""
    r, jac = np.empty(3), np.empty((3, 3))
    ok = _solver.residual_jacobian(np.asarray(par, float), _target_array(targets), u, r, jac)
    return (r, jac) if ok else (None, None)


# the solver's outcomes and their messages, from the one status table (quadbound/status.py)
OUTCOMES = {
    code: "" if code == _solver.CONVERGED else status_message(code)
    for code in stage_codes("solver").values()
}


def _target_array(targets: GaitTargets) -> np.ndarray:
    return np.array([targets.apex_height, targets.froude, targets.pitch_rate])


def newton(par, targets, u0, *, tol=TOLERANCE, max_iterations=MAX_ITERATIONS):
    """Damped Newton-Raphson on the three apex equations from u0 = (theta, gamma_b, gamma_f).

    Compiled (``_solver.newton``). Returns (u, converged, residual history, reason).
    """
    u = np.array(u0, float)
    history = np.full(max_iterations + 1, np.nan)
    outcome, its, _ = _solver.solve_one(
        np.asarray(par, float), _target_array(targets), u, True, tol, max_iterations, u, history
    )
    hist = [float(h) for h in history[: its + 1] if np.isfinite(h)]
    return u, outcome == _solver.CONVERGED, hist, OUTCOMES[outcome]


# --- starts -----------------------------------------------------------------------------------


def pronk_angle(par, targets: GaitTargets) -> float | None:
    """Touchdown angle of the pronk fixed point at (y*, Fr): a one-dimensional root.

    With theta = thetadot = 0 and equal angles the pronk is a spring-mass hop; its next apex
    speed falls through Fr as the touchdown angle grows. Angles are scanned from small ones
    (``_solver._pronk_bracket``: where a stride fails next to one that succeeds, the failure
    boundary is bisected, since a root can sit just inside it, as at apex height 1) and the
    first sign change (the pronk-connected root) is refined by bracketed secant.
    """
    g = _solver.pronk_angle(
        np.asarray(par, float), targets.apex_height, targets.froude, _solver._workspace()
    )
    return float(g) if np.isfinite(g) else None


# --- public API ---------------------------------------------------------------------------------


def _check_shape(shape):
    if not isinstance(shape, Shape):
        raise ParameterError(f"shape = {shape!r} is invalid: it must be a quadbound.Shape")


def _check_guess(guess):
    """The guess as a new float array (never the caller's: the solver writes into it)."""
    g = np.array(guess, float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise ParameterError(
            f"guess = {guess!r} is invalid: it must be 3 finite numbers (theta_apex, gamma_back,"
            " gamma_front) in rad"
        )
    return g


def find_gait(
    shape: Shape,
    apex_height: float,
    froude: float,
    pitch_rate: float = 0.0,
    *,
    guess=None,
    tol: float = TOLERANCE,
    stability: bool = True,
) -> FixedPoint:
    """The passive periodic gait of ``shape`` with the given apex targets.

    Without a guess the solver starts from the pronk (a one-dimensional solve for the touchdown
    angle) and continues in pitch rate from zero to the target (``_solver.cold_start``): the
    pronk-connected family. ``guess`` = (theta_apex,
    gamma_back, gamma_front) in rad starts Newton there instead. The result carries a status:
    "ok", "no gait" (with the reason), or "not converged".
    """
    _check_shape(shape)
    targets = GaitTargets(apex_height, froude, pitch_rate)
    check_positive("tol", tol)
    par = dyn.pack_parameters(shape.r, shape.p, shape.j)
    u = _check_guess(guess) if guess is not None else np.zeros(3)
    history = np.full(MAX_ITERATIONS + 1, np.nan)
    outcome, its, reached = _solver.solve_one(
        par, _target_array(targets), u.copy(), guess is not None, tol, MAX_ITERATIONS, u, history
    )
    if outcome == _solver.NO_PRONK:
        return FixedPoint(shape, targets, GaitStatus.NO_GAIT, OUTCOMES[outcome])
    reason = OUTCOMES[outcome]
    if outcome == _solver.CONTINUATION_STOPPED:
        reason += f" at {reached:.4g}"
    hist = [float(h) for h in history[: its + 1] if np.isfinite(h)]
    return _finish(par, shape, targets, (u, outcome == _solver.CONVERGED, hist, reason), stability)


def _finish(par, shape, targets, solved, stability) -> FixedPoint:
    u, converged, history, reason = solved
    if not converged:
        status = GaitStatus.NOT_CONVERGED if history else GaitStatus.NO_GAIT
        return FixedPoint(
            shape,
            targets,
            status,
            reason,
            theta_apex=float(u[0]),
            gamma_back=float(u[1]),
            gamma_front=float(u[2]),
            residual=history[-1] if history else math.nan,
            iterations=max(len(history) - 1, 0),
            residual_history=tuple(history),
        )
    out, info, phases, nph, (eig, energy_index, stable, polished) = _gait_stride(
        par, targets, u, stability
    )
    phase = phase_string(phases[0], nph[0])
    td = info[0, k.I_TD : k.I_TD + 2]
    lo = info[0, k.I_LO : k.I_LO + 2]
    return FixedPoint(
        shape,
        targets,
        GaitStatus.OK,
        GaitStatus.OK.message,
        theta_apex=float(u[0]),
        gamma_back=float(u[1]),
        gamma_front=float(u[2]),
        stride_time=float(info[0, k.I_TIME]),
        distance=float(info[0, k.I_DIST]),
        stance_time=(float(lo[0] - td[0]), float(lo[1] - td[1])),
        touchdown_time=(float(td[0]), float(td[1])),
        liftoff_angle=leg_pair(info[0, k.I_GLO : k.I_GLO + 2]),
        phases=phase,
        gait=classify(phase),
        residual=history[-1],
        y_residual=float(out[0, 0] - targets.apex_height),
        iterations=len(history) - 1,
        residual_history=tuple(history),
        eigenvalues=tuple(complex(v) for v in eig),
        energy_index=energy_index,
        stable=stable,
        crossed=bool(u[1] < 0 or u[2] < 0),
        multipliers_polished=polished,
    )


def _gait_stride(par, targets, u, stability):
    """The gait's stride (next apex, info, phase codes and count; rows of one) and, with
    ``stability``, its Spectra.row: of a passive gait in one compiled call."""
    if not (stability and passive_rows(par)[0]):
        out, info, _, _, phases, nph = _strides(par, targets, u)
        spectra = stability_of(par, targets, u) if stability else NO_SPECTRUM
        return out, info, phases, nph, spectra
    apex = np.array([[targets.apex_height, u[0], targets.froude, targets.pitch_rate]])
    out, info, _, phases, nph, polished, jac = _linearised_rows(par[None], apex, u[None, 1:], True)
    return out, info, phases, nph, _spectra(jac, par[None], apex, polished).row(0)


def classify(phases: str) -> str:
    """Gait type from the phase sequence of a stride."""
    if phases == "fl-bf-fl":
        return "pronk"
    if "bf" in phases:
        return "bound_double_stance"
    if phases.startswith("fl-b-"):
        return "bound_back_first"
    if phases.startswith("fl-f-"):
        return "bound_front_first"
    return ""


def _linearised_rows(par, apex, gtd, polish):
    """_monodromy.monodromy_rows: (next apex, info, status, phase codes, phase counts, polished,
    4 x 4 monodromy matrices) of passive rows; the matrices of the map at rtol = atol =
    MULTIPLIER_TOL, with ``polish`` one Newton step nearer its fixed point than the row
    (``polished`` True where that step was taken, False where it failed: the row's point)."""
    par, apex, gtd = (np.require(a, float, "CW") for a in (par, apex, gtd))  # one signature
    await_compiles("exact")  # a warm-up child compiling them (quadbound.jit)
    m = len(apex)
    out = np.empty((m, N_APEX))
    info = np.empty((m, k.N_INFO))
    status = np.empty(m, np.int64)
    phases = np.zeros((m, k.MAX_PHASES), np.int8)
    nph = np.zeros(m, np.int64)
    jac = np.empty((m, N_APEX, N_APEX))
    polished = np.zeros(m, np.int8)
    monodromy_rows(
        par,
        apex,
        gtd,
        RTOL,
        ATOL,
        MULTIPLIER_TOL,
        polish,
        out,
        info,
        phases,
        nph,
        status,
        jac,
        polished,
    )
    blank_failed(status, info, out, jac)
    return out, info, status, phases, nph, polished.astype(bool), jac


def apex_jacobians(par, apex, gtd, step=None):
    """4x4 Jacobians (m, 4, 4) of the apex map (y, theta, xdot, thetadot) at m rows of packed
    parameters, apex states and touchdown angles (held fixed). NaN where a stride fails.

    Exact (step None) where every row is passive: the monodromy matrix from the variational
    equations and the event jumps inside the compiled stride (``_monodromy.monodromy_rows``,
    one stride per row, at the multipliers' tolerance MULTIPLIER_TOL). With a ``step`` (or a
    row with losses or actuation): central differences of the batch map, all 8 m strides in
    one call (STABILITY_STEP by default).
    """
    if step is None and np.all(passive_rows(par)):
        return _linearised_rows(par, apex, gtd, False)[-1]
    step = STABILITY_STEP if step is None else step
    m = len(apex)
    shift = step * np.eye(4)
    trial = np.concatenate([apex[:, None] + shift, apex[:, None] - shift], axis=1)
    out, _, _, status, _, _ = map_apex(
        np.repeat(par, 8, axis=0),
        trial.reshape(-1, 4),
        np.repeat(gtd, 8, axis=0),
        rtol=RTOL,
        atol=ATOL,
    )
    out = out.reshape(m, 8, 4)
    jac = np.swapaxes(out[:, :4] - out[:, 4:], 1, 2) / (2 * step)
    jac[(status.reshape(m, 8) != k.OK).any(axis=1)] = np.nan
    return jac


def apex_jacobian(par, apex, gtd, step=None):
    """The Jacobian of apex_jacobians for one gait, or None where a stride fails."""
    jac = apex_jacobians(par[None], apex[None], np.asarray(gtd)[None], step)[0]
    return None if np.isnan(jac).any() else jac


@dataclass(frozen=True)
class Spectra:
    """The multipliers of m rows of the apex map (stability_rows).

    ``values`` (m, 4) the eigenvalues of the 4x4 Jacobians (NaN where a Jacobian failed), the
    energy one at ``energy_index`` (m,; -1 where it failed), ``stable`` (m,) whether the other
    three lie inside the unit circle. ``polished`` (m,) says where the multipliers are: 1.0 at
    the point one Newton step nearer the fixed point of the map at MULTIPLIER_TOL (the energy
    multiplier then 1 to ~1e-10), 0.0 where that step failed and they are at the row's own
    point (1 to ~2e-8 at the solver's tolerance), NaN where no polish was tried: rows with
    losses (central differences) and rows without multipliers (energy_index -1).
    """

    values: np.ndarray
    energy_index: np.ndarray
    stable: np.ndarray
    polished: np.ndarray

    def to_dict(self) -> dict:
        """The rows as lists: eigenvalues as [real, imag] pairs, polished True, False or None."""
        return {
            "values": complex_pairs(self.values),
            "energy_index": self.energy_index.tolist(),
            "stable": self.stable.tolist(),
            "polished": polished_flags(self.polished),
        }

    def row(self, e: int) -> tuple:
        """(eigenvalues, energy index, stable, polished: True, False or None) of row ``e``, as
        FixedPoint holds them; ((), -1, False, None) where it has no multipliers."""
        if self.energy_index[e] < 0:
            return NO_SPECTRUM
        p = self.polished[e]
        return (
            self.values[e],
            int(self.energy_index[e]),
            bool(self.stable[e]),
            None if math.isnan(p) else bool(p),
        )


NO_SPECTRUM = ((), -1, False, None)  # Spectra.row of a gait without multipliers


def complex_pairs(values: np.ndarray) -> list:
    """Rows of complex numbers as rows of [real, imag] pairs (JSON)."""
    return [[[v.real, v.imag] for v in row] for row in values]


def polished_flags(polished: np.ndarray) -> list:
    """Spectra.polished as True, False or None (NaN: no polish tried)."""
    return [None if math.isnan(p) else bool(p) for p in polished]


def stability_rows(par, apex, gtd) -> Spectra:
    """The Spectra of the apex-map Jacobians at m rows: eigenvalues, the energy eigenvalue's
    index, stability, and where the multipliers are (``polished``).

    Energy conservation makes grad E = (1, 0, xdot, j p^2 thetadot) a left eigenvector with
    eigenvalue 1; that mode is identified by its left eigenvector and set aside. A gait is
    stable when the other three eigenvalues lie inside the unit circle. Rows whose Jacobian
    failed: NaN eigenvalues, index -1, not stable.

    The Jacobians of passive rows are the exact monodromy matrices of the map at rtol = atol =
    MULTIPLIER_TOL, one Newton step from the row toward that map's fixed point (_monodromy.
    _polish; ``polished`` 0 where that step failed, the row's own point): the energy multiplier
    is then 1 to ~1e-10, where at the solver's tolerance the derivative of the integration
    error leaves it 1 to ~2e-8 (tests/gait/test_monodromy.py). Rows with losses:
    apex_jacobians' central differences (``polished`` NaN).
    """
    if np.all(passive_rows(par)):
        *_, polished, jac = _linearised_rows(par, apex, gtd, True)
        return _spectra(jac, par, apex, polished)
    return _spectra(apex_jacobians(par, apex, gtd), par, apex, np.full(len(apex), np.nan))


def _spectra(jac, par, apex, polished) -> Spectra:
    """stability_rows' Spectra from the Jacobians and where each was taken (``polished``:
    1/True at the polished point, 0/False at the row's, NaN not polished)."""
    m = len(apex)
    values = np.full((m, 4), complex(math.nan, math.nan))
    energy = np.full(m, -1)
    stable = np.zeros(m, bool)
    jp2 = par[:, dyn.P_J] * par[:, dyn.P_P] ** 2
    for e in np.flatnonzero(~np.isnan(jac).any(axis=(1, 2))):
        grad = np.array([1.0, 0.0, apex[e, A_XD], jp2[e] * apex[e, A_THD]])
        mode = _energy_mode(jac[e], grad)
        if mode is not None:
            values[e], energy[e] = mode
            others = np.abs(values[e])
            others[energy[e]] = -np.inf
            stable[e] = others.max() < STABLE_BELOW
    where = np.where(energy >= 0, np.asarray(polished, float), np.nan)
    return Spectra(values, energy, stable, where)


def _energy_mode(jac, grad):
    """(eigenvalues, index of the one whose unit left eigenvector lies nearest grad) of a real
    square matrix, by LAPACK's dgeev (for a 4 x 4 np.linalg.eig's checks cost ~8 times the
    decomposition); None where it fails."""
    from scipy.linalg import lapack

    wr, wi, vl, _, info = lapack.dgeev(jac, compute_vl=1, compute_vr=0)
    if info != 0:
        return None
    dots = grad @ vl  # a complex pair's vector: columns q (real part) and q + 1 (imaginary)
    align = np.abs(dots)
    for q in np.flatnonzero(wi > 0.0):
        align[q] = align[q + 1] = math.hypot(dots[q], dots[q + 1])
    return wr + 1j * wi, int(np.argmax(align))


def stability_of(par, targets, u) -> tuple:
    """stability_rows for one gait: its Spectra.row (eigenvalues, energy index, stable,
    polished), or NO_SPECTRUM."""
    apex = np.array([[targets.apex_height, u[0], targets.froude, targets.pitch_rate]])
    return stability_rows(par[None], apex, np.asarray(u[1:])[None]).row(0)


# --- several solutions and families -------------------------------------------------------------

SHAPE_PARAMETERS = ("r", "p", "j")
TARGET_PARAMETERS = ("apex_height", "froude", "pitch_rate")


def _same(u, v, tol=1e-6):
    d = (np.asarray(u) - np.asarray(v) + math.pi) % (2 * math.pi) - math.pi
    return bool(np.max(np.abs(d)) < tol)


def mirror(fp: FixedPoint) -> np.ndarray:
    """Unknowns of the mirror image of a gait: x and time reversed, front and back relabelled.

    Reversing time and reflecting x maps the robot onto itself with the legs swapped: the apex
    pitch changes sign and each leg lands at minus the other leg's liftoff angle.
    """
    return np.array([-fp.theta_apex, -fp.liftoff_angle[1], -fp.liftoff_angle[0]])
