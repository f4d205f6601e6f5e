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


def test_the_strip_is_the_animations_last_frames_rendered_once(tmp_path, monkeypatch):
    """verify's strip (10 frames of the last stride and a half) is taken from the animation's
    renders (the last three strides): one renderer, each frame drawn once."""
    from types import SimpleNamespace

    from quadbound.machine import render, verify_figures
    from quadbound.machine.render import evenly

    assert evenly(4, 10) == [0, 1, 2, 3]
    assert evenly(100, 10)[0] == 0 and evenly(100, 10)[-1] == 99 and len(evenly(100, 10)) == 10
    frames = [(0.01 * k, np.full(3, float(k))) for k in range(200)]  # 2 s, a stride of 0.5 s
    out = SimpleNamespace(frames=frames, apex_times=[0.0, 0.5, 1.0, 1.5])
    calls, saved = [], {}

    def fake_render(model, picked, count=None):
        calls.append(len(picked))
        return [int(q[0]) for _, q in picked], ""  # each "image" its frame's number

    monkeypatch.setattr(render, "render_frames", fake_render)
    monkeypatch.setattr(render, "save_strip", lambda images, path: saved.update(strip=images))
    monkeypatch.setattr(render, "save_gif", lambda images, path, fps: saved.update(gif=images))
    assert verify_figures.rendered(tmp_path, out, SimpleNamespace(m=None)) == ""
    last = [int(q[0]) for t, q in frames if t >= frames[-1][0] - 0.75]  # the last 1.5 strides
    assert calls == [len(saved["gif"])] and saved["gif"][-1] == 199
    assert saved["strip"] == [last[k] for k in evenly(len(last), 10)]


def test_the_pictures_shadow_map_is_smaller_and_the_models_own_is_kept(sheet):
    from quadbound.machine.render import SHADOW_SIZE, renderer

    m = mujoco.MjModel.from_xml_string(mjcf_string(description_of(sheet)))
    assert m.vis.quality.shadowsize == 4096  # MuJoCo's default, kept in robot.xml for a viewer
    rend, why = renderer(m)
    if rend is None:
        if os.environ.get("CI"):
            pytest.fail(f"CI must render (.ci/run installs EGL): {why}")
        pytest.skip(why)
    with rend:
        context = getattr(rend, "_mjr_context", None)  # (mujoco.Renderer's, where it has one)
        if context is not None:
            assert context.shadowSize == SHADOW_SIZE
    assert m.vis.quality.shadowsize == 4096
