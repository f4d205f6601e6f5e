"""The designed robot as a planar MuJoCo model (MJCF), from its design sheet.

Bodies and joints (qpos order):

    torso    slide x, slide z (the COM's height), hinge pitch (axis -y: theta > 0 nose up)
    thigh_b  hinge hip_b at (-d, 0, 0) in the torso (axis -y: phi = gamma - theta, the hip angle)
    foot_b   slide leg_b along the leg (qpos s: leg length l = l0 + s, limited to s <= 0)
    thigh_f, foot_f: the same at (+d, 0, 0)

so qpos = (x, y, theta, phi_b, s_b, phi_f, s_f). Each leg is a VIRTUAL leg (a pair of physical
legs): its slide joint has the stiffness 2k of the pair and the damping b = b* m / t_s of the
pair (t_s = sqrt(l0 / g); ``Losses.to_si(per="pair")``), its hip one motor actuator standing for
the pair's two drives: gear = the reduction g_p, ctrl = the two motors' torque times the
gearhead efficiency n_g (so the hip torque is g_p n_g tau_motor per physical hip), ctrlrange
from the motors' stall torque and forcerange from the gearheads' intermittent output torque;
armature = 2 x rotor inertia x g_p^2 when the catalogue has the rotor inertia
(``rotor_inertia_kg_m2``), else 0 ("not in catalogue").

Masses: each virtual leg has ``leg_mass_fraction`` m (default 1 %, the template's limit is 0),
half at the hip (thigh) and half at the toe (foot, a sphere of ``foot_radius`` whose lowest point
is the toe: l0 from the hip when the leg is straight down). The torso has the rest, m - 2 m_leg,
and the pitch inertia J - 2 m_leg d^2, so that with the legs' mass at the hips the model has the
sheet's m and J. The ground contact maps (r_g, tau_g*) through ground.py; friction is
elliptic (``friction``, default 2) with noslip iterations, the toe does not slip.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from ..defaults import GRAVITY
from ..errors import ParameterError
from .ground import contact_parameters, ground_si

LEG_MASS_FRACTION = 0.01  # of the robot's mass, per virtual leg
FOOT_RADIUS = 0.005  # of l0
FRICTION = 2.0
TIMESTEP = 1e-4  # s
NOSLIP_ITERATIONS = 10
NOT_IN_CATALOGUE = "not in catalogue"


@dataclass(frozen=True)
class Drive:
    """One physical hip's drive: motor and gearhead ratings (SI, NaN when unknown)."""

    motor: str = "custom"
    gearhead: str = "custom"
    reduction: float = 1.0
    efficiency: float = 1.0
    stall_torque: float = math.nan  # N m at the motor
    no_load_speed: float = math.nan  # rad/s at the motor
    motor_continuous_torque: float = math.nan  # N m at the motor
    rotor_inertia: float = math.nan  # kg m^2
    rotor_inertia_source: str = NOT_IN_CATALOGUE
    gearhead_continuous_torque: float = math.nan  # N m at the output
    gearhead_peak_torque: float = math.nan  # N m at the output (intermittent)
    gearhead_speed: float = math.nan  # rad/s at the input, continuous
    gearhead_peak_speed: float = math.nan  # rad/s at the input, intermittent
    sheet_torque_limit: float = math.nan  # N m, the sheet's continuous hip limit
    sheet_speed_limit: float = math.nan  # rad/s, the sheet's hip speed limit

    def limits(self) -> dict[str, float]:
        """Per physical hip at the gearhead output: continuous and peak torque and speed."""
        g, n = self.reduction, self.efficiency
        cont = _min(self.motor_continuous_torque * g * n, self.gearhead_continuous_torque)
        peak = _min(self.stall_torque * g * n, self.gearhead_peak_torque)
        speed = _min(self.no_load_speed / g, self.gearhead_speed / g)
        peak_speed = _min(self.no_load_speed / g, self.gearhead_peak_speed / g)
        if not math.isfinite(cont):
            cont = self.sheet_torque_limit
        if not math.isfinite(peak):
            peak = cont
        if not math.isfinite(speed):
            speed = self.sheet_speed_limit
        if not math.isfinite(peak_speed):
            peak_speed = speed
        return {
            "torque_continuous": cont,
            "torque_peak": peak,
            "speed_continuous": speed,
            "speed_peak": peak_speed,
        }


def _min(*xs: float) -> float:
    finite = [x for x in xs if math.isfinite(x)]
    return min(finite) if finite else math.nan


@dataclass(frozen=True)
class MachineSpec:
    """What the MJCF model is built from (SI; the sheet's fields and the losses)."""

    mass: float
    inertia: float  # J = j m d^2
    half_hip_separation: float  # d
    leg_length: float  # l0
    leg_stiffness: float  # k, one physical leg
    gravity: float
    leg_damping: float = 0.0  # b*, dimensionless (virtual leg)
    ground_stiffness: float = math.inf  # r_g
    ground_time_constant: float = 0.0  # tau_g*
    drive: Drive = field(default_factory=Drive)
    leg_mass_fraction: float = LEG_MASS_FRACTION
    foot_radius: float = FOOT_RADIUS  # / l0
    friction: float = FRICTION
    timestep: float = TIMESTEP
    noslip_iterations: int = NOSLIP_ITERATIONS

    def __post_init__(self):
        for name in ("mass", "inertia", "half_hip_separation", "leg_length", "leg_stiffness",
                     "gravity", "timestep", "foot_radius"):  # fmt: skip
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ParameterError(f"{name} = {v!r} is invalid: it must be finite and > 0")
        if not (0.0 < self.leg_mass_fraction < 0.25):
            raise ParameterError(
                f"leg_mass_fraction = {self.leg_mass_fraction!r} is invalid: it must be in "
                "(0, 0.25) (MuJoCo's moving bodies need mass; the template's limit is 0)"
            )
        if self.torso_inertia <= 0:
            raise ParameterError(
                f"leg_mass_fraction = {self.leg_mass_fraction!r} leaves the torso no pitch "
                "inertia (J - 2 m_leg d^2 <= 0)"
            )

    @property
    def time_scale(self) -> float:
        return math.sqrt(self.leg_length / self.gravity)

    @property
    def leg_mass(self) -> float:
        return self.leg_mass_fraction * self.mass

    @property
    def torso_mass(self) -> float:
        return self.mass - 2.0 * self.leg_mass

    @property
    def torso_inertia(self) -> float:
        return self.inertia - 2.0 * self.leg_mass * self.half_hip_separation**2

    @property
    def virtual_leg_stiffness(self) -> float:
        return 2.0 * self.leg_stiffness

    @property
    def virtual_leg_damping(self) -> float:
        return self.leg_damping * self.mass / self.time_scale

    @property
    def ground(self) -> tuple[float, float]:
        """(k_g, b_g) under one virtual leg's toe, SI."""
        return ground_si(
            self.ground_stiffness,
            self.ground_time_constant,
            self.mass,
            self.leg_length,
            self.gravity,
        )

    def to_dict(self) -> dict:
        return asdict(self)


def _float(d: dict, key: str) -> float:
    try:
        v = d[key]
    except KeyError:
        raise ParameterError(f"design.json has no {key!r}") from None
    if v is None or isinstance(v, bool) or not isinstance(v, int | float):
        raise ParameterError(f"design.json: {key} = {v!r} is invalid: it must be a number")
    return float(v)


def read_design(folder) -> dict:
    """DIR/design.json as a dict (ParameterError when missing or malformed)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ParameterError(f"design folder {str(folder)!r} does not exist")
    path = folder / "design.json"
    if not path.is_file():
        raise ParameterError(f"{path} does not exist (write it with `quadbound design --out DIR`)")
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{path} is not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"{path} is not a design sheet (a JSON object)")
    return data


def _catalogue_rows(path: Path, key: str) -> dict | None:
    """The catalogue row whose id or order code (what the sheet names) is ``key``."""
    if not path.is_file():
        return None
    with path.open(newline="") as fh:
        for row in csv.DictReader(fh):
            if key in (str(row.get("id", "")).strip(), str(row.get("order_code", "")).strip()):
                return row
    return None


def _num(row: dict | None, col: str) -> float:
    if row is None:
        return math.nan
    try:
        return float(row.get(col) or "nan")
    except ValueError:
        return math.nan


def drive_from_sheet(sheet: dict) -> Drive:
    """The drive's ratings: the sheet's motor and gearhead IDs looked up in the design's
    catalogue (its ``inputs.catalogue`` when that is a file or folder, else the shipped one)."""
    from ..drive.catalogue import DATA_DIR

    folders = [DATA_DIR]
    given = (sheet.get("inputs") or {}).get("catalogue")
    if isinstance(given, str) and given and Path(given).exists():
        p = Path(given)
        folders.insert(0, p if p.is_dir() else p.parent)
    motor_id, gear_id = str(sheet.get("motor", "custom")), str(sheet.get("gearhead", "custom"))
    motor = gear = None
    for f in folders:
        motor = motor or _catalogue_rows(f / "motors.csv", motor_id)
        gear = gear or _catalogue_rows(f / "gearheads.csv", gear_id)
    rotor = _num(motor, "rotor_inertia_kg_m2")
    return Drive(
        motor=motor_id,
        gearhead=gear_id,
        reduction=_float(sheet, "reduction"),
        efficiency=_float(sheet, "efficiency"),
        stall_torque=_num(motor, "stall_torque_Nm"),
        no_load_speed=_num(motor, "no_load_speed_rad_s"),
        motor_continuous_torque=_num(motor, "max_cont_torque_Nm"),
        rotor_inertia=rotor,
        rotor_inertia_source="catalogue" if math.isfinite(rotor) else NOT_IN_CATALOGUE,
        gearhead_continuous_torque=_num(gear, "max_cont_torque_Nm"),
        gearhead_peak_torque=_num(gear, "max_int_torque_Nm"),
        gearhead_speed=_num(gear, "max_input_speed_rad_s"),
        gearhead_peak_speed=_num(gear, "max_int_input_speed_rad_s"),
        sheet_torque_limit=float(sheet.get("hip_torque_limit") or math.nan),
        sheet_speed_limit=float(sheet.get("hip_speed_limit") or math.nan),
    )


def spec_from_sheet(sheet: dict, **options) -> MachineSpec:
    """The model's inputs from a design sheet (design.json's keys = DesignSheet's fields).

    The legs weigh what the design assumed for its swing torque (the sheet's ``leg_mass`` per
    physical leg, two to a virtual leg) unless ``leg_mass_fraction`` is given; a sheet without
    one gets LEG_MASS_FRACTION."""
    inputs = sheet.get("inputs") or {}
    if options.get("leg_mass_fraction") is None:
        options.pop("leg_mass_fraction", None)
        leg = sheet.get("leg_mass")
        if leg:
            options["leg_mass_fraction"] = 2.0 * float(leg) / _float(sheet, "robot_mass")

    def loss(key, default):
        v = sheet.get(key, inputs.get(key, default))
        if v is None:  # JSON null: an infinite (rigid) ground
            return math.inf if key == "ground_stiffness" else default
        return float(v)

    return MachineSpec(
        mass=_float(sheet, "robot_mass"),
        inertia=_float(sheet, "inertia"),
        half_hip_separation=_float(sheet, "half_hip_separation"),
        leg_length=_float(sheet, "leg_length"),
        leg_stiffness=_float(sheet, "leg_stiffness"),
        gravity=float(sheet.get("gravity", GRAVITY)),
        leg_damping=loss("leg_damping", 0.0),
        ground_stiffness=loss("ground_stiffness", math.inf),
        ground_time_constant=loss("ground_time_constant", 0.0),
        drive=drive_from_sheet(sheet),
        **options,
    )


def spec_from_shape(shape, mass: float, leg_length: float, losses=None, **options) -> MachineSpec:
    """A model of the template itself (no drive ratings): for tests and studies."""
    from ..energetics import Losses

    robot = shape.robot(mass, leg_length)
    losses = losses or Losses()
    return MachineSpec(
        mass=robot.mass,
        inertia=robot.inertia,
        half_hip_separation=robot.half_hip_separation,
        leg_length=robot.leg_length,
        leg_stiffness=robot.leg_stiffness,
        gravity=robot.gravity,
        leg_damping=losses.leg_damping,
        ground_stiffness=losses.ground_stiffness,
        ground_time_constant=losses.ground_time_constant,
        **options,
    )


def _v(*xs: float) -> str:
    return " ".join(f"{x:.17g}" for x in xs)


def _xml(spec: MachineSpec, solref, solimp) -> str:
    l0, d, g = spec.leg_length, spec.half_hip_separation, spec.gravity
    rho = spec.foot_radius * l0
    half = 0.5 * spec.leg_mass
    small = half * (0.01 * l0) ** 2  # the thigh's own inertia: a point mass at the hip
    foot_i = 0.4 * half * rho**2
    dr = spec.drive
    pair = 2.0  # two physical drives per virtual leg
    rotor = dr.rotor_inertia if math.isfinite(dr.rotor_inertia) else 0.0
    armature = pair * rotor * dr.reduction**2
    stall = dr.stall_torque if math.isfinite(dr.stall_torque) else math.inf
    ctrl_max = pair * dr.efficiency * stall
    force_max = ctrl_max
    if math.isfinite(dr.gearhead_peak_torque):
        force_max = min(force_max, pair * dr.gearhead_peak_torque / dr.reduction)
    limited = math.isfinite(force_max)
    ctrl_attr = f' ctrlrange="{_v(-ctrl_max, ctrl_max)}"' if limited else ""
    force_attr = f' forcerange="{_v(-force_max, force_max)}"' if limited else ""
    J_t = spec.torso_inertia
    legs, actuators, pairs = [], [], []
    for name, x in (("b", -d), ("f", d)):
        legs.append(f"""
      <body name="thigh_{name}" pos="{_v(x, 0, 0)}">
        <joint name="hip_{name}" type="hinge" axis="0 -1 0" armature="{armature:.17g}"/>
        <inertial pos="0 0 0" mass="{half:.17g}" diaginertia="{_v(small, small, small)}"/>
        <geom name="shank_{name}" type="capsule" fromto="{_v(0, 0, 0, 0, 0, -(l0 - rho))}"
              size="{0.3 * rho:.6g}" rgba="0.2 0.2 0.2 1" contype="0" conaffinity="0"
              mass="0"/>
        <body name="foot_{name}" pos="{_v(0, 0, -(l0 - rho))}">
          <joint name="leg_{name}" type="slide" axis="0 0 -1" range="{_v(-0.9 * l0, 0)}"
                 stiffness="{spec.virtual_leg_stiffness:.17g}" springref="0"
                 damping="{spec.virtual_leg_damping:.17g}"
                 solreflimit="{_v(2 * spec.timestep, 1)}" solimplimit="0.99 0.99 0.001 0.5 2"/>
          <inertial pos="0 0 0" mass="{half:.17g}" diaginertia="{_v(foot_i, foot_i, foot_i)}"/>
          <geom name="toe_{name}" type="sphere" size="{rho:.17g}" rgba="0.8 0.3 0.1 1"
                contype="0" conaffinity="0" mass="0"/>
        </body>
      </body>""")
        actuators.append(
            f'    <motor name="hip_{name}" joint="hip_{name}" gear="{dr.reduction:.17g}"'
            f"{ctrl_attr}{force_attr}/>"
        )
        pairs.append(
            f'    <pair geom1="toe_{name}" geom2="ground" condim="3" '
            f'friction="{_v(spec.friction, spec.friction, 0.005, 0.0001, 0.0001)}" '
            f'solref="{_v(*solref)}" solimp="{_v(*solimp)}"/>'
        )
    k_g, b_g = spec.ground
    return f"""<mujoco model="quadbound">
  <!-- written by quadbound.machine.mjcf from the design sheet; SI units.
       m {spec.mass:.6g} kg, J {spec.inertia:.6g} kg m^2, d {d:.6g} m, l0 {l0:.6g} m,
       virtual leg 2k {spec.virtual_leg_stiffness:.6g} N/m, b {spec.virtual_leg_damping:.6g} N s/m,
       ground k_g {k_g:.6g} N/m b_g {b_g:.6g} N s/m per virtual leg
       (r_g {spec.ground_stiffness:.6g}, tau_g* {spec.ground_time_constant:.6g}),
       leg mass {spec.leg_mass:.6g} kg per virtual leg,
       motor {dr.motor} gearhead {dr.gearhead} g_p {dr.reduction:.6g} n_g {dr.efficiency:.6g},
       rotor inertia: {dr.rotor_inertia_source} -->
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="{spec.timestep:.17g}" gravity="{_v(0, 0, -g)}" integrator="implicitfast"
          cone="elliptic" noslip_iterations="{spec.noslip_iterations}"/>
  <visual><global offwidth="640" offheight="360"/></visual>
  <worldbody>
    <geom name="ground" type="plane" size="0 0 1" rgba="0.85 0.85 0.8 1"
          contype="0" conaffinity="0"/>
    <body name="torso" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="pitch" type="hinge" axis="0 -1 0"/>
      <inertial pos="0 0 0" mass="{spec.torso_mass:.17g}" diaginertia="{_v(J_t, J_t, J_t)}"/>
      <geom name="body" type="box" size="{_v(d, 0.05 * l0, 0.04 * l0)}" rgba="0.3 0.45 0.7 1"
            contype="0" conaffinity="0" mass="0"/>{"".join(legs)}
    </body>
  </worldbody>
  <contact>
{chr(10).join(pairs)}
  </contact>
  <actuator>
{chr(10).join(actuators)}
  </actuator>
</mujoco>
"""


def mjcf_string(spec: MachineSpec) -> str:
    """The MJCF text; the ground's solref uses the feet's compiled ``body_invweight0``."""
    import mujoco

    k_g, b_g = spec.ground
    probe = mujoco.MjModel.from_xml_string(_xml(spec, (0.02, 1.0), (0.9, 0.95, 0.001, 0.5, 2)))
    invweight = float(probe.body_invweight0[probe.body("foot_b").id, 0])
    solref, solimp = contact_parameters(k_g, b_g, invweight, timestep=spec.timestep)
    return _xml(spec, solref, solimp)


def write_mjcf(spec: MachineSpec, path) -> Path:
    """Write the MJCF model of ``spec`` to ``path`` (folders made as needed); the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(mjcf_string(spec))
    return path


def write_design_mjcf(folder, **options) -> Path:
    """DIR/robot.xml from DIR/design.json."""
    folder = Path(folder)
    return write_mjcf(spec_from_sheet(read_design(folder), **options), folder / "robot.xml")


__all__ = [
    "Drive",
    "MachineSpec",
    "mjcf_string",
    "read_design",
    "replace",
    "spec_from_shape",
    "spec_from_sheet",
    "write_design_mjcf",
    "write_mjcf",
]
