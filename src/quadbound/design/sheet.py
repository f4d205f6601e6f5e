"""The design sheet: one robot, its drive, gait, losses and hip demand, in SI (Table 4's form).

Built from the pipeline's own results for one shape and one drive: the passive gait
(:class:`~quadbound.FixedPoint`), its energetics, and the sizing of eqs. (48)-(55). Every entry
follows from those by the relations of the model, so the sheet is consistent by construction:

* ``leg_length`` l0 = L s_m, ``robot_mass`` m = M m_m;
* ``leg_stiffness`` k = r m g / (2 l0) per physical leg (the virtual leg is 2k);
* ``half_hip_separation`` d = p l0, ``body_length`` = 2 d (hip to hip);
* ``inertia`` J = j m d^2 (eq. 14; docs/errata.md#E12: Table 4's "2.917 kg m^2" is m (2 d)^2);
* ``payload`` m_p = m - 4 (m_m + m_g), eq. (53), with m_g from eq. (54) or the catalogue;
* gait times scale with sqrt(l0 / g), speeds with sqrt(g l0), energies with m g l0, hip torques
  with m g l0 and hip speeds with sqrt(g / l0).

Hip demand against the drive, per physical hip at the gearhead output: the torque m g l0 tau*
against the continuous rating tau_max* m_m g s_m i_g n_g (ratio M L tau* / (i_g n_g tau_max*),
eq. 52), the peak speed omega* sqrt(g / l0) against omega_g* sqrt(g / s_m) / i_g (ratio
sqrt(L_min / L), eq. 51), and the motor load of eq. (46) (< 1 under the motor's line).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..defaults import GRAVITY
from ..drive.factors import ScalingFactors
from ..drive.sizing import Sizing
from ..energetics import Energetics
from ..gait import FixedPoint
from .checks import TorqueDemand

BATTERY_MINUTES = 30.0  # the run time the sheet's battery is sized for
BATTERY_WH_PER_KG = 150.0  # a Li-ion pack's specific energy (cells ~250, pack with case ~150)


@dataclass(frozen=True)
class DesignSheet:
    """One designed robot in SI units (angles in degrees); see the module docstring."""

    # drive
    motor: str
    motor_series: str
    gearhead: str
    gearhead_series: str
    motor_mass: float  # kg
    motor_size: float  # m, s_m
    reduction: float
    efficiency: float
    # shape
    r: float
    p: float
    j: float
    # ratios and limits
    mass_ratio: float
    length_ratio: float
    length_ratio_min: float
    mass_ratio_max: float
    binding_limit: str
    # robot
    target_mass: float  # kg
    robot_mass: float  # kg
    payload: float  # kg
    drive_mass: float  # kg, the four motors with their gearheads
    leg_length: float  # m
    leg_stiffness: float  # N/m per physical leg
    half_hip_separation: float  # m, d
    body_length: float  # m, hip to hip
    inertia: float  # kg m^2, J = j m d^2
    gravity: float  # m/s^2
    # gait
    gait: str
    phases: str
    stable: bool
    apex_height: float  # m
    froude: float
    speed: float  # m/s
    pitch_rate: float  # rad/s
    gamma_back: float  # deg
    gamma_front: float  # deg
    stride_time: float  # s
    stride_length: float  # m
    # losses
    mechanical_loss: float  # J per stride
    ground_loss: float  # J per stride
    total_loss: float  # J per stride
    mean_power: float  # W, losses over the stride time
    cost_of_locomotion: float  # e*, eq. (40)
    specific_resistance: float  # E / (m g distance)
    # hip demand against the drive, per physical hip at the gearhead output
    hip_torque: float  # N m, the mean loss-replacing torque in stance (section 9)
    hip_torque_limit: float  # N m, continuous (thermal)
    hip_speed: float  # rad/s, peak
    hip_speed_limit: float  # rad/s, gearhead max input speed / reduction
    motor_load: float  # eq. (46) at the sized torque demand, < 1 feasible
    # the stride as a machine sees it (design/checks.py)
    active_hip_torque: float = math.nan  # N m: the active gait's, losses and ground replaced
    hip_torque_rms: float = math.nan  # N m over the stride, stance and swing
    hip_torque_peak: float = math.nan  # N m over the stride
    hip_torque_peak_limit: float = math.nan  # N m: min(stall i_g n_g, gearhead intermittent)
    safety_factor: float = 1.0
    leg_mass: float = 0.0  # kg, one physical leg (the robot description's leg, for the swing)
    leg_inertia: float = 0.0  # kg m^2, one physical leg about its hip
    toe_gap: float = math.nan  # m, least front minus back toe distance
    hip_height_min: float = math.nan  # m
    hip_angle_max: float = math.nan  # deg
    electrical_power: float = math.nan  # W: the hips' mean power / n_g + four motors' I^2 R
    run_time_100wh: float = math.nan  # min on 100 Wh
    cost_measure: str = "specific_resistance"
    performance_index: float = math.nan
    # one set of limits (robot/description.py's DriveRatings.limits): the peak hip speed
    # against the intermittent speed, the RMS against the continuous one (hip_speed_limit)
    hip_speed_rms: float = math.nan  # rad/s over the stride
    hip_speed_peak_limit: float = math.nan  # rad/s: intermittent input speed / reduction
    torque_demand: TorqueDemand = TorqueDemand.STRIDE  # what the sizing held
    # the parts and the electrical side (per motor)
    sensorless: bool = False  # the motor has no position sensing
    motor_voltage: float = math.nan  # V, nominal
    current_rms: float = math.nan  # A
    current_peak: float = math.nan  # A
    voltage_needed: float = math.nan  # V: k_e omega_motor + R I with the peaks at once
    # what gave the stride's hip demand (RMS and peak torque, peak and RMS speed, the power):
    # "template" (the massless-leg gait with the swing estimate) or "machine model" (the orbit
    # of the compiled multibody robot, design/on_machine.py; the template's figures kept here)
    demand_model: str = "template"
    template_hip_torque_rms: float = math.nan  # N m
    template_hip_torque_peak: float = math.nan  # N m
    template_hip_speed: float = math.nan  # rad/s, peak

    @property
    def torque_use(self) -> float:
        """The torque the sizing held over the continuous rating, with the safety factor: the
        RMS over the stride (``torque_demand`` STRIDE), or the mean (MEAN, the paper's);
        design.json's one ``torque_use`` (catalogue_ratings' is the same number with the
        CATALOGUE limits)."""
        if self.torque_demand == TorqueDemand.MEAN:
            return self.safety_factor * self.hip_torque / self.hip_torque_limit
        return self.rms_torque_use

    @property
    def mean_torque_use(self) -> float:
        """Mean stance torque over the continuous rating (the paper's check, no margin)."""
        return self.hip_torque / self.hip_torque_limit

    @property
    def rms_torque_use(self) -> float:
        """Safety factor x RMS torque over the continuous rating."""
        return self.safety_factor * self.hip_torque_rms / self.hip_torque_limit

    @property
    def peak_torque_use(self) -> float:
        """Safety factor x peak torque over the peak rating."""
        return self.safety_factor * self.hip_torque_peak / self.hip_torque_peak_limit

    @property
    def speed_use(self) -> float:
        """Peak hip speed over the intermittent speed limit."""
        return self.hip_speed / self.peak_speed_limit

    @property
    def rms_speed_use(self) -> float:
        """RMS hip speed over the continuous speed limit."""
        return self.hip_speed_rms / self.hip_speed_limit

    @property
    def peak_speed_limit(self) -> float:
        """The intermittent hip speed limit (the continuous one where it is not known)."""
        if math.isfinite(self.hip_speed_peak_limit):
            return self.hip_speed_peak_limit
        return self.hip_speed_limit

    @property
    def mass_budget(self) -> dict[str, float]:
        """kg: what the payload m - 4 (m_m + m_g) must hold: the four legs, a battery for
        BATTERY_MINUTES at the electrical power (BATTERY_WH_PER_KG, a Li-ion pack), and what
        is left for the frame, the electronics and the load."""
        legs = 4.0 * self.leg_mass
        battery = (
            self.electrical_power * BATTERY_MINUTES / 60.0 / BATTERY_WH_PER_KG
            if math.isfinite(self.electrical_power)
            else math.nan
        )
        return {
            "drives": self.drive_mass,
            "legs": legs,
            "battery": battery,
            "frame_electronics_load": self.payload - legs - battery,
        }

    @property
    def uses(self) -> dict[str, float]:
        """The drive's use ratios by name (RMS and peak torque, peak and RMS speed, the motor
        line of eq. 46)."""
        return {
            "rms torque": self.rms_torque_use,
            "peak torque": self.peak_torque_use,
            "peak speed": self.speed_use,
            "rms speed": self.rms_speed_use,
            "motor line (eq. 46)": self.motor_load,
        }

    @property
    def binding_use(self) -> str:
        """The largest of the drive's use ratios (``uses``)."""
        finite = {k: v for k, v in self.uses.items() if math.isfinite(v)}
        return max(finite, key=finite.__getitem__) if finite else ""

    def to_dict(self) -> dict:
        d = asdict(self)
        d.update(
            torque_demand=str(self.torque_demand),
            torque_use=self.torque_use,
            mean_torque_use=self.mean_torque_use,
            rms_torque_use=self.rms_torque_use,
            peak_torque_use=self.peak_torque_use,
            speed_use=self.speed_use,
            rms_speed_use=self.rms_speed_use,
            binding_use=self.binding_use,
            mass_budget=self.mass_budget,
            battery={"minutes": BATTERY_MINUTES, "wh_per_kg": BATTERY_WH_PER_KG},
        )
        return d

    def rows(self) -> list[tuple[str, str, str, str]]:
        """(parameter, symbol, value, unit) in the order of Table 4, then the rest."""
        f = _fmt
        budget = self.mass_budget
        return [
            ("Motor", "", f"{self.motor} ({self.motor_series})", ""),
            (
                "Position sensing (the hip servo needs it)",
                "",
                "none: sensorless (--allow-sensorless)" if self.sensorless else "yes",
                "",
            ),
            ("Gearhead", "", f"{self.gearhead} ({self.gearhead_series})", ""),
            ("Motor mass", "m_m", f(self.motor_mass), "kg"),
            ("Motor characteristic length", "s_m", f(self.motor_size * 1e3), "mm"),
            ("Reduction rate", "g_p", f(self.reduction), "-"),
            ("Gearhead efficiency", "n_g", f(self.efficiency), "-"),
            ("Robot mass", "m", f(self.robot_mass), "kg"),
            ("Maximum payload", "m_p = m - 4(m_m+m_g)", f(self.payload), "kg"),
            ("Leg relative stiffness", "r", f(self.r), "-"),
            ("Dimensionless hip separation", "p", f(self.p), "-"),
            ("Dimensionless pitch inertia", "j", f(self.j), "-"),
            ("Leg rest length", "l_0", f(self.leg_length * 1e3), "mm"),
            ("Leg spring stiffness (one leg)", "k", f(self.leg_stiffness), "N/m"),
            ("Body length (hip to hip)", "2d", f(self.body_length * 1e3), "mm"),
            ("Body pitch inertia", "J = j m d^2", f(self.inertia), "kg m^2"),
            ("Mass ratio", "M", f(self.mass_ratio), "-"),
            ("Length ratio", "L", f(self.length_ratio), "-"),
            ("Drive mass (four hips)", "4(m_m+m_g)", f(self.drive_mass), "kg"),
            (
                "The payload is all but the drives; it holds: legs (four) / battery for "
                f"{BATTERY_MINUTES:g} min ({BATTERY_WH_PER_KG:g} Wh/kg, at P_el) / what is left "
                "for the frame, electronics and load",
                "",
                f"{f(budget['legs'])} / {f(budget['battery'])} / "
                f"{f(budget['frame_electronics_load'])}",
                "kg",
            ),
            ("Binding limit", "", self._binding_text(), ""),
            ("Gait", "", f"{self.gait} {self.phases}{' stable' if self.stable else ''}", ""),
            ("Speed", "v", f(self.speed), "m/s"),
            (
                "Touchdown angles back / front",
                "gamma",
                f"{f(self.gamma_back)} / {f(self.gamma_front)}",
                "deg",
            ),
            ("Stride time", "T", f(self.stride_time), "s"),
            ("Losses per stride", "E", f(self.total_loss), "J"),
            ("Cost of locomotion", "e*, eq. (40)", f(self.cost_of_locomotion), "-"),
            ("Specific resistance", "E/(m g x)", f(self.specific_resistance), "-"),
            (
                "Toe gap (least) / body height (least)",
                "",
                f"{f(self.toe_gap * 1e3)} / {f(self.hip_height_min * 1e3)}",
                "mm",
            ),
            ("Hip angle range (largest)", "|phi|", f(self.hip_angle_max), "deg"),
            (
                "Leg mass / inertia about the hip (one leg)",
                "m_l / I_l",
                f"{f(self.leg_mass)} / {f(self.leg_inertia)}",
                "kg / kg m^2",
            ),
            ("Hip torque, mean in stance (passive estimate)", "tau", f(self.hip_torque), "N m"),
            (
                "Hip torque of the active gait (premise check)",
                "tau_a",
                f(self.active_hip_torque),
                "N m",
            ),
            ("Stride demand (torque, speed, power) from", "", self._demand_text(), ""),
            (
                "Hip torque RMS / continuous limit",
                "tau_rms",
                f"{f(self.hip_torque_rms)} / {f(self.hip_torque_limit)}",
                "N m",
            ),
            (
                "Hip torque peak / peak limit",
                "tau_pk",
                f"{f(self.hip_torque_peak)} / {f(self.hip_torque_peak_limit)}",
                "N m",
            ),
            (
                "Hip speed peak / intermittent limit",
                "omega_pk",
                f"{f(self.hip_speed)} / {f(self.peak_speed_limit)}",
                "rad/s",
            ),
            (
                "Hip speed RMS / continuous limit",
                "omega_rms",
                f"{f(self.hip_speed_rms)} / {f(self.hip_speed_limit)}",
                "rad/s",
            ),
            (
                f"Use: torque RMS / peak (x {f(self.safety_factor)}), speed RMS / peak",
                "",
                f"{f(self.rms_torque_use)} / {f(self.peak_torque_use)}, "
                f"{f(self.rms_speed_use)} / {f(self.speed_use)}",
                "-",
            ),
            ("Motor load, eq. (46)", "", f(self.motor_load), "-"),
            (
                "Motor current RMS / peak",
                "I",
                f"{f(self.current_rms)} / {f(self.current_peak)}",
                "A",
            ),
            (
                "Voltage needed at peak speed / motor nominal",
                "k_e omega_m + R I",
                f"{f(self.voltage_needed)} / {f(self.motor_voltage)}",
                "V",
            ),
            ("Electrical power (mean)", "P_el", f(self.electrical_power), "W"),
            ("Run time per 100 Wh", "", f(self.run_time_100wh), "min"),
            (
                "Performance index, eq. (56)",
                f"P.I. ({self.cost_measure.replace('_', ' ')})",
                f(self.performance_index),
                "-",
            ),
        ]

    def _demand_text(self) -> str:
        if self.demand_model != "machine model":
            return "the template (massless legs; the swing estimated)"
        f = _fmt
        return (
            f"the machine model's orbit (legs {f(self.leg_mass)} kg each, the rotors); the "
            f"template's RMS / peak torque {f(self.template_hip_torque_rms)} / "
            f"{f(self.template_hip_torque_peak)} N m, peak speed "
            f"{f(self.template_hip_speed)} rad/s"
        )

    def _binding_text(self) -> str:
        """One row for what binds: the drive rating used most (with its use) and whether a
        sizing limit of eqs. (51)-(52) bound the robot's ratios."""
        top = self.binding_use
        drive = f"{top} (use {_fmt(self.uses[top])})" if top else "n/a"
        sizing = self.binding_limit
        return drive + (
            "; sizing: no limit of eqs. (51)-(52) binds"
            if sizing in ("", "none")
            else f"; sizing: {sizing}"
        )


@dataclass(frozen=True)
class MachineInputs:
    """What the sheet takes beyond the template's sizing (torques in m g l0 per physical hip,
    lengths in l0, the hip angle in rad; the peak rating in N m at the gearhead output)."""

    torque_mean: float
    torque_active: float = math.nan
    torque_rms: float = math.nan
    torque_peak: float = math.nan
    peak_limit: float = math.nan
    safety_factor: float = 1.0
    leg_mass_fraction: float = 0.0
    leg_inertia: float = 0.0  # of m_leg l0^2
    toe_gap: float = math.nan
    hip_height: float = math.nan
    hip_angle: float = math.nan
    torque_constant: float = math.nan  # N m / A
    resistance: float = math.nan  # ohm
    cost_measure: str = "specific_resistance"
    speed_rms: float = math.nan  # sqrt(g / l0), the stride's RMS hip speed
    speed_peak_limit: float = math.nan  # rad/s at the hip: intermittent input speed / g_p
    voltage: float = math.nan  # V, the motor's nominal
    sensorless: bool = False
    torque_demand: TorqueDemand = TorqueDemand.STRIDE
    # the machine model's demand (design/on_machine.py): the four drives' net mean hip power
    # (m g l0 / sqrt(l0 / g); NaN: the template's losses over the stride) and the template's
    # (RMS torque, peak torque, peak speed) it replaced
    power: float = math.nan
    torque_rms_all: float = math.nan  # m g l0: over the four drives (copper; NaN: torque_rms)
    demand_model: str = "template"
    template: tuple[float, float, float] = (math.nan, math.nan, math.nan)


def _fmt(x: float) -> str:
    return "nan" if not math.isfinite(x) else f"{x:.4g}"


def _item(a) -> float:
    return float(np.asarray(a).reshape(-1)[0])


def build_sheet(
    fixed_point: FixedPoint,
    energetics: Energetics,
    sizing: Sizing,
    factors: ScalingFactors,
    *,
    drive_names: tuple[str, str, str, str] = ("custom", "", "custom", ""),
    g: float = GRAVITY,
    performance_index: float = math.nan,
    machine: MachineInputs | None = None,
) -> DesignSheet:
    """The sheet of one sized robot (``sizing`` of a single drive, any 0-d or 1-element shape).

    ``factors`` are those the sizing used (a per-pair set holds 1-element arrays);
    ``drive_names`` = (motor id, motor series, gearhead id, gearhead series); ``machine``: the
    stride's torque and geometry (design/checks.py), the drive's peak rating and motor data."""
    s = {
        k: _item(getattr(sizing, k))
        for k in (
            "target_mass",
            "motor_mass",
            "motor_size",
            "reduction",
            "efficiency",
            "hip_torque",
            "hip_speed",
            "mass_ratio",
            "length_ratio",
            "length_ratio_min",
            "mass_ratio_max",
            "robot_mass",
            "payload",
            "leg_length",
            "leg_stiffness",
            "body_length",
            "inertia",
        )
    }
    shape = fixed_point.shape
    m, l0 = s["robot_mass"], s["leg_length"]
    time_scale, speed_scale = math.sqrt(l0 / g), math.sqrt(g * l0)
    energy_scale = m * g * l0
    i_g, n_g = s["reduction"], s["efficiency"]
    tau_max, omega_g = _item(factors.tau_max), _item(factors.omega_g)
    targets = fixed_point.targets
    motor, motor_series, gearhead, gearhead_series = drive_names
    mech = machine or MachineInputs(torque_mean=energetics.hip_torque)
    tau_mean, tau_rms = mech.torque_mean * energy_scale, mech.torque_rms * energy_scale
    stride_time = fixed_point.stride_time * time_scale
    mean_power = energetics.total_loss * energy_scale / stride_time
    # motor current I = (hip torque / (i_g n_g)) / k_t; four motors
    tau_all = mech.torque_rms_all * energy_scale if math.isfinite(mech.torque_rms_all) else tau_rms
    copper = 4.0 * mech.resistance * (tau_all / (i_g * n_g * mech.torque_constant)) ** 2
    hip_power = mech.power * energy_scale / time_scale if math.isfinite(mech.power) else mean_power
    electrical = hip_power / n_g + copper
    per_amp = i_g * n_g * mech.torque_constant  # hip torque per ampere
    tau_peak = mech.torque_peak * energy_scale
    hip_speed = s["hip_speed"] / time_scale
    voltage = mech.torque_constant * i_g * hip_speed + mech.resistance * tau_peak / per_amp
    return DesignSheet(
        motor=str(motor),
        motor_series=str(motor_series),
        gearhead=str(gearhead),
        gearhead_series=str(gearhead_series),
        motor_mass=s["motor_mass"],
        motor_size=s["motor_size"],
        reduction=i_g,
        efficiency=n_g,
        r=shape.r,
        p=shape.p,
        j=shape.j,
        mass_ratio=s["mass_ratio"],
        length_ratio=s["length_ratio"],
        length_ratio_min=s["length_ratio_min"],
        mass_ratio_max=s["mass_ratio_max"],
        binding_limit=str(np.asarray(sizing.binding_limit).reshape(-1)[0]),
        target_mass=s["target_mass"],
        robot_mass=m,
        payload=s["payload"],
        drive_mass=m - s["payload"],
        leg_length=l0,
        leg_stiffness=s["leg_stiffness"],
        half_hip_separation=shape.p * l0,
        body_length=s["body_length"],
        inertia=s["inertia"],
        gravity=g,
        gait=fixed_point.gait,
        phases=fixed_point.phases,
        stable=bool(fixed_point.stable),
        apex_height=targets.apex_height * l0,
        froude=targets.froude,
        speed=targets.froude * speed_scale,
        pitch_rate=targets.pitch_rate / time_scale,
        gamma_back=math.degrees(fixed_point.gamma_back),
        gamma_front=math.degrees(fixed_point.gamma_front),
        stride_time=stride_time,
        stride_length=fixed_point.distance * l0,
        mechanical_loss=energetics.mechanical_loss * energy_scale,
        ground_loss=energetics.ground_loss * energy_scale,
        total_loss=energetics.total_loss * energy_scale,
        mean_power=mean_power,
        cost_of_locomotion=energetics.cost_of_locomotion,
        specific_resistance=energetics.specific_resistance,
        hip_torque=tau_mean,
        hip_torque_limit=tau_max * s["motor_mass"] * g * s["motor_size"] * i_g * n_g,
        hip_speed=s["hip_speed"] / time_scale,
        hip_speed_limit=omega_g * math.sqrt(g / s["motor_size"]) / i_g,
        motor_load=_item(sizing.motor_load),
        active_hip_torque=mech.torque_active * energy_scale,
        hip_torque_rms=tau_rms,
        hip_torque_peak=mech.torque_peak * energy_scale,
        hip_torque_peak_limit=mech.peak_limit,
        safety_factor=mech.safety_factor,
        leg_mass=mech.leg_mass_fraction * m,
        leg_inertia=mech.leg_inertia * mech.leg_mass_fraction * m * l0 * l0,
        toe_gap=mech.toe_gap * l0,
        hip_height_min=mech.hip_height * l0,
        hip_angle_max=math.degrees(mech.hip_angle),
        electrical_power=electrical,
        run_time_100wh=100.0 * 60.0 / electrical if electrical > 0 else math.nan,
        cost_measure=mech.cost_measure,
        performance_index=float(performance_index),
        hip_speed_rms=mech.speed_rms / time_scale,
        hip_speed_peak_limit=mech.speed_peak_limit,
        torque_demand=mech.torque_demand,
        sensorless=bool(mech.sensorless),
        motor_voltage=mech.voltage,
        current_rms=tau_rms / per_amp,
        current_peak=tau_peak / per_amp,
        voltage_needed=voltage,
        demand_model=mech.demand_model,
        template_hip_torque_rms=mech.template[0] * energy_scale,
        template_hip_torque_peak=mech.template[1] * energy_scale,
        template_hip_speed=mech.template[2] / time_scale,
    )
