"""The MuJoCo body the experiments run on: the demonstrator and every imitator, batched."""

from __future__ import annotations

import numpy as np

from ifc_bench.envs.batch import batch_policy_rollout, batch_rollout
from ifc_bench.envs.bodies import SLIDER, body_spec
from ifc_bench.envs.kinematics import arm_features, arm_kinematics
from ifc_bench.envs.model import build_model, velocity_response
from ifc_bench.ifc import RBFFeatures

__all__ = ["Body", "body_features", "cost_symbol", "joint_range"]


def body_features(body, features: RBFFeatures):
    """φ of a body's joint state for task features on the box: the slider's are the task
    features themselves, the arm's are composed with its hand's kinematics."""
    spec = body_spec(body)
    return features if spec.hand is None else arm_features(features, body=spec)


def cost_symbol(body) -> str:
    """How a figure names a task's cost on ``body``: f(q) where the tasks are on the joint
    state (the slider), f(x) of the hand's position otherwise (the arm)."""
    return "f(q)" if body_spec(body).hand is None else "f(x), x the hand"


def joint_range(body) -> dict:
    """``{"low": [...], "high": [...]}``, the body's joint ranges from its MJCF."""
    _, index = build_model(body=body_spec(body))
    return {"low": index.range_low[0, :, 0].tolist(), "high": index.range_high[0, :, 0].tolist()}


class Body:
    """Closed-loop rollouts of many tasks or policies at once on a MuJoCo body.

    Parameters
    ----------
    features : ifc.RBFFeatures or ifc.KinematicFeatures
        φ of the body's joint state (``body_features``).
    lam : float
        λ of eq. 1 for the descent policies.
    n_steps : int
        Control steps T of every trajectory.
    body : str or envs.bodies.BodySpec
        ``"slider"`` (default) or ``"arm"``.
    """

    def __init__(self, features, *, lam, n_steps, body=SLIDER):
        self.features, self.lam, self.n_steps = features, float(lam), int(n_steps)
        self.spec = body_spec(body)

    @property
    def name(self) -> str:
        """The body's name (``"slider"``, ``"arm"``)."""
        return self.spec.name

    def starts(self, unit):
        """Start states for start points drawn in the task box [0, 1]² (n, 2): the slider's
        are the points, the arm's the one pose whose hand is there (inverse kinematics)."""
        if self.spec.hand is None:
            return unit
        return arm_kinematics(body=self.spec).inverse(unit)

    def run_betas(self, betas, starts):
        """The descent policies −λ J(q)ᵀ β_i from starts (N, J): an ``envs.Rollout`` of N."""
        return batch_rollout(betas, starts, self.n_steps, lam=self.lam, features=self.features,
                             body=self.spec)

    def run_policy(self, policy, starts):
        """Any batched policy q (N, J) → command (N, J) from starts (N, J): an ``envs.Rollout``."""
        return batch_policy_rollout(policy, starts, self.n_steps, body=self.spec)

    @classmethod
    def named(cls, body, *, lam, n_steps):
        """The body ``body`` (a name or spec) with its joint-state features on the default
        RBF grid (``body_features``): what a new recording runs on."""
        return cls(body_features(body, RBFFeatures()), lam=lam, n_steps=n_steps, body=body)

    @classmethod
    def for_dataset(cls, dataset, n_steps):
        """The body a dataset was recorded on, for trajectories of ``n_steps`` steps."""
        return cls(dataset.make_features(), lam=dataset.lam, n_steps=n_steps, body=dataset.body)

    @property
    def response(self):
        """The body's velocity-response taps (``velocity_response``)."""
        return np.array(velocity_response(body=self.spec))

    @staticmethod
    def ctrl_range(body=SLIDER):
        """The actuators' ctrlrange, [[lo, hi]] per joint, shape (J, 2), from the MJCF."""
        model, index = build_model(body=body_spec(body))
        return model.actuator_ctrlrange[index.ctrl[0]].copy()
