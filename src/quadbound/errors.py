"""Exceptions and input checks shared by every stage of the pipeline."""

from __future__ import annotations

import math
import warnings
from enum import Enum
from typing import TypeVar

E = TypeVar("E", bound=Enum)


class ParameterError(ValueError):
    """A parameter is outside its allowed range; the message names it, its value and the range."""


class NoSolution(RuntimeError):
    """The inputs are valid but what they ask for does not exist (no feasible design, no other
    family at a point): the work failed (the CLI's exit 1), not the input; the message says
    why."""


class ParameterRangeWarning(UserWarning):
    """A parameter is valid but outside the range the paper studied."""


def _as_float(name: str, value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r} is not a number") from None


def check_positive(name: str, value, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float if it is finite and > 0 (>= 0 with ``allow_zero``)."""
    x = _as_float(name, value)
    ok = math.isfinite(x) and (x >= 0 if allow_zero else x > 0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} = {value!r} is invalid: it must be finite and {bound}")
    return x


def check_finite(name: str, value) -> float:
    """``value`` as a float; ParameterError naming ``name`` unless it is a finite number."""
    x = _as_float(name, value)
    if not math.isfinite(x):
        raise ParameterError(f"{name} = {value!r} is invalid: it must be finite")
    return x


def check_interval(name: str, value, low: float, high: float, *, closed: bool = False) -> float:
    """Return ``value`` if it lies in (low, high) ([low, high] with ``closed``)."""
    x = _as_float(name, value)
    inside = (low <= x <= high) if closed else (low < x < high)
    if not (math.isfinite(x) and inside):
        left, right = "[]" if closed else "()"
        raise ParameterError(
            f"{name} = {value!r} is invalid: it must lie in {left}{low:g}, {high:g}{right}"
        )
    return x


def check_member(name: str, value, enum: type[E]) -> E:
    """``value`` as a member of ``enum`` (a member or its value); ParameterError naming the
    allowed values otherwise."""
    try:
        return enum(value)
    except ValueError:
        allowed = ", ".join(repr(m.value) for m in enum)
        raise ParameterError(
            f"{name} = {value!r} is invalid: it must be one of {allowed}"
        ) from None


def warn_outside(name: str, value: float, low: float, high: float, what: str) -> None:
    """Warn when a valid value lies outside the range studied by ``what``."""
    if not (low <= value <= high):
        warnings.warn(
            f"{name} = {value:g} lies outside {what} ({low:g} to {high:g}); "
            "results are extrapolated",
            ParameterRangeWarning,
            stacklevel=3,
        )
