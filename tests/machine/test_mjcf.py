"""The MJCF model: it loads in a fresh MjModel, and its masses, inertia, stiffness, damping,
gear, armature and limits read back from the compiled model equal the design sheet's."""

import math

import mujoco
import numpy as np
import pytest

from quadbound.machine.mjcf import (
    NOT_IN_CATALOGUE,
    drive_from_sheet,
    read_design,
    spec_from_sheet,
    write_design_mjcf,
)


def test_robot_xml_matches_the_sheet(design_dir, sheet):
    path = write_design_mjcf(design_dir)
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.nq == 7 and m.nu == 2
    mass, J, d, l0 = (sheet[k] for k in ("robot_mass", "inertia", "half_hip_separation",
                                         "leg_length"))  # fmt: skip
    assert sum(m.body_mass) == pytest.approx(mass, rel=1e-12)
    torso, legs = m.body("torso").id, [m.body(n).id for n in ("thigh_b", "thigh_f")]
    leg_mass = 0.01 * mass
    for b, foot in zip(legs, ("foot_b", "foot_f"), strict=True):
        assert m.body_mass[b] + m.body_mass[m.body(foot).id] == pytest.approx(leg_mass)
        assert abs(m.body_pos[b][0]) == pytest.approx(d)  # hips at +-d
    # pitch inertia: the torso's plus the legs' mass at the hips = the sheet's J = j m d^2
    assert m.body_inertia[torso][1] + 2 * leg_mass * d**2 == pytest.approx(J, rel=1e-12)
    assert pytest.approx(sheet["j"] * mass * d**2) == J
    # leg: rest length l0 to the toe's lowest point, virtual leg 2k, damping b* m / t_s
    foot = m.body("foot_b").id
    radius = m.geom_size[m.geom("toe_b").id][0]
    assert -m.body_pos[foot][2] + radius == pytest.approx(l0)
    leg = m.joint("leg_b").id
    assert m.jnt_stiffness[leg] == pytest.approx(2 * sheet["leg_stiffness"], rel=1e-12)
    ts = math.sqrt(l0 / sheet["gravity"])
    b_star = sheet["inputs"]["leg_damping"]
    assert m.dof_damping[m.jnt_dofadr[leg]] == pytest.approx(b_star * mass / ts, rel=1e-12)
    # hips: gear = the reduction, limits from the catalogue ratings (two drives per leg)
    assert list(m.actuator_gear[:, 0]) == pytest.approx([sheet["reduction"]] * 2)
    eta = sheet["efficiency"]
    assert m.actuator_ctrlrange[0][1] == pytest.approx(2 * eta * 0.612)  # stall torque 323219
    assert m.actuator_forcerange[0][1] * sheet["reduction"] == pytest.approx(2 * 3.5)  # GP 22
    # no rotor inertia in the shipped catalogue: armature 0, and the model says so
    spec = spec_from_sheet(read_design(design_dir))
    if spec.drive.rotor_inertia_source == NOT_IN_CATALOGUE:
        assert m.dof_armature[m.jnt_dofadr[m.joint("hip_b").id]] == 0.0
        assert NOT_IN_CATALOGUE in path.read_text()


def test_ground_contact_is_the_design_ground(design_dir, sheet):
    from quadbound.machine.ground import contact_law

    m = mujoco.MjModel.from_xml_path(str(write_design_mjcf(design_dir)))
    w = m.body_invweight0[m.body("foot_b").id, 0]
    k, b, _ = contact_law(m.pair_solref[0], m.pair_solimp[0], w)
    mass, l0, g = sheet["robot_mass"], sheet["leg_length"], sheet["gravity"]
    r_g, tau_g = sheet["inputs"]["ground_stiffness"], sheet["inputs"]["ground_time_constant"]
    assert k == pytest.approx(r_g * mass * g / l0, rel=1e-9)
    assert b == pytest.approx(tau_g * math.sqrt(l0 / g) * k, rel=1e-9)


def test_leg_mass_option(design_dir):
    m = mujoco.MjModel.from_xml_path(str(write_design_mjcf(design_dir, leg_mass_fraction=0.001)))
    assert m.body_mass[m.body("foot_f").id] == pytest.approx(0.0005 * 10.0)


def test_drive_ratings_are_found_by_the_order_code_the_sheet_names(sheet):
    """A sheet names what to order (a part number or a designation): the ratings are those of
    the catalogue row with that order code."""
    from quadbound.drive import load_motors

    motors = load_motors()
    i = int(np.flatnonzero(motors.id_kind == "designation")[0])
    named = {**sheet, "motor": str(motors.order_codes[i])}
    drive = drive_from_sheet(named)
    assert drive.stall_torque == pytest.approx(motors.stall_torque_Nm[i], rel=1e-12)
    assert drive.motor_continuous_torque == pytest.approx(motors.max_cont_torque_Nm[i], rel=1e-12)


def test_legs_weigh_what_the_design_assumed(sheet):
    light = spec_from_sheet({k: v for k, v in sheet.items() if k != "leg_mass"})
    assert light.leg_mass_fraction == pytest.approx(0.01)
    heavy = spec_from_sheet({**sheet, "leg_mass": 0.05 * sheet["robot_mass"]})
    assert heavy.leg_mass_fraction == pytest.approx(0.1)  # two physical legs to a virtual leg
    given = spec_from_sheet({**sheet, "leg_mass": 1.0}, leg_mass_fraction=0.02)
    assert given.leg_mass_fraction == 0.02
