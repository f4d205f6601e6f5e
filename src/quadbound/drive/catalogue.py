"""Motor, gearhead, actuator and body-size catalogues as frozen tables of numpy arrays.

Every catalogue is a frozen dataclass whose fields are equal-length, read-only numpy arrays, one
per CSV column; the field's metadata says its unit and how it is checked. Catalogues shipped with
the package live in ``drive/data`` (built by ``python -m quadbound.drive.build_catalogue`` from
``../shared/data``; see ``drive/data/PROVENANCE.md``). A user's catalogue with the same columns is
read with :func:`load_motors`, :func:`load_gearheads`, ... A bad file raises
:class:`CatalogueError` naming the line and column of every problem; nothing is half-loaded.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cache, cached_property
from pathlib import Path
from typing import ClassVar

import numpy as np

from ._columns import col
from ._table import Problem, _Catalogue

DATA_DIR = Path(__file__).with_name("data")
# ------------------------------------------------------------------------------------------------
# the catalogues
# ------------------------------------------------------------------------------------------------
_SIZE_SOURCES = ("volume", "mass_density", "given")
ID_KINDS = ("part_number", "designation", "type_code", "none")
_ORDER_CODE_DOC = (
    "what to order the row by: the maxon part number, the manufacturer's type code or a "
    "designation (series, size, ratio, version) for a configurable product; empty: the id"
)
_ID_KIND_DOC = (
    "part_number (a real maxon order number) | designation (built from the product's data, for "
    "a configurator or a distributor's search) | type_code (the maker's own type designation) | "
    "none (not identifiable: kept for fits and counts, never recommended); empty: not stated, "
    "the id is taken as the order code"
)


def cylinder_size(diameter: float, length: float) -> float:
    """The characteristic length of a cylinder: the cube root of its volume pi r^2 l."""
    return math.cbrt(math.pi * (diameter / 2) ** 2 * length)


def _order_col():
    return col(_ORDER_CODE_DOC, kind="str", required=False, nullable=True, default=None)


def _kind_col():
    return col(
        _ID_KIND_DOC, kind="str", required=False, nullable=True, choices=ID_KINDS, default=None
    )


class _Orderable:
    """Rows a buyer can order: ``orderable`` and ``order_codes`` (the id where none is given)."""

    id: np.ndarray  # the columns of the catalogues that take this in
    order_code: np.ndarray
    id_kind: np.ndarray

    @property
    def orderable(self) -> np.ndarray:
        return self.id_kind != "none"

    @cached_property  # (a catalogue is read once and never changed: each row's lookup reads it)
    def order_codes(self) -> np.ndarray:
        return np.where(self.order_code == "", self.id, self.order_code)


@dataclass(frozen=True, eq=False)
class MotorCatalogue(_Orderable, _Catalogue):
    """Electric motors. ``size_m`` is the characteristic length s_m (Table 2): the cube root of the
    volume pi r^2 l where the length is known (``size_source = "volume"``), else
    cbrt(mass / rho_m) with the equivalent density ``size_density_kg_m3`` (``"mass_density"``).
    ``order_code`` and ``id_kind`` say what to order (``orderable``, ``order_codes``)."""

    kind: ClassVar[str] = "motor"

    @cached_property
    def sensorless(self) -> np.ndarray:
        """Motors without position sensing (no Hall sensors, no encoder): the catalogue's
        description (``source``, ``order_code``) says "sensorless". A hip servo needs the
        rotor's position from standstill, so the design leaves these out unless asked."""
        text = np.char.lower(np.char.add(self.source.astype(str), self.order_codes.astype(str)))
        return np.char.find(text, "sensorless") >= 0

    id: np.ndarray = col("unique motor identifier (the part number where there is one)", kind="str")
    manufacturer: np.ndarray = col("manufacturer", kind="str", required=False, nullable=True)
    series: np.ndarray = col("product series", kind="str", required=False, nullable=True)
    mass_kg: np.ndarray = col("motor mass m_m", unit="kg", check="positive")
    diameter_m: np.ndarray = col(
        "outer diameter", unit="m", required=False, nullable=True, check="positive"
    )
    length_m: np.ndarray = col(
        "body length (without shaft)", unit="m", required=False, nullable=True, check="positive"
    )
    size_m: np.ndarray = col(
        "characteristic length s_m", unit="m", required=False, nullable=True, check="positive"
    )
    size_source: np.ndarray = col(
        "how s_m was obtained", kind="str", required=False, nullable=True, choices=_SIZE_SOURCES
    )
    size_density_kg_m3: np.ndarray = col(
        "equivalent density used for s_m when size_source = mass_density",
        unit="kg_m3",
        required=False,
        nullable=True,
        check="positive",
    )
    no_load_speed_rad_s: np.ndarray = col("no-load speed omega_o", unit="rad_s", check="positive")
    stall_torque_Nm: np.ndarray = col("stall torque tau_stall", unit="Nm", check="positive")
    max_cont_torque_Nm: np.ndarray = col(
        "max continuous torque tau_max", unit="Nm", required=False, nullable=True, check="positive"
    )
    max_speed_rad_s: np.ndarray = col(
        "max permissible speed", unit="rad_s", required=False, nullable=True, check="positive"
    )
    nominal_voltage_V: np.ndarray = col(
        "nominal voltage", unit="V", required=False, nullable=True, check="positive"
    )
    torque_constant_Nm_per_A: np.ndarray = col(
        "torque constant", unit="Nm_per_A", required=False, nullable=True, check="positive"
    )
    terminal_resistance_ohm: np.ndarray = col(
        "terminal resistance", unit="ohm", required=False, nullable=True, check="positive"
    )
    source: np.ndarray = col("provenance of the row", kind="str", required=False, nullable=True)
    order_code: np.ndarray = _order_col()
    id_kind: np.ndarray = _kind_col()
    rotor_inertia_kg_m2: np.ndarray = col(
        "rotor inertia (datasheet)",
        unit="kg_m2",
        required=False,
        nullable=True,
        check="positive",
        default=None,
    )

    @classmethod
    def _derive(cls, cols, lines, problems):
        density = motor_density_used()
        for i, line in enumerate(lines):
            size, how = cols["size_m"][i], cols["size_source"][i]
            rho = cols["size_density_kg_m3"][i]
            d, length, m = cols["diameter_m"][i], cols["length_m"][i], cols["mass_kg"][i]
            volume_known = math.isfinite(d) and math.isfinite(length)
            if math.isfinite(size):
                if not how:
                    cols["size_source"][i] = "given"
                elif how == "volume" and not volume_known:
                    problems.append(
                        Problem(line, "size_source", "'volume' needs diameter_m and length_m")
                    )
                elif how == "mass_density" and not math.isfinite(rho):
                    problems.append(
                        Problem(line, "size_density_kg_m3", "needed with size_source mass_density")
                    )
            elif volume_known:
                cols["size_m"][i] = cylinder_size(d, length)
                cols["size_source"][i] = "volume"
            else:
                rho = rho if math.isfinite(rho) else density
                cols["size_m"][i] = math.cbrt(m / rho)
                cols["size_source"][i] = "mass_density"
                cols["size_density_kg_m3"][i] = rho


@dataclass(frozen=True, eq=False)
class GearheadCatalogue(_Orderable, _Catalogue):
    """Gearheads; speeds and torques are the catalogue's continuous ratings, efficiency a fraction.
    ``size_m`` is the cube root of the gearhead volume pi r^2 L1."""

    kind: ClassVar[str] = "gearhead"

    id: np.ndarray = col(
        "unique gearhead identifier (the part number where there is one)", kind="str"
    )
    manufacturer: np.ndarray = col("manufacturer", kind="str", required=False, nullable=True)
    series: np.ndarray = col("product series", kind="str", required=False, nullable=True)
    gear_type: np.ndarray = col(
        "GP/GPX planetary, GS spur, KD ...", kind="str", required=False, nullable=True
    )
    version: np.ndarray = col("product version", kind="str", required=False, nullable=True)
    diameter_m: np.ndarray = col("outer diameter", unit="m", check="positive")
    length_m: np.ndarray = col("length L1", unit="m", check="positive")
    size_m: np.ndarray = col(
        "characteristic length cbrt(pi r^2 L1)",
        unit="m",
        required=False,
        nullable=True,
        check="positive",
    )
    mass_kg: np.ndarray = col("gearhead mass m_g", unit="kg", check="positive")
    reduction: np.ndarray = col("absolute reduction ratio g_p", check="positive")
    reduction_nominal: np.ndarray = col(
        "nominal reduction ratio", required=False, nullable=True, check="positive"
    )
    stages: np.ndarray = col("number of stages N", kind="int", check="positive")
    efficiency: np.ndarray = col("max efficiency n_g (fraction)", check="fraction")
    max_cont_torque_Nm: np.ndarray = col(
        "max continuous output torque", unit="Nm", check="positive"
    )
    max_int_torque_Nm: np.ndarray = col(
        "max intermittent output torque",
        unit="Nm",
        required=False,
        nullable=True,
        check="positive",
    )
    max_input_speed_rad_s: np.ndarray = col(
        "max continuous input speed", unit="rad_s", check="positive"
    )
    max_int_input_speed_rad_s: np.ndarray = col(
        "max intermittent input speed",
        unit="rad_s",
        required=False,
        nullable=True,
        check="positive",
    )
    source: np.ndarray = col("provenance of the row", kind="str", required=False, nullable=True)
    order_code: np.ndarray = _order_col()
    id_kind: np.ndarray = _kind_col()

    @classmethod
    def _derive(cls, cols, lines, problems):
        for i in range(len(lines)):
            if not math.isfinite(cols["size_m"][i]):
                d, length = cols["diameter_m"][i], cols["length_m"][i]
                cols["size_m"][i] = cylinder_size(d, length)


@dataclass(frozen=True, eq=False)
class ActuatorCatalogue(_Catalogue):
    """Integrated quadruped actuators (motor + gear); sparse, for reference. ``output_*`` values are
    at the joint, ``motor_*`` values at the motor side, as the sources state."""

    kind: ClassVar[str] = "actuator"

    id: np.ndarray = col("actuator name", kind="str")
    manufacturer: np.ndarray = col("manufacturer", kind="str", required=False, nullable=True)
    mass_kg: np.ndarray = col("mass", unit="kg", required=False, nullable=True, check="positive")
    diameter_m: np.ndarray = col(
        "outer diameter", unit="m", required=False, nullable=True, check="positive"
    )
    length_m: np.ndarray = col("length", unit="m", required=False, nullable=True, check="positive")
    reduction: np.ndarray = col("gear ratio", required=False, nullable=True, check="positive")
    output_peak_torque_Nm: np.ndarray = col(
        "peak joint torque", unit="Nm", required=False, nullable=True, check="positive"
    )
    output_cont_torque_Nm: np.ndarray = col(
        "continuous joint torque", unit="Nm", required=False, nullable=True, check="positive"
    )
    output_max_speed_rad_s: np.ndarray = col(
        "max joint speed", unit="rad_s", required=False, nullable=True, check="positive"
    )
    motor_peak_torque_Nm: np.ndarray = col(
        "peak motor-side torque", unit="Nm", required=False, nullable=True, check="positive"
    )
    motor_no_load_speed_rad_s: np.ndarray = col(
        "motor-side no-load speed", unit="rad_s", required=False, nullable=True, check="positive"
    )
    torque_constant_Nm_per_A: np.ndarray = col(
        "torque constant (motor side)",
        unit="Nm_per_A",
        required=False,
        nullable=True,
        check="positive",
    )
    terminal_resistance_ohm: np.ndarray = col(
        "winding resistance", unit="ohm", required=False, nullable=True, check="positive"
    )
    nominal_voltage_V: np.ndarray = col(
        "supply voltage", unit="V", required=False, nullable=True, check="positive"
    )
    confidence: np.ndarray = col(
        "confidence of the source", kind="str", required=False, nullable=True
    )
    source: np.ndarray = col("provenance of the row", kind="str", required=False, nullable=True)


@dataclass(frozen=True, eq=False)
class BodyCatalogue(_Catalogue):
    """Body mass and leg length of animals and legged robots (Fig. 13)."""

    kind: ClassVar[str] = "body"

    id: np.ndarray = col("animal or robot", kind="str")
    group: np.ndarray = col("animal | robot", kind="str", choices=("animal", "robot"))
    mass_kg: np.ndarray = col("body mass", unit="kg", check="positive")
    leg_length_m: np.ndarray = col("leg length l0", unit="m", check="positive")
    leg_length_definition: np.ndarray = col(
        "what the leg length is", kind="str", required=False, nullable=True
    )
    confidence: np.ndarray = col(
        "confidence of the source", kind="str", required=False, nullable=True
    )
    source: np.ndarray = col("provenance of the row", kind="str", required=False, nullable=True)


# ------------------------------------------------------------------------------------------------
# loaders
# ------------------------------------------------------------------------------------------------
@cache
def _build_info() -> dict:
    path = DATA_DIR / "build_info.json"
    return json.loads(path.read_text()) if path.exists() else {}


def motor_density_used() -> float:
    """Equivalent density (kg/m^3) used to size motors whose length is unknown: the log-space fit
    of m / s_m^3 over the shipped motors of known volume (see PROVENANCE.md); the paper's 5282 if
    the catalogue has not been built."""
    return float(_build_info().get("motor_density_kg_m3", 5282.0))


def load_motors(path: str | Path | None = None) -> MotorCatalogue:
    """The shipped motor catalogue, or a user's file with the same columns."""
    return _shipped(MotorCatalogue, "motors.csv") if path is None else MotorCatalogue.from_csv(path)


def load_gearheads(path: str | Path | None = None) -> GearheadCatalogue:
    """The shipped gearhead catalogue, or a user's file with the same columns."""
    if path is None:
        return _shipped(GearheadCatalogue, "gearheads.csv")
    return GearheadCatalogue.from_csv(path)


def load_actuators(path: str | Path | None = None) -> ActuatorCatalogue:
    """The shipped quadruped-actuator catalogue, or a user's file with the same columns."""
    if path is None:
        return _shipped(ActuatorCatalogue, "actuators.csv")
    return ActuatorCatalogue.from_csv(path)


def load_bodies(path: str | Path | None = None) -> BodyCatalogue:
    """The shipped animal and robot body sizes (Fig. 13), or a user's file."""
    return _shipped(BodyCatalogue, "bodies.csv") if path is None else BodyCatalogue.from_csv(path)


@cache
def _shipped(cls, name: str):
    return cls.from_csv(DATA_DIR / name)
