"""The hip demand of a gait over a range of Froude numbers: the bridge from the gait to the drive.

For each Froude number the passive periodic gait of a shape is found (:func:`quadbound.find_gait`)
and its energetics with the given losses (:func:`quadbound.energetics`) give the demand per
physical hip: the constant hip torque tau* that injects the stride's losses and the peak hip speed
omega* (``Energetics.hip_torque`` and ``Energetics.hip_speed_max``). Those are the inputs of the
universal motor-load curve, eq. (46), and of the sizing, eqs. (48)-(55); Fig. 12 of the paper
draws them for a pronk (apex pitch rate 0) from Fr = 0.6 to 2.4.

A Froude number where no gait is found, or where its energetics fail, keeps NaN demand and says
why in ``status`` / ``message``. When the search from no guess fails next to a Froude number that
succeeded, the family of that neighbour is followed along the Froude number
(:func:`quadbound.gait.continue_gait`) and its solution polished by :func:`quadbound.find_gait`;
``method`` records which way each point was found.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING

import numpy as np

from quadbound.defaults import APEX_HEIGHT
from quadbound.energetics import EnergeticsError, EnergeticsStatus, Losses, energetics
from quadbound.errors import ParameterError
from quadbound.gait import GaitStatus, continue_gait, find_gait
from quadbound.model import Shape

from .. import defaults
from .factors import ScalingFactors
from .motor_load import MotorLoad, motor_load
from .sizing import gearhead_efficiency

if TYPE_CHECKING:
    import xarray

OK = str(GaitStatus.OK)
# a point's status: its gait's (GaitStatus), then why that gait has no hip demand
STATUSES = (*(str(s) for s in GaitStatus), *(str(s) for s in EnergeticsStatus if s.code != 0))
DEFAULT_FROUDE = np.linspace(0.6, 2.4, 10)
CONTINUATION_STEPS = 8  # sub-steps of the Froude continuation from a neighbour


@dataclass(frozen=True, eq=False)
class GaitDemand:
    """Hip demand per Froude number (arrays of one length, read-only).

    ``hip_torque`` tau* per physical hip (m g l0), ``hip_speed`` omega* = the peak |phidot|
    (rad / sqrt(l0/g)); NaN where ``status`` is not "ok", with the reason in ``message``.
    ``method``: how the gait was found, "direct" (find_gait from no guess), "continued" (the
    neighbour's family followed in Fr) or "" (no gait). Also per point: the gait type, its
    unknowns (theta*, gamma_b, gamma_f), stability and cost of locomotion."""

    shape: Shape
    apex_height: float
    pitch_rate: float
    losses: Losses
    froude: np.ndarray
    hip_torque: np.ndarray
    hip_speed: np.ndarray
    status: np.ndarray
    message: np.ndarray
    method: np.ndarray
    gait: np.ndarray
    theta_apex: np.ndarray
    gamma_back: np.ndarray
    gamma_front: np.ndarray
    stable: np.ndarray
    cost_of_locomotion: np.ndarray

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray):
                v.setflags(write=False)

    def __len__(self) -> int:
        return len(self.froude)

    @property
    def ok(self) -> np.ndarray:
        return self.status == OK

    def failures(self) -> list[str]:
        """One line per Froude number without a demand: ``Fr = 0.6: no gait (reason)``."""
        return [
            f"Fr = {fr:.4g}: {s} ({m})"
            for fr, s, m in zip(self.froude, self.status, self.message, strict=True)
            if s != OK
        ]

    def load(
        self,
        length_ratio,
        mass_ratio,
        reduction,
        *,
        efficiency=None,
        stages=None,
        factors: ScalingFactors | str = defaults.FACTORS,
    ) -> MotorLoad:
        """Eq. (46) terms of every Froude number for a drive: :func:`motor_load` with this demand.

        ``length_ratio`` L = l0 / s_m, ``mass_ratio`` M = m / m_m and ``reduction`` i_g broadcast
        against the Froude axis (the last one): pass e.g. ``L[:, None]`` for one row per L; both
        terms come out in the broadcast shape. The
        gearhead efficiency n_g is taken as :func:`quadbound.drive.size` takes it (``efficiency``,
        else exp(-C2 N) for ``stages`` or for the fewest stages reaching the reduction)."""
        n_g = gearhead_efficiency(reduction, efficiency=efficiency, stages=stages, factors=factors)
        load = motor_load(
            self.hip_torque, self.hip_speed, length_ratio, mass_ratio, reduction, n_g, factors
        )
        speed, torque = np.broadcast_arrays(load.speed_term, load.torque_term)
        return MotorLoad(speed_term=speed.copy(), torque_term=torque.copy())

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d["shape"] = self.shape.to_dict()
        d["losses"] = asdict(self.losses)
        for k, v in d.items():
            if isinstance(v, np.ndarray):
                d[k] = [None if isinstance(x, float) and math.isnan(x) else x for x in v.tolist()]
        return d

    def to_xarray(self) -> xarray.Dataset:
        """Dataset over ``froude``; shape, apex targets and losses as attributes."""
        import xarray as xr

        units = dict(
            hip_torque="m g l0",
            hip_speed="rad / sqrt(l0/g)",
            theta_apex="rad",
            gamma_back="rad",
            gamma_front="rad",
            cost_of_locomotion="1",
        )
        data = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray) and f.name != "froude":
                column: dict[str, str] = {"units": units[f.name]} if f.name in units else {}
                data[f.name] = ("froude", v, column)
        attrs = {
            **{k: float(v) for k, v in self.shape.to_dict().items()},
            "apex_height": self.apex_height,
            "pitch_rate": self.pitch_rate,
            **{f"losses_{k}": float(v) for k, v in asdict(self.losses).items()},
        }
        return xr.Dataset(data, coords={"froude": self.froude}, attrs=attrs)


def _froude(froude) -> np.ndarray:
    try:
        fr = np.array(froude, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"froude = {froude!r} is not a number (or array of numbers)") from None
    if fr.size == 0:
        raise ParameterError("froude is empty: give at least one Froude number")
    bad = ~(np.isfinite(fr) & (fr > 0))
    if bad.any():
        i = int(np.argmax(bad))
        raise ParameterError(f"froude = {float(fr[i])!r} (at index {i}) is invalid: it must be > 0")
    return fr


def _from_neighbour(neighbour, froude: float):
    """Follow ``neighbour``'s family in Fr to ``froude``; the polished gait or None."""
    values = np.linspace(neighbour.targets.froude, froude, CONTINUATION_STEPS + 1)[1:]
    family = continue_gait(neighbour, "froude", values)
    if len(family.values) == 0 or not math.isclose(family.values[-1], froude, abs_tol=1e-12):
        return None
    t = neighbour.targets
    fp = find_gait(neighbour.shape, t.apex_height, froude, t.pitch_rate, guess=family.unknowns[-1])
    return fp if fp.ok else None


def gait_demand(
    shape: Shape,
    froude=DEFAULT_FROUDE,
    apex_height: float = APEX_HEIGHT,
    pitch_rate: float = 0.0,
    losses: Losses | None = None,
    *,
    continuation: bool = True,
    **energetics_options,
) -> GaitDemand:
    """Hip demand (tau*, omega*) of the passive gait of ``shape`` at each Froude number.

    ``froude``: one or more Froude numbers > 0 (default 0.6 to 2.4, 10 points, as Fig. 12);
    ``apex_height`` y* and ``pitch_rate`` thetadot* the other apex targets (0: the pronk);
    ``losses`` (default: no losses, which gives zero torque) for :func:`quadbound.energetics`,
    which also receives ``energetics_options`` (swing, swing_fraction, ground). With
    ``continuation`` a Froude number that fails from no guess is retried from a neighbour that
    succeeded (see the module docstring). Failures are statuses, never exceptions; bad input
    raises :class:`quadbound.ParameterError`.
    """
    if not isinstance(shape, Shape):
        raise ParameterError(f"shape = {shape!r} is invalid: it must be a quadbound.Shape")
    fr = _froude(froude)
    losses = Losses() if losses is None else losses
    if not isinstance(losses, Losses):
        raise ParameterError(f"losses = {losses!r} is invalid: it must be a quadbound.Losses")
    n = len(fr)
    gaits: list = [find_gait(shape, apex_height, float(v), pitch_rate) for v in fr]
    method = ["direct" if g.ok else "" for g in gaits]
    if continuation:
        # sweep up then down, so a run of failures is reached from the nearest success
        for order in (range(n), range(n - 1, -1, -1)):
            prev = None
            for i in order:
                if gaits[i].ok:
                    prev = gaits[i]
                elif prev is not None:
                    fp = _from_neighbour(prev, float(fr[i]))
                    if fp is not None:
                        gaits[i], method[i], prev = fp, "continued", fp
    nan = np.full(n, np.nan)
    torque, speed, cot = nan.copy(), nan.copy(), nan.copy()
    status, message = [], []
    for i, g in enumerate(gaits):
        if not g.ok:
            status.append(g.status)
            message.append(g.message)
            continue
        try:
            e = energetics(g, losses, **energetics_options)
        except EnergeticsError as exc:
            status.append(str(exc.status))
            message.append(str(exc))
            continue
        torque[i], speed[i], cot[i] = e.hip_torque, e.hip_speed_max, e.cost_of_locomotion
        if not (math.isfinite(e.hip_torque) and math.isfinite(e.hip_speed_max)):
            status.append(str(EnergeticsStatus.HIPS_STILL))
            message.append(EnergeticsStatus.HIPS_STILL.message)
            torque[i] = speed[i] = cot[i] = math.nan
            continue
        status.append(OK)
        message.append(f"{g.gait}, {g.phases}")

    def column(attr):
        return np.array([getattr(g, attr) if g.ok else np.nan for g in gaits], dtype=float)

    return GaitDemand(
        shape=shape,
        apex_height=float(gaits[0].targets.apex_height),
        pitch_rate=float(gaits[0].targets.pitch_rate),
        losses=losses,
        froude=fr,
        hip_torque=torque,
        hip_speed=speed,
        status=np.array(status, dtype=str),
        message=np.array(message, dtype=str),
        method=np.array(method, dtype=str),
        gait=np.array([g.gait for g in gaits], dtype=str),
        theta_apex=column("theta_apex"),
        gamma_back=column("gamma_back"),
        gamma_front=column("gamma_front"),
        stable=np.array([bool(g.ok and g.stable) for g in gaits]),
        cost_of_locomotion=cot,
    )
