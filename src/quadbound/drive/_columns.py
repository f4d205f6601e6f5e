"""Column metadata and unit parsing for catalogue files.

A catalogue column is named ``<quantity>_<unit>`` (``mass_kg``, ``stall_torque_Nm``) or, for a
dimensionless quantity, just ``<quantity>`` (``reduction``, ``stages``, ``efficiency``). On import a
column may use another unit of the same dimension (``mass_g``, ``no_load_speed_rpm``,
``efficiency_pct``); it is converted to the canonical SI unit. Any other unit is refused.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field
from typing import Any

# unit suffix -> (dimension, factor to the SI unit of that dimension)
UNITS: dict[str, tuple[str, float]] = {
    "kg": ("mass", 1.0),
    "g": ("mass", 1e-3),
    "m": ("length", 1.0),
    "mm": ("length", 1e-3),
    "rad_s": ("angular_speed", 1.0),
    "rpm": ("angular_speed", math.pi / 30.0),
    "Nm": ("torque", 1.0),
    "mNm": ("torque", 1e-3),
    "V": ("voltage", 1.0),
    "ohm": ("resistance", 1.0),
    "Nm_per_A": ("torque_constant", 1.0),
    "mNm_per_A": ("torque_constant", 1e-3),
    "kg_m3": ("density", 1.0),
    "kg_m2": ("inertia", 1.0),
    "gcm2": ("inertia", 1e-7),  # 1 g cm^2 = 1e-3 kg x 1e-4 m^2
    "g_cm2": ("inertia", 1e-7),
    "": ("dimensionless", 1.0),
    "pct": ("dimensionless", 1e-2),
}

# columns a file may carry that are ignored on import (free text)
IGNORED_COLUMNS = ("notes", "comment", "title")
IGNORED_PREFIX = "x_"


@dataclass(frozen=True)
class ColumnSpec:
    """How one catalogue column is read and checked."""

    name: str  # canonical name, e.g. "mass_kg"
    base: str  # quantity part, e.g. "mass"
    unit: str  # canonical unit suffix, "" when dimensionless
    kind: str  # "float" | "int" | "str"
    required: bool  # the column must be present in the file
    nullable: bool  # a cell may be empty (read as NaN / "")
    check: str  # "positive" | "nonneg" | "fraction" | "none"
    doc: str
    choices: tuple[str, ...] = ()

    @property
    def dimension(self) -> str:
        return UNITS[self.unit][0]

    def units(self) -> list[str]:
        """Unit suffixes accepted for this column (canonical first)."""
        if self.kind == "str" or (self.unit == "" and self.check != "fraction"):
            return [""]
        same = [u for u, (dim, _) in UNITS.items() if dim == self.dimension and u != self.unit]
        return [self.unit, *same]


def col(
    doc: str,
    *,
    unit: str = "",
    kind: str = "float",
    required: bool = True,
    nullable: bool = False,
    check: str = "nonneg",
    choices: tuple[str, ...] = (),
    default: Any = MISSING,
):
    """Dataclass field carrying the column's metadata (see :class:`ColumnSpec`); ``default``
    that of an optional field (None: the column may be left out)."""
    meta = dict(
        doc=doc,
        unit=unit,
        kind=kind,
        required=required,
        nullable=nullable,
        check=check,
        choices=choices,
    )
    return field(default=default, metadata={"column": meta})


def spec_of(name: str, meta: dict) -> ColumnSpec:
    unit = meta["unit"]
    base = name[: -len(unit) - 1] if unit else name
    return ColumnSpec(name=name, base=base, **meta)


def match_column(header: str, specs: list[ColumnSpec]) -> tuple[ColumnSpec | None, float, str]:
    """Match a file header to a column spec.

    Returns ``(spec, factor, error)``: the spec and the factor converting the file's unit to the
    canonical one, or ``(None, nan, message)`` when the header names an unknown unit of a known
    quantity, or ``(None, nan, "")`` when the header is unknown altogether.
    """
    for s in specs:
        if header == s.name:
            return s, 1.0, ""
    # longest quantity prefix wins ("max_int_input_speed" before "max_int")
    for s in sorted(specs, key=lambda s: -len(s.base)):
        if s.kind == "str":
            continue
        if header == s.base or header.startswith(s.base + "_"):
            unit = header[len(s.base) + 1 :]
            if unit in s.units():
                return s, UNITS[unit][1], ""
            shown = ", ".join(repr(u) if u else "(none)" for u in s.units())
            return (
                None,
                math.nan,
                (
                    f"unknown unit {unit or '(none)'!r} in column {header!r} "
                    f"(quantity {s.base!r} accepts units {shown})"
                ),
            )
    return None, math.nan, ""
