"""The MuJoCo body the experiments run on: the demonstrator and every imitator, batched."""

from __future__ import annotations

import numpy as np

from ifc_bench.envs.batch import batch_policy_rollout, batch_rollout
from ifc_bench.envs.model import build_model, velocity_response

__all__ = ["Body"]


class Body:
    """Closed-loop rollouts of many tasks or policies at once on the MuJoCo slider.

    Parameters
    ----------
    features : ifc.RBFFeatures
    lam : float
        λ of eq. 1 for the descent policies.
    n_steps : int
        Control steps T of every trajectory.
    """

    def __init__(self, features, *, lam, n_steps):
        self.features, self.lam, self.n_steps = features, float(lam), int(n_steps)

    def run_betas(self, betas, starts):
        """The descent policies −λ J(q)ᵀ β_i from starts (N, 2): an ``envs.Rollout`` of N."""
        return batch_rollout(betas, starts, self.n_steps, lam=self.lam, features=self.features)

    def run_policy(self, policy, starts):
        """Any batched policy q (N, 2) → command (N, 2) from starts (N, 2): an ``envs.Rollout``."""
        return batch_policy_rollout(policy, starts, self.n_steps)

    @classmethod
    def for_dataset(cls, dataset, n_steps):
        """The body a dataset was recorded on, for trajectories of ``n_steps`` steps."""
        return cls(dataset.make_features(), lam=dataset.lam, n_steps=n_steps)

    @property
    def response(self):
        """The body's velocity-response taps (``velocity_response``)."""
        return np.array(velocity_response())

    @staticmethod
    def ctrl_range():
        """The actuators' ctrlrange, [[lo, hi]] per axis in m/s, shape (2, 2), from the MJCF."""
        model, index = build_model()
        return model.actuator_ctrlrange[index.ctrl[0]].copy()
