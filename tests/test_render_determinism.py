"""Same state, same frame: what the scene's reused geom buffer held never reaches a frame."""

import mujoco
import numpy as np

from ifc_bench.envs.model import build_multi_model
from ifc_bench.envs.render import SceneRenderer


def test_coinciding_trails_do_not_depend_on_the_scene_buffers_old_contents(gl):
    """Issue 11 §3: mjv_initGeom leaves ``objtype`` as it was, and mjr_render orders
    transparent geoms by a radius it reads for mjOBJ_GEOM from ``modelrbound``, so a stale
    mjOBJ_GEOM in reused memory changed which of two coinciding trails was on top."""
    model, index = build_multi_model(2)
    data = mujoco.MjData(model)
    data.qpos[index.qpos.reshape(-1)] = [0.3, 0.4, 0.7, 0.4]
    mujoco.mj_forward(model, data)
    line = np.stack([np.linspace(0.1, 0.7, 30), np.full(30, 0.4)], axis=1)
    trails = [(line, np.array([0, 0, 0, 0.9], np.float32)),   # transparent: sorted by mjr_render
              (line, np.array([1, 0, 0, 0.9], np.float32))]
    scene = SceneRenderer(model, width=96, height=96)
    try:
        clean = scene.render(data, trails)
        geoms = scene._renderer.scene.geoms
        for k in range(len(geoms)):   # what a freed scene of another model may leave behind
            geoms[k].objtype = mujoco.mjtObj.mjOBJ_GEOM if k % 2 else mujoco.mjtObj.mjOBJ_BODY
        stale = scene.render(data, trails)
    finally:
        scene.close()
    assert np.array_equal(clean, stale)
