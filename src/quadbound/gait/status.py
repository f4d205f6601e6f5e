"""Outcome of a stride: a status per evaluation, with the message a user reads."""

from __future__ import annotations

from enum import IntEnum

from . import _kernel as k


class StrideStatus(IntEnum):
    OK = k.OK
    INVALID_INPUT = k.INVALID_INPUT
    BAD_ANGLE = k.BAD_ANGLE
    APEX_BELOW_TOUCHDOWN = k.APEX_BELOW_TOUCHDOWN
    HIP_GROUND = k.HIP_GROUND
    LEG_COLLAPSED = k.LEG_COLLAPSED
    TOUCHDOWN_EXTENDING = k.TOUCHDOWN_EXTENDING
    NO_APEX = k.NO_APEX
    TOO_MANY_PHASES = k.TOO_MANY_PHASES
    TIMEOUT = k.TIMEOUT
    STEP_TOO_SMALL = k.STEP_TOO_SMALL
    RECORD_FULL = k.RECORD_FULL

    @property
    def message(self) -> str:
        return _MESSAGES[self]

    @property
    def label(self) -> str:
        return self.name.lower()


_MESSAGES = {
    StrideStatus.OK: "stride completed",
    StrideStatus.INVALID_INPUT: "an input is NaN or infinite",
    StrideStatus.BAD_ANGLE: "a touchdown angle is at or beyond 90 degrees from the vertical",
    StrideStatus.APEX_BELOW_TOUCHDOWN: "the apex is at or below a leg's touchdown height",
    StrideStatus.HIP_GROUND: "the body hit the ground (a hip reached ground level)",
    StrideStatus.LEG_COLLAPSED: "a leg compressed to zero length",
    StrideStatus.TOUCHDOWN_EXTENDING: "a leg touched down while extending and cannot bear load",
    StrideStatus.NO_APEX: "the robot falls after the last liftoff: no flight apex",
    StrideStatus.TOO_MANY_PHASES: "too many phases in one stride",
    StrideStatus.TIMEOUT: "a phase lasted too long (the robot does not lift off or land)",
    StrideStatus.STEP_TOO_SMALL: "the integrator step size underflowed",
    StrideStatus.RECORD_FULL: "the trajectory buffer is full",
}

PHASE_CODES = {k.FLIGHT: "fl", k.BACK_STANCE: "b", k.FRONT_STANCE: "f", k.DOUBLE_STANCE: "bf"}
PHASE_NAMES = {
    k.FLIGHT: "flight",
    k.BACK_STANCE: "back stance",
    k.FRONT_STANCE: "front stance",
    k.DOUBLE_STANCE: "double stance",
}


def phase_string(codes, count: int) -> str:
    """'fl-b-bf-f-fl' from the first ``count`` phase codes."""
    return "-".join(PHASE_CODES[int(c)] for c in codes[:count])
