"""Pictures of a MuJoCo run by MuJoCo's own renderer, headless: a strip of frames and a GIF.

The renderer needs an OpenGL context without a screen: EGL (Debian's libegl1 and
libgl1-mesa-dri, software rendering where there is no GPU) or OSMesa (libosmesa6); MUJOCO_GL
chooses when mujoco is first imported, and quadbound sets it to "egl" when it is unset and there
is no DISPLAY. Where none works, :func:`renderer` returns None
with the reason, and the callers draw the frames with matplotlib from the body poses instead
(and say so).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 640, 360
CAMERA = "side"  # mjcf.py's tracking camera
# the shadow map's size for these pictures (the model keeps its own, MuJoCo's default 4096, for
# a viewer): measured on the planar robot, 2048 draws the same frame (0.002 % of its pixels
# differ) in 37 ms instead of 49 on the software rasteriser
SHADOW_SIZE = 2048


def renderer(model, width: int = WIDTH, height: int = HEIGHT):
    """(a mujoco.Renderer, "") or (None, why there is none); its context's shadow map at most
    SHADOW_SIZE (``model`` itself unchanged)."""
    quality = model.vis.quality
    kept = int(quality.shadowsize)
    try:
        import mujoco

        quality.shadowsize = min(kept, SHADOW_SIZE)
        return mujoco.Renderer(model, height, width), ""
    except Exception as exc:  # no GL: mujoco raises RuntimeError, a missing library others
        gl = os.environ.get("MUJOCO_GL")
        return None, f"no headless OpenGL ({gl}: {type(exc).__name__}: {exc})"
    finally:
        quality.shadowsize = kept


def render_frames(model, frames, *, count: int | None = None, camera: str = CAMERA):
    """Images (H, W, 3) uint8 of ``frames`` [(t, qpos), ...] (``count`` evenly spaced when
    given), or (None, reason) without GL."""
    import mujoco

    rend, why = renderer(model)
    if rend is None:
        return None, why
    picks = frames if count is None else [frames[k] for k in evenly(len(frames), count)]
    data = mujoco.MjData(model)
    images = []
    with rend:
        for k, (_, qpos) in enumerate(picks):
            data.qpos[:] = qpos
            mujoco.mj_forward(model, data)
            for _ in range(2 if k == 0 else 1):  # the first picture after a jump lacks the
                rend.update_scene(data, camera=camera)  # ground: the first is drawn twice
                image = rend.render()
            images.append(image.copy())
    return images, ""


def evenly(n: int, count: int) -> list[int]:
    """``count`` evenly spaced indices of n items, the first and the last among them (all n
    where n <= count)."""
    if n <= count:
        return list(range(n))
    return [int(i) for i in np.linspace(0, n - 1, count)]


def save_strip(images, path, columns: int = 5) -> Path:
    """The images tiled in rows of ``columns`` as one PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = -(-len(images) // columns)
    h, w, _ = images[0].shape
    sheet = np.full((rows * h, columns * w, 3), 255, dtype=np.uint8)
    for k, img in enumerate(images):
        r, c = divmod(k, columns)
        sheet[r * h : (r + 1) * h, c * w : (c + 1) * w] = img
    path = Path(path)
    plt.imsave(path, sheet)
    return path


def save_gif(images, path, fps: float = 30.0) -> Path:
    """The images as an animated GIF (Pillow, matplotlib's own dependency), each frame's 256
    colours by maximum coverage: measured on verify's 43 frames, within 3 of 255 of the render
    (Pillow's default, with its dithering: up to 96), 1.5 MB instead of 2.7, 0.53 s instead of
    0.81."""
    from PIL import Image

    path = Path(path)
    frames = [Image.fromarray(img).quantize(256, Image.Quantize.MAXCOVERAGE) for img in images]
    frames[0].save(
        path, save_all=True, append_images=frames[1:], loop=0, duration=int(round(1000.0 / fps))
    )
    return path
