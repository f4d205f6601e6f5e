"""Outcome of a stride: a status per evaluation, with the message a user reads; and the status
field of the results whose status is a text enum of the table (WithStatus)."""

from __future__ import annotations

from ..errors import check_member
from ..status import CodedStatus, TextStatus, of_stage
from . import _kernel as k


# the stride's codes of the one status table (quadbound/status.py): labels and messages there
@of_stage("stride", ok_message="stride completed")
class StrideStatus(CodedStatus):
    """The stride stage's status codes (quadbound/status.py); ``.message`` says each."""

    OK = 0
    INVALID_INPUT = 1
    BAD_ANGLE = 2
    APEX_BELOW_TOUCHDOWN = 3
    HIP_GROUND = 4
    LEG_COLLAPSED = 5
    TOUCHDOWN_EXTENDING = 6
    NO_APEX = 7
    TOO_MANY_PHASES = 8
    TIMEOUT = 9
    STEP_TOO_SMALL = 10
    RECORD_FULL = 11


assert all(getattr(k, s.name) == s for s in StrideStatus)  # the kernel's constants agree


class WithStatus:
    """A result whose ``status`` is a member of its text enum ``STATUS`` (generated from the
    status table), given as the member or its text; ``ok`` when it is the enum's OK."""

    STATUS: type[TextStatus]  # the result's text enum (quadbound/status.py)
    status: TextStatus

    def __post_init__(self):
        object.__setattr__(self, "status", check_member("status", self.status, self.STATUS))

    @property
    def ok(self) -> bool:
        return self.status == self.STATUS["OK"]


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
