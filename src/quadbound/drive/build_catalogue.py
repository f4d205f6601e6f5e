"""Build the shipped catalogues (``drive/data``) from the raw files in ``../shared/data``.

Run ``uv run python -m quadbound.drive.build_catalogue [RAW_DIR] [--out DIR]``. It reads the raw
scraped / transcribed files, converts every value to SI units, drops rows that lack a value the
catalogue needs (counted in PROVENANCE.md), and writes ``motors.csv``, ``gearheads.csv``,
``actuators.csv``, ``bodies.csv``, ``build_info.json`` and ``PROVENANCE.md``. The raw files are
inputs only; the package reads nothing but its own output.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
from collections import Counter
from pathlib import Path
from typing import Any

from .catalogue import (
    DATA_DIR,
    ActuatorCatalogue,
    BodyCatalogue,
    GearheadCatalogue,
    MotorCatalogue,
    cylinder_size,
)

DEFAULT_RAW = Path(__file__).resolve().parents[4] / "shared" / "data"
RPM = math.pi / 30.0


def _rows(path: Path, merge: str = "source") -> list[dict[str, str]]:
    """Rows as dicts of stripped strings. A row with too many cells has an unquoted comma; its
    extra cells are joined back into column ``merge`` (the free-text source)."""
    with path.open(newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        out = []
        for cells in reader:
            extra = len(cells) - len(header)
            if extra > 0:
                k = header.index(merge)
                cells = [*cells[:k], ",".join(cells[k : k + extra + 1]), *cells[k + extra + 1 :]]
            out.append({h: c.strip() for h, c in zip(header, cells, strict=True)})
        return out


def _num(text: str) -> float:
    """Leading number of a cell ("8.91 (computed: ...)" -> 8.91); NaN if none or 'inf'."""
    m = re.match(r"\s*([-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)", text or "")
    return float(m.group(1)) if m else math.nan


def _stem(source: str) -> str:
    return Path(source.split(":")[-1]).stem


def _columns(cls, n: int) -> dict[str, Any]:
    return {s.name: ["" if s.kind == "str" else math.nan] * n for s in cls.column_specs()}


def _fill(cols: dict[str, list], i: int, **values) -> None:
    for k, v in values.items():
        cols[k][i] = v


# ---- how a row is ordered ----------------------------------------------------------------------
MAXON_PART_NUMBER = re.compile(r"\d{6}")  # every maxon order number in the raw files: 6 digits
FAULHABER_TYPE = re.compile(r"\d{4}[A-Z]\d{3}[A-Z0-9]*")  # 3274G024BP4: size, series, V, options
TITLE = re.compile(r"^.*?\s*Ø\s*[\d.]+\s*mm,?\s*(?P<rest>.*)$")  # "ECX SPEED 13L Ø13 mm, ..."


def _g(x: float) -> str:
    return format(x, "g")


def _maxon_motor_order(r: dict[str, str], series: str) -> tuple[str, str]:
    """(order code, id kind): the part number; else, for a configurable motor (ECX SPEED: the
    page names no order number), a designation from the title and the winding."""
    if MAXON_PART_NUMBER.fullmatch(r["part_number"]):
        return r["part_number"], "part_number"
    m = TITLE.match(r["title"])
    volt, kn, d = (
        _num(r["nominal_voltage_V"]),
        _num(r["speed_constant_rpm_per_V"]),
        _num(r["diameter_mm"]),
    )
    if not (m and series and all(math.isfinite(x) and x > 0 for x in (volt, kn, d))):
        return "", "none"
    rest = f", {m['rest']}" if m["rest"] else ""
    return f"maxon {series}, {_g(d)} mm{rest}, {_g(volt)} V, {_g(kn)} rpm/V", "designation"


def _maxon_gear_order(r: dict[str, str]) -> tuple[str, str]:
    """(order code, id kind): the part number; else (the configurable GPX heads) a designation
    from type, diameter, nominal reduction, stages and version, e.g. "maxon GPX 22, 22 mm, 103:1,
    3-stage, Ultra Performance"."""
    if MAXON_PART_NUMBER.fullmatch(r["part_number"]):
        return r["part_number"], "part_number"
    d, ratio, stages = (_num(r[k]) for k in ("outer_diameter_mm", "reduction_nominal", "stages"))
    if not (r["gearhead_type"] and r["version"] and min(d, ratio, stages) > 0):
        return "", "none"  # NaN compares False: a missing value leaves the row unidentified
    return (
        f"maxon {r['gearhead_type']} {_g(d)}, {_g(d)} mm, {_g(ratio)}:1, {int(stages)}-stage, "
        f"{r['version']}",
        "designation",
    )


def _unique_codes(records: list[dict]) -> int:
    """An order code two rows share identifies neither: both become id_kind none. Returns how
    many rows that hit."""
    seen = Counter(r["order_code"] for r in records if r["id_kind"] != "none")
    hit = 0
    for r in records:
        if r["id_kind"] != "none" and seen[r["order_code"]] > 1:
            r["order_code"], r["id_kind"] = "", "none"
            hit += 1
    return hit


def _inertia(text: str, factor: float) -> float:
    x = _num(text) * factor
    return x if x > 0 else math.nan  # 0 or empty: not given


# ---- motors ------------------------------------------------------------------------------------
def _faulhaber(raw: Path) -> list[dict]:
    out = []
    for r in _rows(raw / "faulhaber_bldc_motors_mgdb.csv"):
        out.append(
            dict(
                id=r["ID"],
                manufacturer="faulhaber",
                series=f"{r['diameter_mm_from_code']}{r['length_mm_from_code']} {r['series_code']}",
                mass_kg=float(r["mass_kg"]),
                diameter_m=float(r["diameter_mm_from_code"]) * 1e-3,
                length_m=float(r["length_mm_from_code"]) * 1e-3,
                no_load_speed_rad_s=float(r["no_load_speed_rad_s"]),
                stall_torque_Nm=float(r["stall_torque_Nm_derived_ktV_over_R"]),
                max_cont_torque_Nm=float(r["max_cont_torque_Nm_derived_kt_Inom"]),
                max_speed_rad_s=float(r["max_int_speed_rad_s"]),
                nominal_voltage_V=float(r["nominal_voltage_V"]),
                torque_constant_Nm_per_A=float(r["torque_constant_Nm_per_A"]),
                terminal_resistance_ohm=float(r["terminal_resistance_ohm"]),
                rotor_inertia_kg_m2=_inertia(r["inertia_kgm2"], 1.0),
                order_code=r["ID"] if FAULHABER_TYPE.fullmatch(r["ID"]) else "",
                id_kind="type_code" if FAULHABER_TYPE.fullmatch(r["ID"]) else "none",
                source=f"{r['source']} (diameter/length decoded from the type code; "
                "stall torque = k_t V / R; continuous torque = k_t I_nom)",
            )
        )
    return out


def _maxon(raw: Path) -> tuple[list[dict], Counter]:
    out: list[dict] = []
    dropped: Counter[str] = Counter()
    for r in _rows(raw / "maxon_motors_catalog.csv"):
        if r["brushless"] != "1":
            dropped["not brushless"] += 1
            continue
        series = re.sub(r"(\d)([A-Z])$", r"\1 \2", r["family"])  # "ECX SPEED 13L" -> "13 L"
        code, kind = _maxon_motor_order(r, series)
        out.append(
            dict(
                id=r["part_number"] or _stem(r["source_file"]),
                order_code=code,
                id_kind=kind,
                rotor_inertia_kg_m2=_inertia(r["rotor_inertia_gcm2"], 1e-7),  # g cm^2 -> kg m^2
                manufacturer="maxon",
                series=series,
                mass_kg=float(r["weight_g"]) * 1e-3,
                diameter_m=float(r["diameter_mm"]) * 1e-3,
                no_load_speed_rad_s=float(r["no_load_speed_rpm"]) * RPM,
                stall_torque_Nm=float(r["stall_torque_mNm"]) * 1e-3,
                max_cont_torque_Nm=float(r["nominal_torque_mNm"]) * 1e-3,
                max_speed_rad_s=float(r["max_speed_rpm"]) * RPM,
                nominal_voltage_V=float(r["nominal_voltage_V"]),
                torque_constant_Nm_per_A=float(r["torque_constant_mNm_per_A"]) * 1e-3,
                terminal_resistance_ohm=float(r["terminal_resistance_ohm"]),
                source=f"{r['source_file']} ({r['title']})",
            )
        )
    return out, dropped


def _tmotor(raw: Path) -> list[dict]:
    out = []
    for r in _rows(raw / "tmotor_G_motors_mgdb.csv"):
        kt, volt, res = float(r["k_t"]), float(r["V"]), float(r["R"])
        # MGDB's key and ID name the model; where they disagree (TM_G40_KV210 has ID G40_KV070)
        # the row's identity is unknown
        named = r["key"] == f"TM_{r['ID']}"
        out.append(
            dict(
                id=r["key"],
                order_code=f"T-MOTOR {r['ID'].replace('_', ' ')}" if named else "",
                id_kind="designation" if named else "none",
                rotor_inertia_kg_m2=_inertia(r["inertia"], 1.0),
                manufacturer="tmotor",
                series=r["key"].split("_")[1],
                mass_kg=float(r["mass"]),
                no_load_speed_rad_s=float(r["omega_nl"]),
                stall_torque_Nm=kt * volt / res,
                nominal_voltage_V=volt,
                torque_constant_Nm_per_A=kt,
                terminal_resistance_ohm=res,
                source="ekrimsk/MGDB Tmotor/Tmotor_G_motors.csv (stall torque = k_t V / R; "
                "continuous torque and dimensions not given)",
            )
        )
    return out


def _kinds(records: list[dict]) -> dict[str, dict[str, int]]:
    """Rows per manufacturer and id kind."""
    out: dict[str, dict[str, int]] = {}
    for r in records:
        per = out.setdefault(r["manufacturer"], {})
        per[r["id_kind"]] = per.get(r["id_kind"], 0) + 1
    return out


def fit_density(mass, size) -> float:
    """Equivalent density m / s^3 fitted in log space (the geometric mean).

    Scalar libm functions and an exact sum: numpy's vectorised log, exp and cbrt differ in the last
    bit between CPUs, and the shipped files must be rebuilt byte for byte anywhere.
    """
    logs = [math.log(m / s**3) for m, s in zip(mass, size, strict=True)]
    return math.exp(math.fsum(logs) / len(logs))


def build_motors(raw: Path) -> tuple[MotorCatalogue, dict]:
    """The motor catalogue from the raw maxon, Faulhaber and T-motor tables, and what was
    dropped or fitted."""
    faulhaber = _faulhaber(raw)
    maxon, dropped = _maxon(raw)
    tmotor = _tmotor(raw)
    known = [r for r in faulhaber if r.get("length_m")]
    sizes = [cylinder_size(r["diameter_m"], r["length_m"]) for r in known]
    rho_m = fit_density([r["mass_kg"] for r in known], sizes)
    records = maxon + faulhaber + tmotor
    ambiguous = _unique_codes(records)
    cols = _columns(MotorCatalogue, len(records))
    for i, r in enumerate(records):
        _fill(cols, i, **r)
        if "length_m" in r:
            size = cylinder_size(r["diameter_m"], r["length_m"])
            _fill(cols, i, size_m=size, size_source="volume")
        else:
            size = math.cbrt(r["mass_kg"] / rho_m)
            _fill(cols, i, size_m=size, size_source="mass_density", size_density_kg_m3=rho_m)
    info = dict(
        motor_density_kg_m3=rho_m,
        motor_density_n=len(known),
        motor_counts=dict(Counter(r["manufacturer"] for r in records)),
        maxon_motors_dropped=dict(dropped),
        motor_id_kinds=_kinds(records),
        motor_codes_ambiguous=ambiguous,
    )
    return MotorCatalogue(**cols), info


# ---- gearheads ---------------------------------------------------------------------------------
def build_gearheads(raw: Path) -> tuple[GearheadCatalogue, dict]:
    """The gearhead catalogue from the raw tables, and the rows dropped (by the missing field)."""
    need = {
        "stages": "stages",
        "weight_g": "mass",
        "max_cont_torque_Nm": "max continuous torque",
        "max_cont_input_speed_rpm": "max continuous input speed",
        "length_L1_mm": "length L1",
    }
    records: list[dict[str, Any]] = []
    dropped: Counter[str] = Counter()
    for r in _rows(raw / "maxon_gearheads_catalog.csv"):
        missing = [what for k, what in need.items() if not r[k] or float(r[k]) <= 0]
        if missing:
            dropped[f"no {' / '.join(missing)} (empty or 0 in the source)"] += 1
            continue
        d_mm = float(r["outer_diameter_mm"])
        d, length = d_mm * 1e-3, float(r["length_L1_mm"]) * 1e-3
        code, kind = _maxon_gear_order(r)
        records.append(
            dict(
                id=r["part_number"] or _stem(r["source_file"]),
                order_code=code,
                id_kind=kind,
                manufacturer="maxon",
                series=f"{r['gearhead_type']} {d_mm:g}",
                gear_type=r["gearhead_type"],
                version=r["version"],
                diameter_m=d,
                length_m=length,
                size_m=cylinder_size(d, length),
                mass_kg=float(r["weight_g"]) * 1e-3,
                reduction=float(r["reduction_absolute"]),
                reduction_nominal=float(r["reduction_nominal"]),
                stages=int(r["stages"]),
                efficiency=float(r["max_efficiency_pct"]) / 100,
                max_cont_torque_Nm=float(r["max_cont_torque_Nm"]),
                max_int_torque_Nm=_num(r["max_int_torque_Nm"]),
                max_input_speed_rad_s=float(r["max_cont_input_speed_rpm"]) * RPM,
                max_int_input_speed_rad_s=_num(r["max_int_input_speed_rpm"]) * RPM,
                source=r["source_file"],
            )
        )
    ambiguous = _unique_codes(records)
    cols = _columns(GearheadCatalogue, len(records))
    for i, r in enumerate(records):
        _fill(cols, i, **r)
    info = dict(
        gearhead_count=len(records),
        gearheads_dropped=dict(dropped),
        gearhead_id_kinds=_kinds(records),
        gearhead_codes_ambiguous=ambiguous,
    )
    return GearheadCatalogue(**cols), info


# ---- actuators and bodies ----------------------------------------------------------------------
def build_actuators(raw: Path) -> ActuatorCatalogue:
    """The catalogue of legged robots' actuators (motor-side torque and speed, torque constant)."""
    rows = _rows(raw / "quadruped_actuators.csv")
    cols = _columns(ActuatorCatalogue, len(rows))
    for i, r in enumerate(rows):
        name = r["actuator"]
        torque, speed, kt = r["motor_torque_max_Nm"], r["max_speed"], r["torque_constant_Nm_per_A"]
        motor_side = "motor side" in torque or "motorTauMax" in torque
        rpm = "rpm" in speed
        speed_value = _num(speed.replace("no-load", "").strip()) * (RPM if rpm else 1.0)
        _fill(
            cols,
            i,
            id=name,
            manufacturer=name.split()[0].lower().replace("-", ""),
            mass_kg=_num(r["mass_kg"]),
            diameter_m=_num(r["outer_diameter_mm"]) * 1e-3,
            length_m=_num(r["length_mm"]) * 1e-3,
            reduction=_num(r["gear_ratio"]),
            nominal_voltage_V=_num(r["voltage_V"]),
            terminal_resistance_ohm=_num(r["winding_resistance_ohm"]),
            output_cont_torque_Nm=_num(r["continuous_torque_Nm"]),
            confidence=r["confidence"],
            source=r["source"],
        )
        if motor_side:
            _fill(cols, i, motor_peak_torque_Nm=_num(torque))
        else:
            _fill(cols, i, output_peak_torque_Nm=_num(torque))
        if "no-load" in speed:
            _fill(cols, i, motor_no_load_speed_rad_s=speed_value)
        else:
            _fill(cols, i, output_max_speed_rad_s=speed_value)
        if "output" not in kt:  # a torque constant quoted at the output is not a motor k_t
            _fill(cols, i, torque_constant_Nm_per_A=_num(kt))
    return ActuatorCatalogue(**cols)


def build_bodies(raw: Path) -> BodyCatalogue:
    """The body catalogue: animals (mass, leg length) and robots."""
    records: list[dict[str, Any]] = []
    for r in _rows(raw / "animals_herr2002_table1.csv"):
        records.append(
            dict(
                id=r["animal"],
                group="animal",
                mass_kg=float(r["mass_kg"]),
                leg_length_m=float(r["leg_length_m"]),
                leg_length_definition="leg length (Herr et al. 2002 Table 1)",
                confidence="transcribed, high for mass and leg length",
                source="Herr, Huang & McMahon 2002, J. Exp. Biol. 205:959, Table 1 "
                "(from Fedak et al. 1982 and Farley et al. 1993)",
            )
        )
    for r in _rows(raw / "robots_mass_leglength.csv"):
        mass, leg = _num(r["mass_kg"]), _num(r["leg_length_m"])
        if not (math.isfinite(mass) and math.isfinite(leg)):
            continue
        records.append(
            dict(
                id=r["robot"],
                group="robot",
                mass_kg=mass,
                leg_length_m=leg,
                leg_length_definition=r["leg_length_definition"],
                confidence=r["confidence"],
                source=r["source"],
            )
        )
    cols = _columns(BodyCatalogue, len(records))
    for i, r in enumerate(records):
        _fill(cols, i, **r)
    return BodyCatalogue(**cols)


# ---- provenance --------------------------------------------------------------------------------
def _provenance(info: dict, n: dict[str, int]) -> str:
    dropped = "\n".join(f"  - {k}: {v}" for k, v in info["gearheads_dropped"].items())
    counts = ", ".join(f"{k} {v}" for k, v in info["motor_counts"].items())
    return f"""# Provenance of the shipped drive catalogues

Generated by `python -m quadbound.drive.build_catalogue` from the raw files in `../shared/data`
(their own provenance: `../shared/data/SOURCES.md`). Do not edit these files by hand: change the
script and rebuild. Every row keeps its origin in the `source` column. All values are SI: masses
in kg, lengths in m, speeds in rad/s (rpm x pi/30), torques in N m, efficiency as a fraction.

## motors.csv ({n["motors"]} rows: {counts})
- **maxon** (`maxon_motors_catalog.csv`, parsed from the maxon shop pages scraped in
  `ekrimsk/maxon_data`, catalogue 2018-2019): brushless motors only (EC, EC-i, EC-max, EC-4pole,
  EC flat, ECX SPEED); {info["maxon_motors_dropped"].get("not brushless", 0)} brushed motors left
  out. `id` is the part number, or the scraped page name (`motor_0436`) where the page gave none.
  Rotor inertia: the datasheet's g cm^2 x 1e-7 -> kg m^2 (`rotor_inertia_kg_m2`).
  Stall torque and max continuous torque are the datasheet "stall torque" and "nominal torque
  (max. continuous torque)"; `max_speed_rad_s` is the max permissible speed. Series names are
  normalised ("ECX SPEED 13L" -> "ECX SPEED 13 L").
- **The maxon motor length is not on the scraped pages**, so for maxon (and T-motor) rows
  `size_source = mass_density`: s_m = cbrt(m_m / rho_m) with
  rho_m = {info["motor_density_kg_m3"]:.1f} kg/m^3 (column `size_density_kg_m3`), the log-space
  fit (geometric mean of m / s_m^3) over the {info["motor_density_n"]} Faulhaber motors whose
  volume is known. The paper's value is 5282.
- **faulhaber** (`faulhaber_bldc_motors_mgdb.csv`, from `ekrimsk/MGDB`): diameter and length are
  decoded from the type code (3242G... = 32 mm x 42 mm), so `size_source = volume`,
  s_m = cbrt(pi r^2 l). Stall torque k_t V / R and continuous torque k_t I_nom are MGDB-derived;
  `max_speed_rad_s` is MGDB's max intermittent speed; `rotor_inertia_kg_m2` is MGDB's
  (already SI) rotor inertia.
- **tmotor** (`tmotor_G_motors_mgdb.csv`, verbatim MGDB): gimbal outrunners; stall torque
  k_t V / R; no continuous torque and no dimensions (MGDB's `inf` means "not given"), so s_m from
  mass. Not used in the default refit (see `quadbound.drive.scaling`). `rotor_inertia_kg_m2`:
  MGDB's (SI) inertia.

## gearheads.csv ({n["gearheads"]} rows)
- `maxon_gearheads_catalog.csv` (parsed from `ekrimsk/maxon_data`): GP, GPX (planetary), GS (spur),
  KD. `reduction` is the absolute ratio, `reduction_nominal` the catalogue's nominal one;
  `efficiency` the max efficiency; torques are output-side, speeds input-side;
  `size_m` = cbrt(pi r^2 L1) with the outer diameter and length L1.
- Rows left out because a needed value is empty or 0 in the source:
{dropped}

## Ordering: `order_code` and `id_kind` (motors and gearheads)
`id` stays the row's key (the page name where there is no part number); what to buy is
`order_code`, and `id_kind` says what it is. Rows per manufacturer and kind:
- motors: {_kinds_text(info["motor_id_kinds"])}
- gearheads: {_kinds_text(info["gearhead_id_kinds"])}

- `part_number`: a maxon order number as the raw file gives it (6 digits; every one in the raw
  files has this form). Nothing else is called a part number.
- `designation`: the product named by its data, for maxon's configurator or a distributor's
  search. The rows without a part number are maxon's configurable products (GPX gearheads, ECX
  SPEED motors: the scraped pages give no fixed order number), so a designation is the most the
  raw data identify. Gearheads: `maxon <type> <d>, <d> mm, <nominal ratio>:1, <N>-stage,
  <version>` ("maxon GPX 22, 22 mm, 103:1, 3-stage, Ultra Performance"); ECX SPEED motors: the
  series, diameter and the title's options, then the winding by its nominal voltage and speed
  constant ("maxon ECX SPEED 22 L, 22 mm, ceramic bearings, brushless, sensorless, 24 V,
  2260 rpm/V"). T-motor:
  MGDB's model name ("T-MOTOR G30 KV290"; not checked against T-motor's shop).
- `type_code`: the maker's own type designation, Faulhaber's `3274G024BP4`.
- `none`: the row cannot be identified. A designation two rows share names neither, so both
  are `none` ({info["motor_codes_ambiguous"]} motors, {info["gearhead_codes_ambiguous"]} \
gearheads: the ECX SPEED 19 L sterilizable and high-power variants
  of one winding, which the raw file tells apart only by their ratings); so is the T-motor row
  whose MGDB key and ID name different models (TM_G40_KV210, ID G40_KV070). These rows stay in
  the catalogue for the fits, figures and counts, but the design never recommends them
  (`DrivePairs.orderable`).

## actuators.csv ({n["actuators"]} rows)
- `quadruped_actuators.csv` (Cheetah-Software, unitree_ros, MGDB, README excerpts): sparse
  reference data, not used in fits. The leading number of each cell is kept; a torque quoted at
  the motor side goes to `motor_peak_torque_Nm`, at the joint to `output_peak_torque_Nm`; a speed
  quoted as no-load goes to `motor_no_load_speed_rad_s`. The `confidence` column is the source's.

## bodies.csv ({n["bodies"]} rows)
- Animals: Herr, Huang & McMahon 2002, Table 1 (mass, leg length), `animals_herr2002_table1.csv`.
- Robots: the rows of `robots_mass_leglength.csv` that have both a mass and a leg length; the
  leading number of the mass cell is used (e.g. Mini Cheetah 8.91 kg, a sum of link masses).
  Leg-length definitions differ (see `leg_length_definition`).
"""


def _kinds_text(kinds: dict[str, dict[str, int]]) -> str:
    return "; ".join(
        f"{maker} " + ", ".join(f"{k} {v}" for k, v in sorted(per.items()))
        for maker, per in kinds.items()
    )


def _columns_doc() -> str:
    """The column reference for users writing their own catalogue files."""
    parts = [
        "\n## Columns (for your own catalogue files)\n",
        "A file must have the required columns; optional ones may be absent or empty. A",
        "column may use another unit of the same quantity (mass_g, diameter_mm,",
        "no_load_speed_rpm, stall_torque_mNm, efficiency_pct, ...); it is converted on import.",
        "Unknown columns, unknown units, non-numeric, non-finite or negative values, empty",
        "required cells and repeated ids are refused with their line and column; `notes`,",
        "`comment`, `title` and `x_*` columns are ignored. Where `size_m` is empty it is",
        "computed from the volume (diameter and length) or, for motors, from the mass and",
        "`size_density_kg_m3` (default: the density above).",
    ]
    cats = (
        ("motors", MotorCatalogue),
        ("gearheads", GearheadCatalogue),
        ("actuators", ActuatorCatalogue),
        ("bodies", BodyCatalogue),
    )
    for name, cls in cats:
        parts.append(f"\n### {name}.csv\n")
        for spec in cls.column_specs():
            need = "required" if spec.required else "optional"
            parts.append(f"- `{spec.name}` ({need}): {spec.doc}")
    return "\n".join(parts) + "\n"


def build(raw: Path = DEFAULT_RAW, out: Path = DATA_DIR) -> dict:
    """Build every shipped catalogue from ``raw`` into ``out``; a summary of the counts."""
    raw, out = Path(raw), Path(out)
    out.mkdir(parents=True, exist_ok=True)
    motors, info = build_motors(raw)
    gearheads, ginfo = build_gearheads(raw)
    info.update(ginfo)
    actuators, bodies = build_actuators(raw), build_bodies(raw)
    n = dict(
        motors=len(motors), gearheads=len(gearheads), actuators=len(actuators), bodies=len(bodies)
    )
    tables: dict[str, Any] = dict(
        motors=motors, gearheads=gearheads, actuators=actuators, bodies=bodies
    )
    for name, cat in tables.items():
        cat.to_csv(out / f"{name}.csv")
    (out / "build_info.json").write_text(json.dumps(info, indent=2, sort_keys=True) + "\n")
    (out / "PROVENANCE.md").write_text(_provenance(info, n) + _columns_doc())
    return dict(info, **n)


def main(argv: list[str] | None = None) -> None:
    """Command line: rebuild the shipped catalogues
    (``python -m quadbound.drive.build_catalogue``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("raw", nargs="?", type=Path, default=DEFAULT_RAW, help="raw data folder")
    parser.add_argument("--out", type=Path, default=DATA_DIR, help="output folder")
    args = parser.parse_args(argv)
    summary = build(args.raw, args.out)
    print(json.dumps(summary, indent=2, sort_keys=True))


if __name__ == "__main__":
    main()
