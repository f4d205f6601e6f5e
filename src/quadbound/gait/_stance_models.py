"""The passive and the general model as the one stance loop (_stance.py) takes them.

A model is a StanceModel of compiled functions with one signature each (below); numba compiles
the loop once per model (its type names the functions, no run-time value), so that the passive
stride, the solver's, compiles none of the general model's step. The passive model (body
state only, no losses or actuation) takes the unrolled generated step (_dop853_passive.py);
the general one any state size n (_dop853_general.py).

- ``rhs(s, f, n, par, contact, toe, c0, s0)``: f[0] = the derivative at s (a stance's start);
- ``step(s, f, h, n, par, contact, toe, K, ynew, ytmp, c0, s0, rtol, atol)``: one step of size
  h into ynew, stages in K; (error norm, cos and sin of the pitch of ynew);
- ``dense(s, ynew, h, n, par, contact, toe, K, F, ytmp, c0, s0)``: the step's dense output F;
- ``leg``: a leg's liftoff value and length in stance (_events.py);
- ``state_at(s, F, x, n, c0, s0, ytmp)``: into ytmp the entries of the state at fraction x of
  the step that the events need; cos and sin of its pitch.

``c0, s0`` are cos and sin of s[TH].
"""

from __future__ import annotations

import math

from numba import njit, typeof, types
from numba.core.imputils import lower_constant
from numba.core.typing.templates import AttributeTemplate
from numba.extending import (
    infer_getattr,
    lower_getattr_generic,
    models,
    register_model,
    typeof_impl,
)

from ..model.dynamics import passive_rhs
from ..model.layout import N_POSITION, TH
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF
from ._dop853_dense import passive_dense
from ._dop853_general import general_dense, general_first_rhs, general_step, interpolate
from ._dop853_passive import passive_step
from ._events import general_leg, passive_leg
from ._trig import rotate as _rotate


class StanceModel:
    """A model's stance functions, by name; compiled code sees it as a StanceModelType."""

    def __init__(self, name, **functions):
        self.name = name
        self.functions = functions
        _MODELS[name] = self


_MODELS: dict[str, StanceModel] = {}


class StanceModelType(types.Dummy):
    """A model known at compile time only: no run-time value (no object address in the code,
    which numba could not cache), its functions resolved by type."""

    def __init__(self, model):
        self.model = model
        super().__init__(name=f"StanceModel({model})")


register_model(StanceModelType)(models.OpaqueModel)


@typeof_impl.register(StanceModel)
def _typeof_model(val, c):
    return StanceModelType(val.name)


@lower_constant(StanceModelType)
def _model_constant(context, builder, ty, pyval):
    return context.get_dummy_value()


@infer_getattr
class _ModelFunctions(AttributeTemplate):
    key = StanceModelType

    def generic_resolve(self, ty, attr):
        return typeof(_MODELS[ty.model].functions[attr])


@lower_getattr_generic(StanceModelType)
def _model_function(context, builder, ty, val, attr):
    """The functions are called by their type: their value is a placeholder."""
    return context.get_constant_null(typeof(_MODELS[ty.model].functions[attr]))


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _passive_first_rhs(s, f, n, par, contact, toe, c0, s0):
    passive_rhs(s, f, 0, par, contact, toe, c0, s0)


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _passive_step(s, f, h, n, par, contact, toe, K, ynew, ytmp, c0, s0, rtol, atol):
    return passive_step(
        s, f, h, par, contact[0], contact[1], toe[0], toe[1], c0, s0, K, ynew, rtol, atol
    )


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _passive_dense(s, ynew, h, n, par, contact, toe, K, F, ytmp, c0, s0):
    passive_dense(s, ynew, h, par, contact[0], contact[1], toe[0], toe[1], c0, s0, K, F)


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _passive_state_at(s, F, x, n, c0, s0, ytmp):
    """The passive events depend on positions only: only those are interpolated."""
    interpolate(s, F, x, N_POSITION, ytmp)
    return _rotate(c0, s0, s[TH], ytmp[TH] - s[TH])


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _general_state_at(s, F, x, n, c0, s0, ytmp):
    interpolate(s, F, x, n, ytmp)
    return math.cos(ytmp[TH]), math.sin(ytmp[TH])


PASSIVE = StanceModel(
    "passive",
    rhs=_passive_first_rhs,
    step=_passive_step,
    dense=_passive_dense,
    leg=passive_leg,
    state_at=_passive_state_at,
)
GENERAL = StanceModel(
    "general",
    rhs=general_first_rhs,
    step=general_step,
    dense=general_dense,
    leg=general_leg,
    state_at=_general_state_at,
)
