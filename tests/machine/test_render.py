"""MuJoCo's renderer, headless: the 3-D robot is drawn where the tracking camera keeps it (the
torso's blue in the picture's middle, wherever the robot is along the run)."""

import os

import mujoco
import numpy as np
import pytest

from quadbound.machine.mjcf import mjcf_string
from quadbound.machine.render import render_frames, save_gif, save_strip
from quadbound.robot.build import description_of


def _blue(img) -> np.ndarray:
    r, g, b = (img[..., k].astype(float) for k in range(3))
    return (b > 1.4 * r) & (b > 1.15 * g) & (b > 60)


@pytest.mark.parametrize("model", ["planar", "3d"])
def test_the_tracking_camera_keeps_the_robot_in_the_picture(sheet, tmp_path, model):
    m = mujoco.MjModel.from_xml_string(mjcf_string(description_of(sheet), model=model))
    frames = []
    for x in (30.0, 30.0, 35.0):  # metres along the run (far from the origin, one twice)
        q = m.qpos0.copy()
        q[0], q[1 if model == "planar" else 2] = x, 1.2 * 0.3585
        frames.append((x, q))
    images, why = render_frames(m, frames)
    if images is None:
        if os.environ.get("CI"):
            pytest.fail(f"CI must render (.ci/run installs EGL): {why}")
        pytest.skip(why)
    for img in images:
        h, w, _ = img.shape
        rows, cols = np.nonzero(_blue(img))
        assert rows.size > 0.005 * h * w  # the torso is drawn, large enough to see
        assert abs(cols.mean() - w / 2) < 0.1 * w  # and the camera follows it
        ground = img[int(0.8 * h) :].mean(axis=2)
        assert ground.std() > 10  # the checkered ground is drawn under it (every frame)
    # a picture is its state's: the same state twice, the same picture (the context's first
    # picture far from the origin was drawn without the ground's lighting)
    np.testing.assert_array_equal(images[0], images[1])
    assert not np.array_equal(images[0], images[2])  # the ground moves under it
    assert save_strip(images, tmp_path / "s.png").stat().st_size > 0
    assert save_gif(images, tmp_path / "s.gif").read_bytes()[:3] == b"GIF"
