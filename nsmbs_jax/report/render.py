"""Headless rendering (OSMesa or EGL): scene pictures, frame strips, videos."""
from __future__ import annotations

import os

import numpy as np


def _ensure_gl():
    if "MUJOCO_GL" not in os.environ:
        os.environ["MUJOCO_GL"] = "egl" if os.environ.get("NSMBS_GL") == "egl" else "osmesa"
    if os.environ["MUJOCO_GL"] == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")


class FrameRenderer:
    """A small wrapper of :class:`mujoco.Renderer` that closes its GL context deterministically."""

    def __init__(self, model, height=480, width=640):
        _ensure_gl()
        import mujoco

        self._mj = mujoco
        self.model = model
        try:
            self.renderer = mujoco.Renderer(model, height, width)
        except Exception as exc:
            from ..errors import InputError
            raise InputError(f"headless rendering unavailable ({os.environ['MUJOCO_GL']}): {str(exc).splitlines()[0]}; "
                             "install libosmesa6 (apt) or set MUJOCO_GL=egl on a GPU machine") from None

    def frame(self, data, camera="overview"):
        self.renderer.update_scene(data, camera=camera)
        return self.renderer.render().copy()

    def close(self):
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def render_scene_png(scene, path, height=480, width=640, qpos=None):
    """Renders the scene in its episode start pose (the ``start`` key frame), or at ``qpos``, to a PNG file."""
    import mujoco
    Image = _plot_extra("PIL.Image")

    data = mujoco.MjData(scene.model)
    scene.reset(data)
    if qpos is not None:
        data.qpos[:] = qpos
    mujoco.mj_forward(scene.model, data)
    with FrameRenderer(scene.model, height, width) as r:
        img = r.frame(data)
    _atomic_save(lambda p: Image.fromarray(img).save(p, format="PNG"), path)
    return img


def _atomic_save(write, path):
    tmp = path + ".tmp"
    write(tmp)
    os.replace(tmp, path)


def _plot_extra(name):
    """The plot extra's module ``name``, or the one-line error saying how to install it."""
    import importlib

    from ..errors import InputError
    try:
        return importlib.import_module(name)
    except ImportError:
        raise InputError(f"pictures and videos need {name.split('.')[0]}, which is not installed: "
                         "pip install -e \".[plot]\"") from None


def save_frames(frames, path, fps=25):
    """Writes frames as .mp4/.gif (imageio) or a .png strip of up to 8 frames."""
    Image = _plot_extra("PIL.Image")

    ext = os.path.splitext(path)[1].lower()
    if ext == ".png":
        idx = np.linspace(0, len(frames) - 1, min(8, len(frames))).astype(int)
        strip = np.concatenate([frames[i] for i in idx], axis=1)
        _atomic_save(lambda p: Image.fromarray(strip).save(p, format="PNG"), path)
    elif ext == ".gif":
        ims = [Image.fromarray(f) for f in frames]
        _atomic_save(lambda p: ims[0].save(p, format="GIF", save_all=True, append_images=ims[1:], duration=int(1000 / fps), loop=0), path)
    elif ext == ".mp4":
        imageio = _plot_extra("imageio.v2")
        def w(p):
            with imageio.get_writer(p, fps=fps, format="FFMPEG", codec="libx264") as wr:
                for f in frames:
                    wr.append_data(f)
        _atomic_save(w, path)
    else:
        from ..errors import InputError
        raise InputError(f"unsupported output '{path}': use .mp4, .gif or .png")
