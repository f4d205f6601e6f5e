"""What ``quadbound verify`` measured and concluded (:class:`VerifyResult`): verify.json's
content as a frozen type, ``to_dict()`` the file key for key."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

UNITS = (
    "apex states dimensionless (y/l0, theta rad, xdot/sqrt(g l0), thetadot sqrt(l0/g)); hip "
    "torque N m and speed rad/s per physical hip; energy J per stride (net hip work of the four "
    "drives)"
)

# fields whose entries are verify.json's own keys (the 3-D run's), not one key each
_SPLICED = ("lateral", "three_d")
# fields known once the figures and the report are written; till then not in to_dict
_LATE = ("timings", "total_time")


@dataclass(frozen=True)
class VerifyResult:
    """A run of the designed robot in MuJoCo (:func:`quadbound.machine.verify.verify`).

    The verdict (``passed``, its ``reasons``, the drive's ``margins``, the ``binding`` rating),
    the run (apexes, errors to the law's fixed point, hip torque and speed, energy per stride,
    the inputs), the stride law and its calibration, the electrical side beside the design
    model's, and the solver's statistics; units in ``units``. ``lateral`` (3-D: the largest
    |roll|, yaw and lateral drift, their limit, per stride) and ``three_d`` (3-D: perturbation,
    basin, abduction, lateral laws, the 3-D calibration) are empty for the planar robot; their
    entries are keys of verify.json themselves. ``timings`` and ``total_time``: None until the
    figures are written.
    """

    design: str
    passed: bool
    reasons: list
    margins: dict
    binding: str
    strides_requested: int
    strides_completed: int
    fell: bool
    reason: str
    apex_states: list
    start_apex: list
    fixed_point_apex: list
    template_apex: list
    apex_error_per_stride: list
    converged_after: int | None
    converged_below: float
    apex_error_band: dict | None  # verdict.error_band: RMS and max over strides 10..
    law: str
    swing: str
    calibration: dict | None
    machine_orbit: dict | None  # the machine model's orbit (law "machine"), else None
    passive_first_stride_error: float | None
    first_stride_error: float | None
    hip_torque_peak: float
    hip_torque_rms: float
    hip_speed_peak: float
    hip_speed_rms: float
    hip_torque_applied_peak: float
    hip: dict
    saturated_fraction: list
    limits: dict
    within_limits: bool
    limit_violations: list
    on_designed_gait: bool
    gait: dict
    calibration_ok: bool | None
    electrical: dict
    model: dict
    energy_per_stride: list
    positive_work_per_stride: list
    template_loss_per_stride: float
    inputs_per_stride: list
    nominal_inputs: list
    controller: str
    spectral_radius: float
    torque_sign: list
    timestep: float
    steps: int
    steps_per_second: float
    steps_per_cpu_second: float
    run_time: float
    controller_time: float
    leg_mass: float
    leg: dict
    rotor_inertia: str
    notes: list
    robot_model: str
    lateral: dict = field(default_factory=dict)
    three_d: dict = field(default_factory=dict)
    units: str = UNITS
    timings: dict | None = None
    total_time: float | None = None

    def to_dict(self) -> dict:
        """verify.json: a key per field in their order, ``lateral`` and ``three_d`` spliced in,
        ``timings`` and ``total_time`` once set."""
        out: dict = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _SPLICED:
                out.update(value)
            elif not (f.name in _LATE and value is None):
                out[f.name] = value
        return out

    @property
    def machine_demand(self) -> dict[str, float]:
        """The machine model's orbit's hip demand per physical hip (the larger leg's each:
        torque_rms, torque_peak N m; speed_peak, speed_rms rad/s; power W, the four drives');
        empty without an orbit."""
        orbit = self.machine_orbit or {}
        return dict(orbit["demand_si"]) if orbit.get("status") == "ok" else {}
