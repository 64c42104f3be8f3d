"""``MultiSlider``: N independent bodies (slider masses, arms) in one MjModel, stepped together.

One ``mj_step(model, data, nstep=frame_skip)`` advances every mass by one control step, so
the per-step Python cost is paid once for all N. Each mass follows bit-for-bit (to rounding)
the trajectory the single env gives it: the masses share no constraint, contact or coupling.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .bodies import SLIDER, body_spec
from .model import build_multi_model, multi_prefix
from .stability import DIVERGENCE_SLICE, raise_if_unstable

__all__ = ["MultiSlider"]


class MultiSlider:
    """N bodies in one model; positions, velocities and commands as (N, J) views.

    Parameters
    ----------
    n : int
        Number of masses N.
    xml_file : path, optional
        The body's MJCF (default its shipped asset, ``assets/slider.xml`` for the slider).
    frame_skip : int
        Physics steps per control step.
    body : str or envs.bodies.BodySpec
        Which body (``"slider"``, ``"arm"``); default the slider.
    """

    def __init__(self, n: int, *, xml_file=None, frame_skip: int = 10, body=SLIDER):
        """Compile (or reuse) the n-body model and make its data and (n, J) views."""
        self.body = body = body_spec(body)
        self.model, self.index = build_multi_model(n, xml_file, frame_skip, body)
        self.data = mujoco.MjData(self.model)
        self.n = int(n)
        self.frame_skip = int(frame_skip)
        self.dt = float(self.model.opt.timestep) * self.frame_skip
        j = body.n_joints
        self.qpos = self.data.qpos.reshape(self.n, j)  # views into the MjData
        self.qvel = self.data.qvel.reshape(self.n, j)
        self.ctrl = self.data.ctrl.reshape(self.n, j)
        first = [self.model.joint(multi_prefix(0) + name).id for name in body.joints]
        self.low = self.model.jnt_range[first, 0].copy()
        self.high = self.model.jnt_range[first, 1].copy()
        ctrl_range = self.model.actuator_ctrlrange[self.index.ctrl[0]]
        self.ctrl_low, self.ctrl_high = ctrl_range[:, 0].copy(), ctrl_range[:, 1].copy()
        self._divergence = memoryview(self.data.warning.number[DIVERGENCE_SLICE])
        self._no_divergence = self._divergence.tobytes()

    def reset(self, qpos) -> None:
        """Reset all masses to rest at positions qpos (N, 2)."""
        mujoco.mj_resetData(self.model, self.data)
        self.qpos[:] = qpos
        mujoco.mj_forward(self.model, self.data)

    def place(self, which, qpos) -> None:
        """Put the masses selected by ``which`` (bool (N,)) at rest at qpos (k, 2), as if reset.

        Velocity and the solver's warm start are zeroed, as ``mj_resetData`` does, so that a
        mass placed here continues exactly like a single env reset at the same position.
        """
        self.qpos[which] = qpos
        self.qvel[which] = 0.0
        self.data.qacc_warmstart.reshape(self.n, -1)[which] = 0.0

    def step(self, ctrl) -> np.ndarray:
        """Hold commands ctrl (N, 2) for one control step; return limit_active, bool (N, 2).

        Commands outside ctrlrange are clamped by MuJoCo. Raises SimulationInstabilityError
        if MuJoCo flagged a divergence or the state went non-finite.
        """
        self.ctrl[:] = ctrl
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        if (self._divergence.tobytes() != self._no_divergence
                or not np.isfinite(self.data.qpos).all()):
            raise_if_unstable(self.model, self.data)
        return self.index.limit_active(self.data)
