"""``render_overlay``: several recorded trajectories replayed together in one video, a mass each."""

from __future__ import annotations

import copy
from collections.abc import Iterable, Iterator, Sequence

import mujoco
import numpy as np

from ifc_bench.ifc import RBFFeatures

from .bodies import SLIDER, body_spec
from .kinematics import arm_kinematics
from .model import build_multi_model
from .render import SceneRenderer
from .task import cost_image

__all__ = ["TRAIL_COLORS", "render_overlay"]

TRAIL_COLORS = ((0.85, 0.20, 0.15), (0.12, 0.47, 0.71), (0.17, 0.63, 0.17),
                (0.58, 0.40, 0.74), (1.00, 0.50, 0.05), (0.09, 0.75, 0.81),
                (0.89, 0.47, 0.76), (0.55, 0.34, 0.29))
"""Default mass and trail colours (RGB in [0, 1]), in order: the demonstrator first."""
_MASS_STEP = 1e-3  # metres between the drawn heights of successive masses


def _as_rgba(color) -> np.ndarray:
    """A colour (name, RGB or RGBA in [0, 1]) as float32 RGBA (4,)."""
    if isinstance(color, str):
        from matplotlib.colors import to_rgba  # here: matplotlib is slow to import; names only

        return np.asarray(to_rgba(color), dtype=np.float32)
    rgba = np.asarray(color, dtype=np.float32).reshape(-1)
    if rgba.shape not in ((3,), (4,)) or not np.all((rgba >= 0) & (rgba <= 1)):
        raise ValueError(f"colors: expected RGB or RGBA values in [0, 1] or a colour name, "
                         f"got {color!r}")
    return rgba if rgba.size == 4 else np.append(rgba, np.float32(1.0))


def render_overlay(trajectories: Sequence[np.ndarray], colors: Iterable | None = None, *,
                   beta=None, features=None, cost_grid=None, width: int = 480,
                   height: int = 480, visual: str = "fast", camera: str = "top_down",
                   trails: bool = True, xml_file=None, body=SLIDER) -> Iterator[np.ndarray]:
    """Replay several trajectories together, one mass each: yields frames lazily, one per step.

    Kinematic replay (qpos set, ``mj_forward``, render) in one model with a mass per
    trajectory, so the demonstrator and its imitators can be compared in one video. Where
    masses or trails coincide, the later trajectory's is drawn on top.

    Parameters
    ----------
    trajectories : sequence of arrays of shape (T_k + 1, 2)
        Positions over time; shorter ones hold their last position.
    colors : sequence of RGB(A) in [0, 1] or colour names, optional
        One per trajectory; default ``TRAIL_COLORS``.
    beta : array of shape (F,), optional
        Task whose cost f = φᵀβ is drawn on the floor (needs ``features``; default
        ``ifc.RBFFeatures()``).
    cost_grid : array of shape (res, res), optional
        Instead of beta: the cost sampled on the box, indexed [iy, ix] with y ascending (as
        ``ifc.CostFunction.grid_values`` returns it).
    width, height, visual, camera : see SceneRenderer
    trails : bool
        Draw each mass's path so far.
    xml_file : path, optional
        The body's MJCF (default the shipped one).
    body : str or envs.bodies.BodySpec
        ``"slider"`` (default) or ``"arm"``: the trajectories are then joint angles, the cost
        is drawn on the task box ``features`` span and the trails follow the hands.

    Yields
    ------
    frame : ndarray of shape (height, width, 3), uint8, a new array each step
    """
    paths = [np.asarray(t, dtype=float) for t in trajectories]
    if not paths:
        raise ValueError("trajectories: expected at least one (T + 1, 2) array")
    for k, path in enumerate(paths):
        if path.ndim != 2 or path.shape[1] != 2 or len(path) < 1:
            raise ValueError(f"trajectories[{k}]: expected shape (T + 1, 2), got {path.shape}")
        if not np.all(np.isfinite(path)):
            raise ValueError(f"trajectories[{k}]: expected finite positions")
    if beta is not None and cost_grid is not None:
        raise ValueError("beta, cost_grid: give at most one of them")
    rgba = [_as_rgba(c) for c in (TRAIL_COLORS if colors is None else colors)]
    if colors is not None and len(rgba) != len(paths):
        raise ValueError(f"colors: expected one per trajectory ({len(paths)}), got {len(rgba)}")
    if colors is None:
        rgba = [rgba[k % len(rgba)] for k in range(len(paths))]
    spec = body_spec(body)
    shared, index = build_multi_model(len(paths), xml_file, body=spec)
    model = copy.copy(shared)  # the cached model stays untouched
    for k, geom in enumerate(index.geom):
        material = model.geom_matid[geom]
        if material >= 0:
            model.mat_rgba[material] = rgba[k]
        else:
            model.geom_rgba[geom] = rgba[k]
        # Each mass a little above the one before (invisible from above): coinciding masses
        # then never tie in depth, so the later one is drawn, not a z-fought mix of both.
        model.geom_pos[geom, 2] += k * _MASS_STEP
        model.geom_sameframe[geom] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE  # else pos is ignored
    scene = SceneRenderer(model, width=width, height=height, visual=visual, camera=camera)
    if beta is not None or cost_grid is not None:
        if beta is not None:
            features = RBFFeatures() if features is None else features
            rows, cols = scene.texture_shape
            low, high = (model.jnt_range[_joint_ids(model, index)].T if spec.hand is None
                         else (features.low, features.high))
            cost = cost_image(features, beta, low, high, cols, rows)
        else:
            cost = np.flipud(np.asarray(cost_grid, dtype=float))
        scene.set_cost(cost)
    lines = paths if spec.hand is None else [arm_kinematics(xml_file, spec).forward(p)
                                             for p in paths]
    return _replay(scene, model, index, paths, rgba, trails, lines)


def _joint_ids(model, index):
    """Joint ids of mass 0's (slide_x, slide_y), from their qpos addresses."""
    return np.array([np.flatnonzero(model.jnt_qposadr == a)[0] for a in index.qpos[0]])


def _replay(scene, model, index, paths, rgba, trails, hands):
    """The frames of render_overlay, one per step, closing the GL context at the end."""
    data = mujoco.MjData(model)
    n_frames = max(len(p) for p in paths)
    trail_rgba = [np.append(c[:3] * 0.8, np.float32(1.0)).astype(np.float32) for c in rgba]
    try:
        for t in range(n_frames):
            steps = [min(t, len(p) - 1) for p in paths]
            qpos = np.stack([p[s] for p, s in zip(paths, steps)])
            data.qpos[index.qpos.reshape(-1)] = qpos.reshape(-1)
            mujoco.mj_forward(model, data)
            lines = [(p[:s + 1], c) for p, s, c in zip(hands, steps, trail_rgba)] if trails else ()
            yield scene.render(data, lines)
    finally:
        scene.close()
