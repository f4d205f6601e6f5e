"""Outcome of a stride: a status per evaluation, with the message a user reads."""

from __future__ import annotations

from ..status import code_enum
from . import _kernel as k

# the stride's codes of the one status table (quadbound/status.py): labels and messages there
StrideStatus = code_enum("StrideStatus", "stride", __name__, ok_message="stride completed")
assert all(getattr(k, s.name) == s for s in StrideStatus)  # the kernel's constants agree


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
