"""The MuJoCo body the experiments run on: the demonstrator and every imitator, batched."""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["Body", "velocity_response"]


@functools.lru_cache(maxsize=4)
def velocity_response(frame_skip=10, max_taps=20, tol=1e-10):
    """Taps h_k of the slider's velocity response: realized velocity Σ_k h_k u_{t−k}.

    Measured on the MuJoCo model from an impulse: a unit command for one control step from
    rest, then zero, away from the walls. The servo is linear, so the taps describe every
    command sequence; they stop once the rest of the response is below ``tol``.
    """
    import mujoco

    from envs.model import build_model
    model, index = build_model(frame_skip=frame_skip)
    data = mujoco.MjData(model)
    axis = index.qpos[0, 0]
    data.qpos[index.qpos[0]] = 0.5
    mujoco.mj_forward(model, data)
    dt = model.opt.timestep * frame_skip
    taps = []
    for t in range(max_taps):
        data.ctrl[index.ctrl[0]] = (1.0 if t == 0 else 0.0, 0.0)
        before = data.qpos[axis]
        mujoco.mj_step(model, data, nstep=frame_skip)
        taps.append((data.qpos[axis] - before) / dt)
        if t > 0 and abs(1.0 - sum(taps)) < tol:
            break
    return tuple(taps)


class Body:
    """Closed-loop rollouts of many tasks or policies at once on the MuJoCo slider.

    Parameters
    ----------
    features : ifc.RBFFeatures
    lam : float
        λ of equation 1 for the descent policies.
    n_steps : int
        Control steps T of every trajectory.
    """

    def __init__(self, features, *, lam, n_steps):
        self.features, self.lam, self.n_steps = features, float(lam), int(n_steps)

    def run_betas(self, betas, starts):
        """The descent policies −λ J(q)ᵀ β_i from starts (N, 2): an envs BatchRollout."""
        from envs.batch import batch_rollout
        return batch_rollout(betas, starts, self.n_steps, lam=self.lam, features=self.features)

    def run_policy(self, policy, starts):
        """Any batched policy q (N, 2) → command (N, 2) from starts (N, 2): a BatchRollout."""
        from envs.batch import batch_policy_rollout
        return batch_policy_rollout(policy, starts, self.n_steps)

    @property
    def response(self):
        """The body's velocity-response taps (``velocity_response``)."""
        return np.array(velocity_response())
