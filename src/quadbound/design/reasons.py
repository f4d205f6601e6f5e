"""Why a (shape, drive) evaluation of the design search is infeasible: the design's codes of the
one status table (quadbound/status.py), the first failing reason counted per evaluation.

The search counts into arrays indexed by a reason's position (FEASIBLE = 0, NO_GAIT = 1, ...);
``CODES[position]`` is its code in the table (0, 501, ...), the code the shapes Dataset stores.
"""

from __future__ import annotations

from ..status import BY_VALUE, stage_codes
from .checks import GEOMETRY_REASONS

_DESIGN = stage_codes("design")  # label -> code, feasible (ok) first
CODES = tuple(_DESIGN.values())
(
    FEASIBLE,
    NO_GAIT,
    TOE_GAP,
    HIP_HEIGHT,
    HIP_ANGLE,
    PAYLOAD_NEGATIVE,
    OVER_MASS,
    OVERLOAD,
    NO_ACTIVE,
    NO_MACHINE,
) = range(len(CODES))
GEOMETRY_CODES = dict(zip(GEOMETRY_REASONS, (TOE_GAP, HIP_HEIGHT, HIP_ANGLE), strict=True))
REASONS = {i: "feasible" if code == 0 else BY_VALUE[code].message for i, code in enumerate(CODES)}
assert list(_DESIGN)[1:] == [
    "no_gait",
    *GEOMETRY_REASONS,
    "payload_negative",
    "over_mass",
    "overload",
    "no_active",
    "no_machine_gait",
]
