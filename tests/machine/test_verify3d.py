"""The 3-D robot in MuJoCo (verify --model 3d): its runner's view equals the planar one's at a
symmetric state, its strides the planar robot's when started without lateral motion, and
verify3d.json carries the lateral metrics."""

import json
import math
import shutil

import numpy as np
import pytest
from typer.testing import CliRunner

from quadbound.cli import app
from quadbound.machine.model3d import Machine3D, attitude, snapshot_from_planar
from quadbound.machine.run import run
from quadbound.machine.verify import verify
from quadbound.machine.verify3d import basin_starts
from quadbound.machine.verify3d_report import write_section
from quadbound.machine.verify_report import write_section as planar_section

from .conftest import DESIGN10, VERIFY_JSON_KEYS, write_page

APEX_AGREEMENT = 2e-3  # issue 24: the symmetric 3-D run's sagittal apexes against the planar's


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """A design folder whose planar verify has run (its calibration cached): the planar run's
    verify.json, the folder, and the calibration's law and snapshot."""
    folder = tmp_path_factory.mktemp("robot3d") / "design"
    folder.mkdir()
    shutil.copy(DESIGN10, folder / "design.json")
    planar = verify(folder, 10, figures=False, law_kind="calibrated")
    return folder, planar


def _setting(folder):
    """The planar and 3-D machines, the calibrated law, its snapshot and the run options, as
    verify builds them (the calibration read from the folder's cache)."""
    from quadbound.machine import verify as v

    captured = {}

    def spy(machine, law, strides, limits, signs, **options):
        captured.update(machine=machine, law=law, limits=limits, signs=signs, options=options)
        return real(machine, law, strides, limits, signs, **options)

    real = v.run
    v.run = spy
    try:
        v.verify(folder, 1, figures=False, law_kind="calibrated")
    finally:
        v.run = real
    return captured


def _three_d(folder) -> Machine3D:
    from quadbound.machine.mjcf import write_design_mjcf

    return Machine3D.from_xml(write_design_mjcf(folder, model="3d"))


def _pose(machine):
    """(x, z, pitch, phi_back, s_back, phi_front, s_front) of either model."""
    q = machine.d.qpos
    if machine.kind == "planar":
        return np.array(q[:7])
    _, th, _ = attitude(q[3:7])
    return np.array([q[0], q[2], th, q[7], q[8], q[11], q[12]])


def test_the_3d_readers_view_is_the_planar_one_at_a_symmetric_state(calibrated):
    folder, _ = calibrated
    s = _setting(folder)
    planar = s["machine"]
    snap = s["options"]["resume"]
    three = _three_d(folder)
    converted = snapshot_from_planar(planar, snap, three)
    three.mujoco.mj_setState(three.m, three.d, converted["state"],
                             three.mujoco.mjtState.mjSTATE_INTEGRATION)  # fmt: skip
    three.mujoco.mj_forward(three.m, three.d)
    planar.mujoco.mj_forward(planar.m, planar.d)
    np.testing.assert_allclose(_pose(three), _pose(planar), rtol=0, atol=1e-12)
    a, b = planar.reader(), three.reader()
    y, vz, th, thd, phi, w, sl = a.read()
    y3, vz3, th3, thd3, phi3, w3, sl3 = b.read()
    assert (y3, vz3, thd3) == pytest.approx((y, vz, thd), abs=1e-12)
    assert th3 == pytest.approx(th, abs=1e-12)
    pairs = three.pair
    np.testing.assert_allclose(phi3, [phi[p] for p in pairs], atol=1e-12)
    np.testing.assert_allclose(w3, [w[p] for p in pairs], atol=1e-12)
    heights = a.heights(y, th, phi, sl)
    np.testing.assert_allclose(b.heights(y3, th3, phi3, sl3), [heights[p] for p in pairs],
                               atol=1e-9)  # fmt: skip
    st, ct = math.sin(th), math.cos(th)
    for i, p in enumerate(pairs):
        assert b.hip_height(i, y3, st) == pytest.approx(a.hip_height(p, y, st), abs=1e-12)
        assert b.hip_climb(i, vz3, ct, thd3) == pytest.approx(a.hip_climb(p, vz, ct, thd),
                                                              abs=1e-12)  # fmt: skip
    np.testing.assert_allclose(three.apex(), planar.apex(), atol=1e-12)
    assert three.lateral() == pytest.approx((0.0, 0.0, 0.0), abs=1e-15)
    # the MuJoCo toe (the contact geom) where the reader puts it
    toe = three.d.geom_xpos[three.m.geom("toe_fl").id][2] - three.rho
    assert b.heights(y3, th3, phi3, sl3)[2] == pytest.approx(toe, abs=1e-12)


def _symmetric_runs(folder, strides, timestep=None):
    """The planar and the 3-D robot from the same start under the same law (both MuJoCo
    models at ``timestep`` where given, robot.xml's otherwise)."""
    s = _setting(folder)
    planar, law, signs, options = s["machine"], s["law"], s["signs"], dict(s["options"])
    snap = options.pop("resume")
    three = _three_d(folder)
    for machine in (planar, three) if timestep else ():
        machine.m.opt.timestep = machine.dt = timestep
    start = snapshot_from_planar(planar, snap, three)
    flat = run(planar, law, strides, s["limits"], signs, resume=snap, **options)
    limits = _drive(folder).hip_limits(drives=1)
    spatial = run(three, law, strides, limits, signs, resume=start, **options)
    return flat, spatial


def _drive(folder):
    from quadbound.robot.build import description_of, read_design

    return description_of(read_design(folder)).drive


def test_a_symmetric_3d_robot_runs_the_planar_robots_first_stride(calibrated):
    """Each pair of legs runs as the virtual leg it stands for: half its stance torque each,
    its swing, its touchdown and liftoff, and no lateral motion."""
    flat, spatial = _symmetric_runs(calibrated[0], 1)
    assert spatial.strides == flat.strides == 1
    np.testing.assert_allclose(spatial.apexes[1], flat.apexes[1], rtol=0, atol=APEX_AGREEMENT)
    lat = np.abs(np.asarray(spatial.lateral))
    # no roll, yaw or lateral motion but rounding's left-right asymmetry (the constraint solver
    # takes the toes in turn), grown by the unstable lateral mode: measured ~1e-15 rad (1.3e-8
    # with MuJoCo's own friction; ~1e-7 with the y pins' anchors all on +y, not mirrored)
    assert lat.max() < 1e-10
    # the torque per physical hip: the planar run's half of a virtual leg's, each leg's own
    tq3, tq = np.asarray(spatial.torque), np.asarray(flat.torque)
    n = min(len(tq), len(tq3))
    assert np.max(np.abs(tq3[:n, 0] - tq[:n, 0])) < 0.05 * np.max(np.abs(tq[:n, 0]))
    np.testing.assert_allclose(tq3[:, 0], tq3[:, 1], rtol=0, atol=1e-6)  # left = right


SYMMETRIC_TIMESTEP = 1.25e-5  # s: both MuJoCo models, for their agreement over 10 strides


@pytest.mark.slow  # 10 strides of both robots at 1/8 of robot.xml's timestep (~17 s)
def test_a_symmetric_3d_robot_runs_the_planar_robots_strides(calibrated):
    """Over 10 strides the symmetric 3-D run's sagittal apexes are the planar run's within 2e-3,
    with both MuJoCo models at SYMMETRIC_TIMESTEP. The two differ where a foot reaches its
    slide's end stop or the ground: their constraint impulses are MuJoCo's per step, not the
    same in a virtual leg as in its two legs, and part the runs by a touchdown a step apart;
    that difference is MuJoCo's discretisation, first order in the timestep (measured, the
    largest over the 10 apexes: 7.5e-3 at robot.xml's 1e-4 s, 3.4e-3 at 5e-5, 1.8e-3 at
    2.5e-5, 9.2e-4 at 1.25e-5; the first apex 1.2e-5 at 1e-4 s), not the models'."""
    flat, spatial = _symmetric_runs(calibrated[0], 10, SYMMETRIC_TIMESTEP)
    assert spatial.strides == flat.strides == 10
    np.testing.assert_allclose(np.asarray(spatial.apexes), np.asarray(flat.apexes), rtol=0,
                               atol=APEX_AGREEMENT)  # fmt: skip


def test_verify_3d_writes_the_lateral_metrics_beside_the_planar_result(calibrated):
    folder, planar = calibrated
    (folder / "robot3d.xml").unlink(missing_ok=True)
    before = (folder / "verify.json").read_text()
    result = verify(folder, 2, model="3d", figures=False, basin=True)
    assert (folder / "verify.json").read_text() == before  # the planar verdict is kept
    data = json.loads((folder / "verify3d.json").read_text())
    lateral = ["roll_max_deg", "yaw_drift_deg", "lateral_drift_m", "lateral_limit_deg",
               "lateral_per_stride"]  # fmt: skip
    three_d = ["perturbation", "basin", "abduction", "lateral_laws", "calibration_3d"]
    keys = VERIFY_JSON_KEYS
    assert list(data) == keys[: keys.index("units")] + lateral + three_d + keys[-3:]
    assert list(result.to_dict()) == list(data) and list(result.lateral) == lateral
    assert data["robot_model"] == "3d" and "robot3d.xml written from design.json" in data["notes"]
    for key in ("roll_max_deg", "yaw_drift_deg", "lateral_drift_m"):
        assert math.isfinite(data[key]) and data[key] >= 0.0
    assert len(data["lateral_per_stride"]) == result.strides_completed + 1
    assert len(data["hip"]["saturated_fraction"]) == 4  # per physical leg
    assert [b["start"] for b in data["basin"]] == list(basin_starts(1.0, 1.0))
    for row in data["basin"]:
        assert 0 <= row["strides"] <= 2 and row["roll_max_deg"] >= 0.0
    assert data["basin"][0]["roll_max_deg"] >= 3.0 - 1e-9  # the rolled start
    # the page's 3-D section, after the planar one, replaced by a second run; the title's
    # verdict stays the planar run's
    write_page(folder)
    planar_data = json.loads(before)  # the folder's last planar run
    assert planar_section(folder, planar_data) is None
    assert write_section(folder, data) is None and write_section(folder, data) is None
    page = (folder / "index.html").read_text()
    assert page.count("Run in MuJoCo, 3-D") == 1 and page.count("id='mujoco3d-basin'") == 1
    assert page.index("<section id='mujoco'>") < page.index("<section id='mujoco3d'>")
    word = "passed" if planar_data["passed"] else "FAILED"
    assert page.count(f"({word} in MuJoCo)</title>") == 1
    sheet = json.loads((folder / "design.json").read_text())
    assert sheet["mujoco_3d"]["strides_requested"] == 2 and "mujoco" in sheet
    # the metric measures: a start rolled by 3 deg shows as |roll| >= 3 deg
    rolled = verify(folder, 1, model="3d", figures=False, perturbation={"roll": 3.0})
    assert rolled.lateral["roll_max_deg"] >= 3.0 - 1e-9
    assert rolled.lateral["lateral_per_stride"][0][0] == pytest.approx(3.0, abs=1e-3)  # one step on


@pytest.mark.slow  # the 3-D verify through the CLI (7 s); the API's run is a default test
def test_verify_3d_on_the_command_line(calibrated):
    folder, _ = calibrated
    res = CliRunner().invoke(app, ["verify", str(folder), "--model", "3d", "--strides", "1",
                                   "--no-figures"], env={"COLUMNS": "200"})  # fmt: skip
    # one stride: fewer apexes than the gait check holds, so the verdict fails (exit 1)
    assert res.exit_code == 1, res.output
    assert "3-D: |roll| max" in res.output and "fewer than the 5 held" in res.output
    bad = CliRunner().invoke(app, ["verify", str(folder), "--model", "2d"])
    assert bad.exit_code == 2 and "model" in bad.stderr and len(bad.stderr.splitlines()) == 1


@pytest.mark.slow
def test_the_default_design_in_3d_with_abduction_holds_roll_and_yaw(tmp_path):
    """Issue 24: 30 strides without falling, |roll| <= 5 deg, yaw drift <= 5 deg, within the
    drive's limits, on the `quadbound design` default of 2026-12-24 (r 28: design10_r28.json,
    design10.json's keys) with the abduction drives (their mass counted, +0.72 kg at the hips)
    and their roll law, the yaw law on the hips, the law calibrated again on the 3-D robot's map.
    Measured with the toes pinned as the planar robot's: roll 2.9e-6 deg, yaw drift 3.0e-5 deg,
    RMS / peak hip torque 1.157 / 2.584 N m (with MuJoCo's own toe friction it fell at stride 20,
    RMS 1.69 N m over the continuous 1.41)."""
    shutil.copy(DESIGN10.with_name("design10_r28.json"), tmp_path / "design.json")
    verify(tmp_path, 1, figures=False, law_kind="calibrated")  # the planar calibration
    r = verify(tmp_path, 30, model="3d", abduction=True, figures=False)
    assert r.strides_completed == 30 and not r.fell, r.reason
    assert r.lateral["roll_max_deg"] <= 5.0 and r.lateral["yaw_drift_deg"] <= 5.0
    assert r.within_limits, r.limit_violations
    assert r.passed, r.reasons


@pytest.mark.slow
@pytest.mark.parametrize("design", ["design10.json", "design10_r28.json"])
def test_the_designs_in_3d_hold_roll_and_yaw_on_their_hips(tmp_path, design):
    """Issue 24's figures on the hips alone (no abduction; the yaw law on the hips, the law
    calibrated again on the 3-D robot's map): design10.json (r 25) runs 30 strides with roll
    0.00014 deg and yaw drift 0.00009 deg, the r 28 default (design10_r28.json) with 5.7e-5 and
    5.4e-5 deg (measured). Measured too: under the planar law unchanged (no 3-D calibration)
    the roll grew about tenfold a stride and the r 28 robot fell at stride 18; without the yaw
    law design10 drifts 3.3 deg in roll and 3.9 deg in yaw over the 30 strides."""
    shutil.copy(DESIGN10.with_name(design), tmp_path / "design.json")
    verify(tmp_path, 1, figures=False, law_kind="calibrated")  # the planar calibration
    r = verify(tmp_path, 30, model="3d", figures=False)
    assert r.strides_completed == 30 and not r.fell, r.reason
    assert r.lateral["roll_max_deg"] <= 5.0 and r.lateral["yaw_drift_deg"] <= 5.0
    assert r.passed, r.reasons


def test_the_abduction_option_adds_a_drive_per_leg_and_its_mass():
    import mujoco

    from quadbound.machine.mjcf import mjcf_string
    from quadbound.robot.build import description_of

    desc = description_of(json.loads(DESIGN10.with_name("design10_r28.json").read_text()))
    plain = mujoco.MjModel.from_xml_string(mjcf_string(desc, model="3d"))
    m = mujoco.MjModel.from_xml_string(mjcf_string(desc, model="3d", abduction=True))
    assert math.isfinite(desc.drive.mass) and desc.drive.mass > 0
    assert sum(m.body_mass) == pytest.approx(desc.mass + 4 * desc.drive.mass, rel=1e-5)
    assert sum(plain.body_mass) == pytest.approx(desc.mass, rel=1e-5)
    assert m.nu == 8 and m.nq == plain.nq + 4
    machine = Machine3D(m)
    assert machine.abduction and not Machine3D(plain).abduction
    for name in machine.legs:  # the hip drives first (the runner's), the same drive each
        hip, abd = m.actuator(f"hip_{name}"), m.actuator(f"abd_{name}")
        assert hip.id < 4 <= abd.id
        assert abd.forcerange[1] * abd.gear[0] == pytest.approx(desc.drive.peak_torque, rel=1e-5)
        np.testing.assert_allclose(m.jnt_axis[m.joint(f"abd_{name}").id], [1, 0, 0])


@pytest.mark.slow
def test_the_default_design_in_3d_runs_the_machine_law(tmp_path):
    """The `quadbound design` default of 2026-12-24 (legs 3 % each: design10_legs3.json) in 3-D
    under the machine model's whole-state law on the robot's planar view (Machine3D.planar_view):
    30 strides within the drive's limits, measured RMS / peak hip torque 1.79 / 3.57 N m and
    |roll| 2e-10 deg (symmetric start); with the calibrated law it fell at stride 1."""
    shutil.copy(DESIGN10.with_name("design10_legs3.json"), tmp_path / "design.json")
    r = verify(tmp_path, 30, model="3d", figures=False)
    assert r.law == "machine" and r.machine_orbit["status"] == "ok"
    assert r.strides_completed == 30 and not r.fell, r.reason
    assert r.lateral["roll_max_deg"] <= 5.0 and r.lateral["yaw_drift_deg"] <= 5.0
    assert r.passed, r.reasons


def test_the_machine_law_is_refused_with_abduction(design_dir):
    from quadbound.errors import ParameterError

    with pytest.raises(ParameterError, match="abduction drives"):
        verify(design_dir, 1, model="3d", abduction=True, law_kind="machine", figures=False)


def test_a_step_raises_the_left_legs_ground_alone(calibrated):
    """The basin's step (verify3d.basin_robot, mjcf.add_step): the left legs' contacts on a
    plane STEP_HEIGHT up, the right legs' on the floor, the runner's toe heights over each
    toe's own ground; a step of ~0 runs the flat robot's strides (to the contact's 1e-12 m),
    and the 1 cm step perturbs it (the basin row's)."""
    from quadbound.machine.verify3d import STEP_HEIGHT, basin_robot

    folder, _ = calibrated
    flat_robot = _three_d(folder)
    step, rest = basin_robot(flat_robot, {"step": STEP_HEIGHT})
    assert rest == {} and basin_robot(flat_robot, {"roll": 3.0}) == (flat_robot, {"roll": 3.0})
    left = [i for i, y in enumerate(step.hy) if y > 0]
    assert sorted(left) == sorted(i for i, n in enumerate(step.legs) if n.endswith("l"))
    assert step.ground == tuple(STEP_HEIGHT if i in left else 0.0 for i in range(4))
    assert flat_robot.ground == (0.0,) * 4
    state = (0.7, 0.0, 0.05, 0.0, [0.1] * 4, [0.0] * 4, [-0.01] * 4)
    y, _, th, _, phi, _, s = state
    up, down = step.reader().heights(y, th, phi, s), flat_robot.reader().heights(y, th, phi, s)
    np.testing.assert_allclose(
        np.subtract(down, up), [STEP_HEIGHT if i in left else 0.0 for i in range(4)], atol=1e-15
    )
    s_ = _setting(folder)
    law, signs, options = s_["law"], s_["signs"], dict(s_["options"])
    start = snapshot_from_planar(s_["machine"], options.pop("resume"), flat_robot)
    limits = _drive(folder).hip_limits(drives=1)
    tiny, _ = basin_robot(flat_robot, {"step": 1e-12})
    runs = [run(r, law, 3, limits, signs, resume=start, **options) for r in (flat_robot, tiny)]
    assert runs[0].strides == runs[1].strides == 3
    np.testing.assert_allclose(np.asarray(runs[1].apexes), np.asarray(runs[0].apexes), atol=1e-9)


def _machine_law_3d_setting(folder):
    """The 3-D run's robot, law, limits, signs and options (its lateral laws, its start's
    snapshot) as verify builds them for the machine law."""
    from quadbound.machine import verify as v

    captured = {}

    def spy(machine, law, strides, limits, signs, **options):
        if machine.kind == "3d":
            captured.update(machine=machine, law=law, limits=limits, signs=signs, options=options)
        return real(machine, law, strides, limits, signs, **options)

    real = v.run
    v.run = spy
    try:
        v.verify(folder, 1, model="3d", figures=False)
    finally:
        v.run = real
    return captured


def _rolled_run(setting, strides, roll, hip_roll=True):
    """``strides`` strides from the setting's start rolled by ``roll`` deg, the hip roll law
    on or off (the yaw law on)."""
    from quadbound.machine.model3d import perturbed

    options = dict(setting["options"])
    if not hip_roll:
        options.pop("hip_roll_law")
    machine = setting["machine"]
    options["resume"] = perturbed(machine, options["resume"], roll=roll)
    return run(machine, setting["law"], strides, setting["limits"], setting["signs"], **options)


@pytest.mark.slow  # three 30-stride 3-D runs (~10 s each) and the machine law's orbit
def test_the_hip_roll_law_recovers_a_rolled_start_that_falls_without_it(tmp_path):
    """Issue 24, roll on the hip pitch motors alone (run.HipRollLaw, verify3d's default without
    abduction), on the default design (legs 3 %: design10_legs3.json) under the machine law:
    from the basin's start rolled 3 deg, 30 strides with |roll| at the last apex below 0.2 deg
    (measured 0.01 deg, |roll| max 3.65 deg at the first touchdowns); without the law the same
    start falls (measured at stride 3, |roll| 58 deg); the symmetric start stays symmetric
    (measured |roll| 2e-10 deg)."""
    from quadbound.machine.verify3d import lateral_metrics

    shutil.copy(DESIGN10.with_name("design10_legs3.json"), tmp_path / "design.json")
    setting = _machine_law_3d_setting(tmp_path)
    assert "hip_roll_law" in setting["options"] and "roll_law" not in setting["options"]
    held = _rolled_run(setting, 30, 3.0)
    assert held.strides == 30 and not held.fell, held.reason
    last_roll = lateral_metrics(held)["lateral_per_stride"][-1][0]
    assert abs(last_roll) < 0.2
    fallen = _rolled_run(setting, 30, 3.0, hip_roll=False)
    assert fallen.fell and fallen.strides < 30
    symmetric = _rolled_run(setting, 30, 0.0)
    assert symmetric.strides == 30 and not symmetric.fell, symmetric.reason
    assert lateral_metrics(symmetric)["roll_max_deg"] < 1e-6
