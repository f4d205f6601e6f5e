"""`quadbound design` writes robot.xml, robot3d.xml and robot.urdf from the design in memory:
the files are those written from the design.json it writes beside them (write_design_mjcf,
write_design_urdf, as `quadbound mjcf --design` and verify do)."""

from __future__ import annotations

import numpy as np

from quadbound.design import design
from quadbound.design.checks import MachineChecks
from quadbound.design.honest import honest_fields
from quadbound.machine.mjcf import mjcf_string, write_design_mjcf
from quadbound.machine.urdf import urdf_string, write_design_urdf


def test_robot_files_from_the_design_are_those_from_design_json(tmp_path):
    d = design(
        10.0,
        grid={"r": np.array([20.0, 25.0]), "p": np.array([0.5])},
        checks=MachineChecks(leg_mass_fraction=0.03),
    )
    assert d.robot is not None and d.robot.leg.mass > 0
    (tmp_path / "design.json").write_text(d.to_json(**honest_fields(d)))
    for model in ("planar", "3d"):
        written = write_design_mjcf(tmp_path, model=model).read_text()
        assert written == mjcf_string(d.robot, model=model)
    assert write_design_urdf(tmp_path).read_text() == urdf_string(d.robot)
