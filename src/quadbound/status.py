"""One table of status codes for every stage: the stride, the gait solver, the energetics, the
sweep. Each stage has its own range of codes, so a code names its stage and its meaning wherever
it turns up (a stride's status, a solver outcome, an energetics row, a sweep store):

    ===========  =========  ==========================================================
    stage        codes      what reports them
    ===========  =========  ==========================================================
    (all)        0          OK: the stage succeeded
    stride       1-99       the compiled stride kernel (gait/_kernel.py, StrideStatus)
    solver       100-199    the compiled gait solver's outcome (gait/_solver.py)
    energetics   200-299    the energetics of a recorded stride (energetics/)
    sweep        300-399    the sweep's own verdicts at a grid point (study/evaluate.py)
    family       400-499    the end of a gait family's continuation (gait/_arclength.py)
    design       500-599    why a (shape, drive) evaluation of the design is infeasible
    gait         600-699    a passive gait's outcome (gait/fixedpoint.py, GaitStatus)
    active       700-799    an active gait's outcome (energetics/_active.py, ActiveStatus)
    control      800-899    a stride law's outcome (control/_law.py, ControlStatus)
    ===========  =========  ==========================================================

Each code has a label (a Python name, lower case) and the message a user reads. The compiled
code's constants and the sweep's status meanings are generated from ``CODES``; the status
enums, written out so that a type checker sees their members, are checked against it at import
(:func:`of_stage`): the stride's IntEnum (StrideStatus), and the text enums of the gait results
(GaitStatus, ActiveStatus) and of the stride law (ControlStatus), whose values are the labels
in words ("ok", "no gait", "not converged": what a result's ``status`` and the JSON outputs
say) and whose ``code`` is the table's number. This module imports nothing compiled (the study
imports it without loading the solver).

Sweep stores record the meanings of their codes in the status variable's attrs (``flag_values``,
``flag_meanings``); stores written before this table (their identity lacks ``status_codes``)
used other numbers (1-6 the solver's outcomes, 7 no stance, 8 the stride at the solution failed,
9 a crossed-leg solution): they stay readable, as their attrs still give their own meanings
(:func:`meanings_of`), but a sweep refuses to resume one (the identity differs).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum, StrEnum
from typing import TypeVar

SCHEME = 2  # the status_codes of a sweep store's identity (stores without it: the old codes)


@dataclass(frozen=True)
class Code:
    value: int
    stage: str
    label: str
    message: str


OK = 0

STAGES = {
    "stride": range(1, 100),
    "solver": range(100, 200),
    "energetics": range(200, 300),
    "sweep": range(300, 400),
    "family": range(400, 500),
    "design": range(500, 600),
    "gait": range(600, 700),
    "active": range(700, 800),
    "control": range(800, 900),
}

CODES: tuple[Code, ...] = (
    Code(OK, "all", "ok", "ok"),
    # --- stride (gait/_kernel.py) -----------------------------------------------------------
    Code(1, "stride", "invalid_input", "an input is NaN or infinite"),
    Code(
        2,
        "stride",
        "bad_angle",
        "a touchdown angle is at or beyond 90 degrees from the vertical",
    ),
    Code(3, "stride", "apex_below_touchdown", "the apex is at or below a leg's touchdown height"),
    Code(4, "stride", "hip_ground", "the body hit the ground (a hip reached ground level)"),
    Code(5, "stride", "leg_collapsed", "a leg compressed to zero length"),
    Code(
        6,
        "stride",
        "touchdown_extending",
        "a leg touched down while extending and cannot bear load",
    ),
    Code(7, "stride", "no_apex", "the robot falls after the last liftoff: no flight apex"),
    Code(8, "stride", "too_many_phases", "too many phases in one stride"),
    Code(
        9,
        "stride",
        "timeout",
        "a phase lasted too long (the robot does not lift off or land)",
    ),
    Code(10, "stride", "step_too_small", "the integrator step size underflowed"),
    Code(11, "stride", "record_full", "the trajectory buffer is full"),
    # --- solver (gait/_solver.py; converged is OK) -------------------------------------------
    Code(101, "solver", "no_pronk", "no pronk at this apex height and speed to start from"),
    Code(102, "solver", "start_fails", "the stride from the start fails"),
    Code(103, "solver", "singular", "singular Jacobian (a fold of the gait family?)"),
    Code(104, "solver", "no_decrease", "the line search found no decrease of the residual"),
    Code(105, "solver", "too_many", "too many iterations"),
    Code(
        106,
        "solver",
        "continuation_stopped",
        "continuation in pitch rate from the pronk stopped",
    ),
    # --- energetics (energetics/) ------------------------------------------------------------
    Code(201, "energetics", "loss_stride", "the recorded stride with losses failed"),
    Code(202, "energetics", "no_stance", "a leg never touches the ground: no stance"),
    Code(
        203,
        "energetics",
        "hips_still",
        "the hip demand is not finite: the hips do not rotate in stance",
    ),
    # --- sweep (study/evaluate.py) -----------------------------------------------------------
    Code(
        301,
        "sweep",
        "no_energetics",
        "gait found, but a leg never touches the ground, so it has no energetics: gait outputs "
        "kept, loss, cost and hip outputs NaN",
    ),
    Code(
        302,
        "sweep",
        "stride_failed",
        "the solver converged but the (recorded) stride at its solution failed",
    ),
    Code(
        303,
        "sweep",
        "crossed",
        "no gait on the pronk-connected family: the cold start converged to a crossed-leg "
        "solution (a toe behind its hip at touchdown), another family",
    ),
    # --- family (gait/_arclength.py; the range's end reached is OK) -------------------------
    Code(
        401,
        "family",
        "step_too_small",
        "the family's continuation stopped: the arclength step fell below its minimum",
    ),
    Code(402, "family", "max_points", "the family's continuation reached its point limit"),
    Code(
        403, "family", "start_fails", "the family's start is not a gait (the corrector fails there)"
    ),
    Code(404, "family", "stride_fails", "a stride of the corrector failed"),
    Code(405, "family", "not_converged", "the corrector did not converge"),
    Code(406, "family", "turned", "the family turned back at a fold"),
    # --- design (design/reasons.py; OK is a feasible evaluation) -----------------------------
    Code(501, "design", "no_gait", "no passive gait at this shape and gait target"),
    Code(
        502,
        "design",
        "toe_gap",
        "toes too close: the front and back toes come nearer than the toe clearance",
    ),
    Code(
        503,
        "design",
        "hip_height",
        "body too low: a hip comes nearer the ground than the body clearance",
    ),
    Code(504, "design", "hip_angle", "hip out of range: a leg swings beyond the hip range"),
    Code(
        505,
        "design",
        "payload_negative",
        "negative payload: the four drives outweigh the robot the limits allow",
    ),
    Code(
        506,
        "design",
        "over_mass",
        "over the target mass: the gearhead speed limit (eq. 51) needs legs so long that the "
        "density law makes the robot heavier than the target",
    ),
    Code(
        507,
        "design",
        "overload",
        "motor overload: the load point lies above the universal motor line (eq. 46)",
    ),
    Code(
        508,
        "design",
        "no_active",
        "no active gait: constant hip torques cannot keep this passive gait running (counted "
        "only at the shapes tried, best first)",
    ),
    Code(
        509,
        "design",
        "no_machine_gait",
        "no machine gait: the machine model (legs with mass, the rotors, the swing servo) has no "
        "periodic bound at this shape (counted only at the shapes evaluated on it, best first)",
    ),
    # --- gait (gait/fixedpoint.py; a converged gait is OK) ---------------------------------
    Code(601, "gait", "no_gait", "no gait found: the solver could not start or failed at once"),
    Code(602, "gait", "not_converged", "the solver iterated but did not converge to a gait"),
    # --- active (energetics/_active.py; a converged active gait is OK) ----------------------
    Code(
        701,
        "active",
        "not_converged",
        "no active gait: Newton on the orbit with constant hip torques did not converge",
    ),
    # --- control (control/_law.py; a law whose closed loop is stable is OK) -----------------
    Code(
        801,
        "control",
        "not_stabilisable",
        "a multiplier on or outside the unit circle cannot be steered by the inputs",
    ),
    Code(802, "control", "not_stabilised", "the law found does not make the closed loop stable"),
    Code(803, "control", "no_gait", "no stride law: the design has no gait"),
    Code(804, "control", "law_failed", "the stride law could not be built"),
)

BY_VALUE = {c.value: c for c in CODES}


def stage_codes(stage: str) -> dict[str, int]:
    """label -> value of a stage's codes, OK first."""
    return {"ok": OK, **{c.label: c.value for c in CODES if c.stage == stage}}


class _Coded:
    """``label`` and ``message`` of a status enum's member from the table, by its ``code``."""

    @property
    def code(self) -> int:
        raise NotImplementedError

    @property
    def label(self) -> str:
        return BY_VALUE[self.code].label

    @property
    def message(self) -> str:
        if self.code == OK and type(self).__name__ in _OK_MESSAGES:
            return _OK_MESSAGES[type(self).__name__]
        return BY_VALUE[self.code].message


class CodedStatus(_Coded, IntEnum):
    """The base of the integer status enums: the value is the table's code."""

    @property
    def code(self) -> int:
        return int(self)


class TextStatus(_Coded, StrEnum):
    """The base of the text status enums: the value is the label in words ("no gait")."""

    @property
    def code(self) -> int:
        return stage_codes(_STAGE_OF[type(self).__name__])[self.value.replace(" ", "_")]


_OK_MESSAGES: dict[str, str] = {}  # enum name -> the message of its OK
_STAGE_OF: dict[str, str] = {}  # text enum name -> its stage

S = TypeVar("S", bound=type[CodedStatus] | type[TextStatus])


def table_members(base: type, stage: str) -> list[tuple[str, int | str]]:
    """(name, value) of the members a status enum of ``stage`` has, OK first: the upper-case
    labels; the code (a CodedStatus) or the label in words (a TextStatus)."""
    codes = stage_codes(stage).items()
    if issubclass(base, CodedStatus):
        return [(label.upper(), value) for label, value in codes]
    return [(label.upper(), label.replace("_", " ")) for label, _ in codes]


def of_stage(stage: str, ok_message: str = "") -> Callable[[S], S]:
    """Class decorator of a status enum: its members must be exactly ``stage``'s codes of the
    table, in its order (a TypeError at import names the difference); ``ok_message`` is the
    message of its OK (else the table's "ok")."""

    def check(enum: S) -> S:
        members = [(m.name, m.value) for m in enum]
        expected = table_members(enum, stage)
        if members != expected:
            raise TypeError(
                f"{enum.__name__}'s members {members} are not the status table's {stage!r} "
                f"codes {expected}"
            )
        _STAGE_OF[enum.__name__] = stage
        if ok_message:
            _OK_MESSAGES[enum.__name__] = ok_message
        return enum

    return check


def message(code: int) -> str:
    """The message of a status code of the table (any stage)."""
    return BY_VALUE[int(code)].message


def label(code: int) -> str:
    """The short label of a status code of the table (any stage)."""
    return BY_VALUE[int(code)].label


def meanings_of(attrs: dict) -> dict[int, str]:
    """code -> meaning of a sweep store's status variable, from its attrs (any scheme)."""
    return dict(zip(attrs.get("flag_values", ()), attrs.get("flag_meanings", ()), strict=True))


# the codes of the sweep's status before SCHEME 2 (stores without ``status_codes``), new -> old
OLD_SWEEP_CODES = {
    OK: 0,
    **{101 + q: 1 + q for q in range(6)},
    301: 7,
    302: 8,
    303: 9,
}
