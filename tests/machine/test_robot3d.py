"""The 3-D robot: robot3d.xml (four legs, a free torso) and robot.urdf from the same robot
description; their masses, inertias, springs and limits against the description and each other
(robot.urdf loaded with MuJoCo's own URDF import)."""

import math

import mujoco
import numpy as np
import pytest

from quadbound.machine.mjcf import mjcf_string, torso_inertia_3d, write_design_mjcf
from quadbound.machine.urdf import urdf_string, write_design_urdf
from quadbound.robot.build import description_of, read_design

XML = 1e-5  # robot3d.xml holds MuJoCo's 6 significant digits
LEGS = ("bl", "br", "fl", "fr")


@pytest.fixture
def desc(sheet):
    return description_of(sheet, leg_mass=0.03)


@pytest.fixture
def model(desc):
    return mujoco.MjModel.from_xml_string(mjcf_string(desc, model="3d"))


def _full_inertia(m, body: int) -> np.ndarray:
    """A body's inertia matrix in its body frame (MuJoCo stores principal axes and a quat)."""
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, m.body_iquat[body])
    R = R.reshape(3, 3)
    return R @ np.diag(m.body_inertia[body]) @ R.T


def test_robot3d_is_the_description(desc, model):
    m = model
    assert m.nq == 7 + 8 and m.nu == 4 and m.njnt == 9
    assert sum(m.body_mass) == pytest.approx(desc.mass, rel=1e-2)
    torso = m.body("torso").id
    J_torso = desc.inertia - 4 * desc.leg.mass * desc.half_hip_separation**2
    assert _full_inertia(m, torso)[1, 1] == pytest.approx(J_torso, rel=3e-2)
    roll, pitch, yaw = torso_inertia_3d(desc)
    assert _full_inertia(m, torso).diagonal() == pytest.approx([roll, pitch, yaw], rel=XML)
    assert roll + pitch >= yaw and roll + yaw >= pitch and pitch + yaw >= roll
    d, w = desc.half_hip_separation, desc.hip_width
    for name in LEGS:
        leg = m.joint(f"leg_{name}").id
        assert m.jnt_stiffness[leg] == pytest.approx(desc.leg_stiffness, rel=XML)  # one leg
        thigh, foot = m.body(f"thigh_{name}").id, m.body(f"foot_{name}").id
        assert m.body_mass[thigh] + m.body_mass[foot] == pytest.approx(desc.leg.mass, rel=XML)
        x, y, _ = m.body_pos[thigh]
        assert abs(x) == pytest.approx(d, rel=XML) and abs(y) == pytest.approx(w / 2, rel=XML)
        act = m.actuator(f"hip_{name}").id
        assert m.actuator_forcerange[act][1] * m.actuator_gear[act][0] == pytest.approx(
            desc.drive.peak_torque, rel=XML
        )
    # the ground under each toe is half the virtual leg's
    from quadbound.machine.ground import contact_law

    w0 = m.body_invweight0[m.body("foot_bl").id, 0]
    k, b, _ = contact_law(m.pair_solref[0], m.pair_solimp[0], w0)
    assert k == pytest.approx(desc.virtual_ground[0] / 2, rel=XML)


def test_hip_axis_inertia_of_a_3d_leg_is_the_leg_models(desc, model):
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, M)
    hip = model.jnt_dofadr[model.joint("hip_fl").id]
    assert M[hip, hip] - model.dof_armature[hip] == pytest.approx(desc.leg.inertia, rel=XML)


def test_urdf_loads_in_mujoco_with_robot3ds_bodies_and_limits(desc, model):
    u = mujoco.MjModel.from_xml_string(urdf_string(desc))
    m = model
    assert sum(u.body_mass) == pytest.approx(sum(m.body_mass), rel=XML)
    for body in ("torso", *(f"{p}_{n}" for p in ("thigh", "foot") for n in LEGS)):
        a, b = u.body(body).id, m.body(body).id
        assert u.body_mass[a] == pytest.approx(m.body_mass[b], rel=XML)
        np.testing.assert_allclose(_full_inertia(u, a), _full_inertia(m, b), rtol=XML,
                                   atol=1e-9 * desc.mass * desc.leg_length**2)  # fmt: skip
        np.testing.assert_allclose(u.body_ipos[a], m.body_ipos[b], atol=1e-6 * desc.leg_length)
    for name in LEGS:
        hu, hm = u.joint(f"hip_{name}"), m.joint(f"hip_{name}")
        np.testing.assert_allclose(u.jnt_pos[hu.id], m.jnt_pos[hm.id], atol=1e-9)
        assert u.jnt_actfrcrange[hu.id][1] == pytest.approx(desc.drive.peak_torque, rel=1e-12)
        lu, lm = u.joint(f"leg_{name}").id, m.joint(f"leg_{name}").id
        np.testing.assert_allclose(u.jnt_range[lu], m.jnt_range[lm], rtol=XML)
        assert u.dof_damping[u.jnt_dofadr[lu]] == pytest.approx(
            m.dof_damping[m.jnt_dofadr[lm]], rel=XML
        )


def test_the_design_folder_gets_both_files(design_dir):
    xml = write_design_mjcf(design_dir, model="3d")
    urdf = write_design_urdf(design_dir, hip_width=0.5)
    assert xml.name == "robot3d.xml" and urdf.name == "robot.urdf"
    u = mujoco.MjModel.from_xml_path(str(urdf))
    m = mujoco.MjModel.from_xml_path(str(xml))
    l0 = description_of(read_design(design_dir)).leg_length
    assert u.body_pos[u.body("thigh_fl").id][1] == pytest.approx(0.25 * l0, rel=1e-12)
    assert m.body_pos[m.body("thigh_fl").id][1] == pytest.approx(0.33 * l0, rel=XML)  # default


@pytest.mark.parametrize("width", [0.0, -0.3, 2.5, math.nan])
def test_a_bad_hip_width_is_refused(sheet, width):
    from quadbound.errors import ParameterError

    with pytest.raises(ParameterError, match="hip_width"):
        description_of(sheet, hip_width=width)
