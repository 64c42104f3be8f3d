"""The env benchmarks' anchor: recorded commands replayed open loop on MuJoCo, one thread."""

from __future__ import annotations

from ifc_bench import envs  # noqa: F401 - chooses MUJOCO_GL before mujoco is imported
import mujoco
import numpy as np

from ifc_bench.envs.model import build_multi_model

from .timing import median_time

__all__ = ["open_loop_seconds"]


def open_loop_seconds(commands, starts, repeats, *, frame_skip, body="slider"):
    """Median seconds to replay commands (N, T, J) open loop on N bodies of one model from
    starts (N, J): no policy, no Python per body, the physics alone."""
    n, j = starts.shape
    model, _ = build_multi_model(n, frame_skip=frame_skip, body=body)
    data = mujoco.MjData(model)
    per_step = np.ascontiguousarray(commands.transpose(1, 0, 2).reshape(commands.shape[1], j * n))

    def run():
        mujoco.mj_resetData(model, data)
        data.qpos[:] = starts.reshape(-1)
        mujoco.mj_forward(model, data)
        for u in per_step:
            data.ctrl[:] = u
            mujoco.mj_step(model, data, nstep=frame_skip)
    return median_time(run, repeats)
