"""A stride law on the compiled model's whole apex state (dynamics.py's machine state, N_S):
u = sat(u* - K (s[index] - s*[index])), the saturation the planar law's (control/_law.py: the
touchdown angles clipped to ``angle_limits``, the leg-pair torque to [-torque_limit,
torque_limit]; its LQR's re-optimisation of the angles under a clipped torque is not done here).
MuJoCo's runner (machine/run.py) calls ``inputs_from_state`` at each apex with the run's state
(machine/state.py) when a law declares ``full_state``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import ParameterError
from . import _layout as lay

APEX = (1, 2, lay.NQ, lay.NQ + 2)  # (y, theta, xdot, thetadot) in the machine state


@dataclass(frozen=True, eq=False)
class FullStateLaw:
    """u = sat(u* - K (s[index] - s*[index])) on the machine state s (module docstring); inputs
    (gamma_back, gamma_front, leg-pair torque magnitude in m g l0), applied with
    ``torque_sign`` per leg as run.py's."""

    full_state: ClassVar[bool] = True

    nominal_state: np.ndarray  # s* (N_S)
    nominal_inputs: np.ndarray  # u* (3,)
    gain: np.ndarray  # K (3, len(index))
    index: tuple[int, ...]  # the state entries K acts on
    spectral_radius: float = math.nan  # the closed loop's, as its designer computed it
    torque_sign: tuple[float, float] = (1.0, -1.0)
    angle_limits: tuple[float, float] = (-math.inf, math.inf)  # rad
    torque_limit: float = math.inf  # m g l0

    def __post_init__(self) -> None:
        s = np.array(self.nominal_state, dtype=float)
        u = np.array(self.nominal_inputs, dtype=float)
        index = tuple(int(i) for i in self.index)
        k = np.array(self.gain, dtype=float)
        if s.shape != (lay.N_S,) or not np.all(np.isfinite(s)):
            raise ParameterError(
                f"nominal_state shape = {s.shape}: it must be ({lay.N_S},), "
                "finite (the machine state, robot/dynamics.py)"
            )
        if u.shape != (3,) or not np.all(np.isfinite(u)):
            raise ParameterError(
                f"nominal_inputs = {u.tolist()}: it must be 3 finite inputs "
                "(gamma_back, gamma_front, tau)"
            )
        if len(set(index)) != len(index) or not all(0 <= i < lay.N_S for i in index):
            raise ParameterError(
                f"index = {index}: its entries must be distinct, in [0, {lay.N_S})"
            )
        if k.shape != (3, len(index)) or not np.all(np.isfinite(k)):
            raise ParameterError(
                f"gain shape = {k.shape}: it must be (3, {len(index)}) (3 "
                "inputs by the index's entries), finite"
            )
        lo, hi = (float(a) for a in self.angle_limits)
        if not lo < hi:
            raise ParameterError(
                f"angle_limits = {self.angle_limits!r}: it must be (low, high) with low < high, rad"
            )
        if not float(self.torque_limit) > 0.0:
            raise ParameterError(f"torque_limit = {self.torque_limit!r}: it must be > 0")
        for name, value in (("nominal_state", s), ("nominal_inputs", u), ("gain", k)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "index", index)
        object.__setattr__(self, "angle_limits", (lo, hi))

    @property
    def nominal_apex(self) -> np.ndarray:
        """(y, theta, xdot, thetadot) of the nominal state."""
        return self.nominal_state[list(APEX)].copy()

    def inputs_from_state(self, s) -> np.ndarray:
        """The saturated inputs at the machine state ``s`` (N_S)."""
        s = np.asarray(s, dtype=float)
        if s.shape != (lay.N_S,):
            raise ValueError(f"state shape = {s.shape}: it must be ({lay.N_S},)")
        idx = list(self.index)
        u = self.nominal_inputs - self.gain @ (s[idx] - self.nominal_state[idx])
        lo, hi = self.angle_limits
        lim = float(self.torque_limit)
        return np.clip(u, [lo, lo, -lim], [hi, hi, lim])

    def to_dict(self) -> dict:
        """The law's fields as lists and numbers."""
        return {
            "nominal_state": self.nominal_state.tolist(),
            "nominal_inputs": self.nominal_inputs.tolist(),
            "gain": self.gain.tolist(),
            "index": list(self.index),
            "spectral_radius": self.spectral_radius,
            "torque_sign": list(self.torque_sign),
            "angle_limits": list(self.angle_limits),
            "torque_limit": self.torque_limit,
        }


__all__ = ["APEX", "FullStateLaw"]
