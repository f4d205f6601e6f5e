"""The MJCF model from the robot description: it loads in a fresh MjModel, and its masses,
inertias, stiffness, damping, gear, armature and limits read back from the compiled model equal
the description's; the hip-axis inertia from MuJoCo's own mass matrix is the leg model's."""

import json
import math

import mujoco
import numpy as np
import pytest

from quadbound.machine.mjcf import NOT_IN_CATALOGUE, mjcf_string, write_design_mjcf
from quadbound.robot import RobotDescription
from quadbound.robot.build import description_of, drive_ratings, read_design
from quadbound.serialize import json_safe

# robot.xml holds MuJoCo's 6 significant digits
XML = 1e-5


def _model(desc):
    return mujoco.MjModel.from_xml_string(mjcf_string(desc))


def test_robot_xml_matches_the_description(design_dir, sheet):
    path = write_design_mjcf(design_dir)
    m = mujoco.MjModel.from_xml_path(str(path))
    desc = description_of(read_design(design_dir))
    assert m.nq == 7 and m.nu == 2
    mass, J, d, l0 = (sheet[k] for k in ("robot_mass", "inertia", "half_hip_separation",
                                         "leg_length"))  # fmt: skip
    assert desc.leg.mass == pytest.approx(sheet["leg_mass"], rel=1e-12)  # per physical leg
    assert sum(m.body_mass) == pytest.approx(mass, rel=XML)
    torso = m.body("torso").id
    for thigh, foot in (("thigh_b", "foot_b"), ("thigh_f", "foot_f")):
        b, f = m.body(thigh).id, m.body(foot).id
        # a virtual leg is two physical legs
        assert m.body_mass[b] + m.body_mass[f] == pytest.approx(2 * desc.leg.mass, rel=XML)
        assert m.body_mass[f] == pytest.approx(2 * desc.leg.foot_mass, rel=XML)
        assert abs(m.body_pos[b][0]) == pytest.approx(d, rel=XML)  # hips at +-d
    # pitch inertia: the torso's plus the four legs' mass at the hips = the sheet's J = j m d^2
    # (J = j m d^2 of a computed sheet is tested in tests/design; here J is the fixture's own)
    assert m.body_inertia[torso][1] + 4 * desc.leg.mass * d**2 == pytest.approx(J, rel=XML)
    # leg: rest length l0 to the toe's lowest point, virtual leg 2k, damping b* m / t_s
    foot = m.body("foot_b").id
    radius = m.geom_size[m.geom("toe_b").id][0]
    assert -m.body_pos[foot][2] + radius == pytest.approx(l0, rel=XML)
    leg = m.joint("leg_b").id
    assert m.jnt_stiffness[leg] == pytest.approx(2 * sheet["leg_stiffness"], rel=XML)
    ts = math.sqrt(l0 / sheet["gravity"])
    b_star = sheet["inputs"]["leg_damping"]
    assert m.dof_damping[m.jnt_dofadr[leg]] == pytest.approx(b_star * mass / ts, rel=XML)
    # hips: gear = the reduction, limits from the catalogue ratings (two drives per leg)
    assert list(m.actuator_gear[:, 0]) == pytest.approx([sheet["reduction"]] * 2, rel=XML)
    from quadbound.drive import load_motors

    motors = load_motors()
    row = int(np.flatnonzero(motors.order_codes == sheet["motor"])[0])
    stall = motors.stall_torque_Nm[row]  # at the motor: ctrl is the two motors' torque x n_g
    assert m.actuator_ctrlrange[0][1] == pytest.approx(2 * sheet["efficiency"] * stall, rel=XML)
    assert m.actuator_forcerange[0][1] * sheet["reduction"] == pytest.approx(2 * 3.5, rel=XML)
    if not math.isfinite(desc.drive.rotor_inertia):
        assert m.dof_armature[m.jnt_dofadr[m.joint("hip_b").id]] == 0.0
        assert NOT_IN_CATALOGUE in path.read_text()


@pytest.mark.parametrize("fraction", [0.005, 0.03, 0.08])
def test_hip_axis_inertia_is_the_leg_models(sheet, fraction):
    """The leg subtree's inertia about the hip, read off MuJoCo's mass matrix with the leg
    straight (less the armature), is the description's (two legs), within robot.xml's digits;
    so are its first mass moment (the gravity torque of a horizontal leg) and the COM."""
    desc = description_of(sheet, leg_mass=fraction)
    m = _model(desc)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    hip = m.jnt_dofadr[m.joint("hip_b").id]
    arm = m.dof_armature[hip]
    assert M[hip, hip] - arm == pytest.approx(2 * desc.leg.inertia, rel=XML)
    assert desc.leg.inertia == pytest.approx(0.2 * desc.leg.mass * desc.leg_length**2)
    # the leg horizontal (hip at 90 deg): gravity's torque on the hip is m_leg g c per leg
    d.qpos[hip] = math.pi / 2
    mujoco.mj_forward(m, d)
    moment = 2 * desc.leg.mass * desc.gravity * desc.leg.com
    assert abs(d.qfrc_bias[hip]) == pytest.approx(moment, rel=XML)


def test_description_round_trips_through_design_json(sheet):
    desc = description_of(sheet, leg_mass=0.03, leg_inertia=0.21, foot_mass=0.12)
    text = json.dumps(json_safe(desc.to_dict()), allow_nan=False)
    back = RobotDescription.from_dict(json.loads(text))
    assert json.dumps(json_safe(back.to_dict())) == json.dumps(json_safe(desc.to_dict()))
    assert description_of({**sheet, "robot": json.loads(text)}).leg == desc.leg
    # a rigid ground (inf) survives JSON's null
    rigid = desc.to_dict()
    rigid["losses"] = {**rigid["losses"], "ground_stiffness": None}
    assert math.isinf(RobotDescription.from_dict(rigid).losses.ground_stiffness)


def test_leg_options_replace_the_files_leg(design_dir):
    m = mujoco.MjModel.from_xml_path(str(write_design_mjcf(design_dir, leg_mass=0.01)))
    leg = 0.01 * 10.0
    assert m.body_mass[m.body("foot_f").id] == pytest.approx(2 * 0.1 * leg, rel=XML)
    assert m.body_mass[m.body("thigh_f").id] == pytest.approx(2 * 0.9 * leg, rel=XML)


@pytest.mark.parametrize(
    ("leg", "message"),
    [
        ({"leg_mass": 0.3}, "leg_mass = 0.3 is invalid"),
        ({"leg_inertia": -0.1}, "leg_inertia = -0.1 is invalid"),
        ({"foot_mass": 1.5}, "foot_mass = 1.5 is invalid"),
        ({"leg_inertia": 0.01}, "leg_inertia = 0.01 .* at least"),  # less than its foot has
    ],
)
def test_impossible_legs_are_refused(sheet, leg, message):
    from quadbound.errors import ParameterError

    with pytest.raises(ParameterError, match=message):
        description_of(sheet, **leg)


def test_massless_legs_have_no_mujoco_model(sheet):
    from quadbound.errors import ParameterError

    with pytest.raises(ParameterError, match="MuJoCo's legs need mass"):
        mjcf_string(description_of(sheet, leg_mass=0.0))


def test_ground_contact_is_the_design_ground(design_dir, sheet):
    from quadbound.machine.ground import contact_law

    m = mujoco.MjModel.from_xml_path(str(write_design_mjcf(design_dir)))
    w = m.body_invweight0[m.body("foot_b").id, 0]
    k, b, _ = contact_law(m.pair_solref[0], m.pair_solimp[0], w)
    mass, l0, g = sheet["robot_mass"], sheet["leg_length"], sheet["gravity"]
    r_g, tau_g = sheet["inputs"]["ground_stiffness"], sheet["inputs"]["ground_time_constant"]
    assert k == pytest.approx(r_g * mass * g / l0, rel=XML)
    assert b == pytest.approx(tau_g * math.sqrt(l0 / g) * k, rel=XML)


def test_drive_ratings_are_found_by_the_order_code_the_sheet_names(sheet):
    """A sheet names what to order (a part number or a designation): the ratings are those of
    the catalogue row with that order code (at the output: x g_p n_g)."""
    from quadbound.drive import load_motors

    motors = load_motors()
    i = int(np.flatnonzero(motors.id_kind == "designation")[0])
    named = {**sheet, "motor": str(motors.order_codes[i])}
    drive = drive_ratings(named)
    gn = sheet["reduction"] * sheet["efficiency"]
    assert drive.stall_torque == pytest.approx(motors.stall_torque_Nm[i] * gn, rel=1e-12)
    assert drive.torque_constant == pytest.approx(motors.torque_constant_Nm_per_A[i], rel=1e-12)


def test_legs_weigh_what_the_design_assumed(sheet):
    """A design.json without its robot (an older file) is described from its sheet."""
    sheet = {k: v for k, v in sheet.items() if k != "robot"}
    assert description_of(sheet).leg.mass == pytest.approx(sheet["leg_mass"])  # per leg, kg
    heavy = description_of({**sheet, "leg_mass": 0.05 * sheet["robot_mass"]})
    assert heavy.leg.mass == pytest.approx(0.05 * sheet["robot_mass"])
    given = description_of({**sheet, "leg_mass": 1.0}, leg_mass=0.02)
    assert given.leg.mass == pytest.approx(0.02 * sheet["robot_mass"])
