import json
import shutil
from pathlib import Path

import pytest

from quadbound.page import Block, Html, Page

# `quadbound design` defaults as of 2026-12-23, trimmed (r 25, p 0.25; the default design is
# r 28 since the ranking keeps to the shapes that reach the target mass)
DESIGN10 = Path(__file__).with_name("design10.json")


# verify.json's keys, in order (those of verify's result when it was a dict): the planar robot's
VERIFY_JSON_KEYS = [
    "design", "passed", "reasons", "margins", "binding", "strides_requested",
    "strides_completed", "fell", "reason", "apex_states", "start_apex", "fixed_point_apex",
    "template_apex", "apex_error_per_stride", "converged_after", "converged_below",
    "apex_error_band", "law",
    "swing", "calibration", "machine_orbit", "passive_first_stride_error", "first_stride_error",
    "hip_torque_peak", "hip_torque_rms", "hip_speed_peak", "hip_speed_rms",
    "hip_torque_applied_peak", "hip", "saturated_fraction", "limits", "within_limits",
    "limit_violations", "on_designed_gait", "gait", "calibration_ok", "electrical", "model",
    "energy_per_stride", "positive_work_per_stride", "template_loss_per_stride",
    "inputs_per_stride", "nominal_inputs", "controller", "spectral_radius", "torque_sign",
    "timestep", "steps", "steps_per_second", "steps_per_cpu_second", "run_time",
    "controller_time", "leg_mass", "leg", "rotor_inertia", "notes", "robot_model", "units",
    "timings", "total_time",
]  # fmt: skip


@pytest.fixture
def design_dir(tmp_path) -> Path:
    """A design folder holding the default 10 kg design's design.json (no report)."""
    folder = tmp_path / "design"
    folder.mkdir()
    shutil.copy(DESIGN10, folder / "design.json")
    return folder


def write_page(folder: Path) -> Page:
    """A design's page in ``folder`` (page.json, index.html), as the report writes it: a
    headline, the verdict box after it, no run yet."""
    page = Page(
        title="quadbound design, 10 kg",
        heading="report",
        style="",
        body=(Block("headline", (Html("<p id='headline'>the design</p>"),)),),
        verdict_after="headline",
    )
    page.write(folder)
    return page


@pytest.fixture
def sheet() -> dict:
    return json.loads(DESIGN10.read_text())


def split_leg(virtual_fraction: float, foot_radius: float = 0.005) -> dict:
    """LegModel.of_robot's ratios for a virtual leg of ``virtual_fraction`` of the robot's mass
    split half at the hip and half in the foot (the model the agreement tests measured)."""
    lc = 1.0 - foot_radius
    least = 0.5 * lc * lc + 0.2 * foot_radius**2
    return dict(mass=0.5 * virtual_fraction, foot_mass=0.5, com=0.5 * lc,
                inertia=least * (1 + 1e-9), foot_radius=foot_radius)  # fmt: skip
