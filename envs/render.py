"""Headless rendering of the slider scene: a cost heat map on the floor, the masses, their trails.

The OpenGL backend is chosen by ``envs/__init__.py`` before MuJoCo is imported (MuJoCo reads
``MUJOCO_GL`` once, at import). The ``mujoco.Renderer`` is created lazily, on the first frame;
when no backend can create a context, one RenderingUnavailableError names what was tried and
the fix.

Frames come from the top-down orthographic camera, which shows the state space [0, 1]² exactly
in a square image: the pixel of state (x, y) is column x·W, row (1 − y)·H.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from .checks import check_count
from .gl import gl_status, rendering_unavailable  # noqa: F401 - conftest imports gl_status here

__all__ = ["PRESETS", "SceneRenderer", "floor_colors", "pixel_of"]

PRESETS = {
    # bulk video: no shadows, reflections, skybox or multisampling
    "fast": {"offsamples": 0, "flags": {mujoco.mjtRndFlag.mjRND_SHADOW: 0,
                                        mujoco.mjtRndFlag.mjRND_REFLECTION: 0,
                                        mujoco.mjtRndFlag.mjRND_SKYBOX: 0}},
    # figures: MuJoCo's defaults (4x MSAA, shadows, reflections)
    "pretty": {"offsamples": 4, "flags": {mujoco.mjtRndFlag.mjRND_SHADOW: 1,
                                          mujoco.mjtRndFlag.mjRND_REFLECTION: 1,
                                          mujoco.mjtRndFlag.mjRND_SKYBOX: 1}},
}
"""Visual presets: the model's offscreen multisampling and the scene's render flags."""

COLORMAP = "RdBu_r"
"""Heat-map colormap, the figures' own: blue for low cost, red for high, white at f = 0, scaled
symmetrically to the largest |f| (as the figures' ``vmin=-vmax``)."""
FLOOR_TINT = 0.45
"""Fraction of the colormap's colour kept on the floor (the rest is white): a paler map, so that
the coloured masses and trails stand out on it."""

FLOOR = "floor"
"""Name of the floor geom, material and texture in the MJCF."""
_TRAIL_Z = 0.002  # trails float just above the floor
_TRAIL_STEP = 2e-4  # and each trail above the one before: no depth ties, no z-fighting


def pixel_of(q, width: int, height: int) -> np.ndarray:
    """Pixel (column, row) of states q (..., 2) in [0, 1]² in a top-down frame: (..., 2) float."""
    q = np.asarray(q, dtype=float)
    return np.stack([q[..., 0] * width, (1.0 - q[..., 1]) * height], axis=-1)


def _resample(grid, height, width):
    """Bilinear resampling of a (rows, cols) array to (height, width), corners aligned."""
    rows, cols = grid.shape
    r = np.linspace(0, rows - 1, height)
    c = np.linspace(0, cols - 1, width)
    r0 = np.minimum(r.astype(int), rows - 2) if rows > 1 else np.zeros(height, int)
    c0 = np.minimum(c.astype(int), cols - 2) if cols > 1 else np.zeros(width, int)
    fr = (r - r0)[:, None] if rows > 1 else np.zeros((height, 1))
    fc = (c - c0)[None, :] if cols > 1 else np.zeros((1, width))
    r1 = np.minimum(r0 + 1, rows - 1)
    c1 = np.minimum(c0 + 1, cols - 1)
    top = grid[r0][:, c0] * (1 - fc) + grid[r0][:, c1] * fc
    bottom = grid[r1][:, c0] * (1 - fc) + grid[r1][:, c1] * fc
    return top * (1 - fr) + bottom * fr


def floor_colors(n: int = 256) -> np.ndarray:
    """The floor's colour scale, lowest cost first: (n, 3) float RGB in [0, 1]."""
    from matplotlib import colormaps  # here: matplotlib is slow to import; heat maps only

    rgb = colormaps[COLORMAP](np.linspace(0.0, 1.0, n))[:, :3]
    return 1.0 - FLOOR_TINT * (1.0 - rgb)


def _colorize(values):
    """Map values (H, W) to RGB uint8 (H, W, 3): −max|f| → blue, 0 → white, +max|f| → red."""
    lut = (floor_colors() * 255).round().astype(np.uint8)
    vmax = float(np.abs(values).max())
    scaled = np.full(values.shape, 0.5) if vmax == 0 else 0.5 + 0.5 * values / vmax
    return lut[np.clip((scaled * 255).round().astype(int), 0, 255)]


class SceneRenderer:
    """A lazily created ``mujoco.Renderer`` over a slider model, with heat map and trails.

    Parameters
    ----------
    model : mujoco.MjModel
        A slider model (one or many masses). Its visual fields (offscreen buffer size and
        samples, the floor texture) are changed; its physics is not.
    width, height : int
        Frame size in pixels.
    visual : {"fast", "pretty"}
        Preset, see ``PRESETS``.
    camera : str
        Camera name; "top_down" shows [0, 1]² exactly in a square frame.
    """

    def __init__(self, model, *, width=480, height=480, visual="fast", camera="top_down"):
        """Validate and store; no GL context is made until the first frame."""
        width = check_count(width, "width", expected="a positive int (pixels)")
        height = check_count(height, "height", expected="a positive int (pixels)")
        if visual not in PRESETS:
            raise ValueError(f"visual: expected one of {sorted(PRESETS)}, got {visual!r}")
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0:
            cameras = [model.camera(i).name for i in range(model.ncam)]
            raise ValueError(f"camera: expected one of the model's cameras {cameras}, "
                             f"got {camera!r}")
        self.model = model
        self.width, self.height = int(width), int(height)
        self.visual, self.camera = visual, camera
        self._renderer = None
        self._max_geom = 0
        self._texid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXTURE, FLOOR)
        if self._texid >= 0:
            self._texture = self._texture_view()
            self._plain_floor = self._texture.copy()
        self._cost_version = 0
        self._uploaded = 0

    def _texture_view(self):
        """The floor texture's pixels in model.tex_data, a (rows, cols, channels) view."""
        tid = self._texid
        w, h, c = (int(self.model.tex_width[tid]), int(self.model.tex_height[tid]),
                   int(self.model.tex_nchannel[tid]))
        start = self.model.tex_adr[tid]
        return self.model.tex_data[start:start + w * h * c].reshape(h, w, c)

    @property
    def texture_shape(self) -> tuple[int, int]:
        """(rows, columns) of the floor texture, the resolution a cost map is drawn at."""
        if self._texid < 0:
            raise ValueError(f"model: no texture named {FLOOR!r} to draw a cost map on")
        return self._texture.shape[:2]

    def set_cost(self, values) -> None:
        """Draw a cost map on the floor: values (rows, cols), top row (y high) 1st; None clears."""
        if self._texid < 0:
            raise ValueError(f"model: no texture named {FLOOR!r} to draw a cost map on")
        if values is None:
            self._texture[:] = self._plain_floor
        else:
            values = np.asarray(values, dtype=float)
            if values.ndim != 2 or not np.all(np.isfinite(values)):
                raise ValueError(f"cost map: expected a finite 2-D array, got shape "
                                 f"{values.shape}")
            rows, cols = self._texture.shape[:2]
            if values.shape != (rows, cols):
                values = _resample(values, rows, cols)
            rgb = _colorize(values)
            self._texture[..., :3] = rgb
        self._cost_version += 1

    def _ensure(self, n_extra_geoms: int):
        """Create the mujoco.Renderer (first call) or grow it to fit the trail segments."""
        need = self.model.ngeom + n_extra_geoms + 16
        if self._renderer is not None and need <= self._max_geom:
            return self._renderer
        if self._renderer is not None:
            self._renderer.close()
        vis = self.model.vis
        vis.global_.offwidth = max(vis.global_.offwidth, self.width)
        vis.global_.offheight = max(vis.global_.offheight, self.height)
        vis.quality.offsamples = PRESETS[self.visual]["offsamples"]
        self._max_geom = max(1000, 2 * need)
        try:
            self._renderer = mujoco.Renderer(self.model, self.height, self.width,
                                             max_geom=self._max_geom)
        except Exception as err:  # noqa: BLE001 - re-raised as one clear error
            self._renderer = None
            raise rendering_unavailable(err) from err
        self._uploaded = self._cost_version  # the new context read the current texture
        return self._renderer

    def render(self, data, trails: Sequence[tuple[np.ndarray, np.ndarray]] = ()) -> np.ndarray:
        """One frame (height, width, 3) uint8 of ``data``, with trails [(points (n, 2), rgba)],
        each drawn just above the one before it."""
        n_segments = sum(max(len(points) - 1, 0) for points, _ in trails)
        renderer = self._ensure(n_segments)
        if self._uploaded != self._cost_version:
            context = getattr(renderer, "_mjr_context", None)
            if context is None:
                raise RuntimeError("mujoco.Renderer has no _mjr_context: cannot upload the "
                                   "cost texture with this MuJoCo version")
            gl_context = getattr(renderer, "_gl_context", None)
            if gl_context is not None:  # mjr_* calls need the renderer's context current
                gl_context.make_current()
            mujoco.mjr_uploadTexture(self.model, context, self._texid)
            self._uploaded = self._cost_version
        renderer.update_scene(data, camera=self.camera)
        scene = renderer.scene
        for flag, value in PRESETS[self.visual]["flags"].items():
            scene.flags[flag] = value
        width = 2.5 * self.height / 480
        for k, (points, rgba) in enumerate(trails):
            _add_polyline(scene, points, rgba, width, _TRAIL_Z + k * _TRAIL_STEP)
        return renderer.render()

    def close(self) -> None:
        """Free the GL context (safe to call twice)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


_ORIGIN = np.zeros(3)
_IDENTITY = np.eye(3).reshape(-1)


def _init_decor(geom):
    """Set the fields mjv_initGeom leaves as they were: a decoration, of no model object.

    The scene's geom buffer is reused memory, and mjr_render reads ``objtype`` (for a
    mjOBJ_GEOM it takes ``modelrbound`` as the radius that orders transparent geoms), so a
    stale value there changed which coinciding trail was drawn on top (issue 11 §3).
    """
    geom.objtype = mujoco.mjtObj.mjOBJ_UNKNOWN
    geom.objid = -1
    geom.category = mujoco.mjtCatBit.mjCAT_DECOR
    geom.segid = -1


def _add_polyline(scene, points, rgba, width, z):
    """Append line segments through points (n, 2) at height z to the scene."""
    points = np.asarray(points, dtype=float)
    if len(points) < 2:
        return
    xyz = np.empty((len(points), 3))
    xyz[:, :2] = points
    xyz[:, 2] = z
    line = mujoco.mjtGeom.mjGEOM_LINE
    start = scene.ngeom
    for k in range(len(points) - 1):
        geom = scene.geoms[start + k]
        mujoco.mjv_initGeom(geom, line, _ORIGIN, _ORIGIN, _IDENTITY, rgba)
        _init_decor(geom)
        mujoco.mjv_connector(geom, line, width, xyz[k], xyz[k + 1])
    scene.ngeom = start + len(points) - 1
