"""The arm's analytic forward kinematics x = FK(q), its Jacobian and inverse, read off the MJCF.

A planar chain of hinges about +z: joint k turns everything after it, link k has length l_k,
and the hand is at x = base + Σ_k l_k (cos θ_k, sin θ_k), θ_k = q_1 + ... + q_k (world x, y).
The lengths and the base come from the compiled model, so the formulas follow the file;
``tests/test_arm_kinematics.py`` checks them against MuJoCo's site positions and ``mj_jacSite``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ifc_bench.ifc import KinematicFeatures, RBFFeatures

from .bodies import ARM, body_spec
from .model import build_model

__all__ = ["PlanarArm", "arm_kinematics", "arm_features"]


class PlanarArm:
    """The forward kinematics of a planar hinge chain (no MuJoCo needed once built).

    Parameters
    ----------
    base : array (2,)
        The first joint's position in the world's x, y (m).
    lengths : array (J,)
        Link lengths l_k (m): joint k to joint k + 1, the last to the hand.
    low, high : array (J,)
        The joint ranges (rad).
    """

    def __init__(self, base, lengths, low, high):
        self.base = np.asarray(base, dtype=float).reshape(2)
        self.lengths = np.asarray(lengths, dtype=float).reshape(-1)
        self.low = np.asarray(low, dtype=float).reshape(-1)
        self.high = np.asarray(high, dtype=float).reshape(-1)
        self.n_joints = len(self.lengths)

    def __repr__(self):
        return (f"PlanarArm(base={self.base.tolist()}, lengths={self.lengths.tolist()}, "
                f"low={self.low.tolist()}, high={self.high.tolist()})")

    def _angles(self, q):
        q = np.asarray(q, dtype=float)
        if q.ndim < 1 or q.shape[-1] != self.n_joints:
            raise ValueError(f"q: expected joint angles of shape (..., {self.n_joints}), got "
                             f"{q.shape}")
        return np.cumsum(q, axis=-1)

    def forward(self, q):
        """The hand position x = FK(q): (..., J) → (..., 2)."""
        theta = self._angles(q)
        return self.base + np.stack([np.cos(theta) @ self.lengths,
                                     np.sin(theta) @ self.lengths], axis=-1)

    def jacobian(self, q):
        """J_FK(q) = ∂x/∂q: (..., J) → (..., 2, J)."""
        theta = self._angles(q)
        # joint k moves every link from k on: ∂x/∂q_k = Σ_{m ≥ k} l_m (−sin θ_m, cos θ_m)
        dx = np.cumsum((-np.sin(theta) * self.lengths)[..., ::-1], axis=-1)[..., ::-1]
        dy = np.cumsum((np.cos(theta) * self.lengths)[..., ::-1], axis=-1)[..., ::-1]
        return np.stack([dx, dy], axis=-2)

    def inverse(self, x):
        """The one pose q with FK(q) = x and q within the ranges: (..., 2) → (..., 2).

        Two links only: the elbow angle is the positive arccos of the law of cosines (the
        elbow range keeps it on that side). ValueError naming the first point out of reach.
        """
        if self.n_joints != 2:
            raise ValueError(f"inverse: only for two links, this arm has {self.n_joints}")
        x = np.asarray(x, dtype=float)
        if x.ndim < 1 or x.shape[-1] != 2:
            raise ValueError(f"x: expected hand positions of shape (..., 2), got {x.shape}")
        (l1, l2), p = self.lengths, x - self.base
        r2 = np.sum(p * p, axis=-1)
        cos_elbow = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        elbow = np.arccos(np.clip(cos_elbow, -1.0, 1.0))
        shoulder = (np.arctan2(p[..., 1], p[..., 0])
                    - np.arctan2(l2 * np.sin(elbow), l1 + l2 * np.cos(elbow)))
        q = np.stack([shoulder, elbow], axis=-1)
        bad = (np.abs(cos_elbow) > 1) | np.any((q < self.low) | (q > self.high), axis=-1)
        if np.any(bad):
            i = tuple(int(k) for k in np.unravel_index(np.flatnonzero(bad)[0], bad.shape))
            raise ValueError(f"x: expected hand positions the arm reaches within its joint "
                             f"ranges, got x{list(i)} = {x[i].tolist()} "
                             f"({int(bad.sum())} of {bad.size} out of reach)")
        return q

    def reachable(self, x):
        """Whether each hand position (..., 2) has a pose within the ranges: bool (...)."""
        x = np.asarray(x, dtype=float)
        ok = np.empty(x.shape[:-1], dtype=bool)
        flat, out = x.reshape(-1, 2), ok.reshape(-1)
        for i, point in enumerate(flat):
            try:
                self.inverse(point)
                out[i] = True
            except ValueError:
                out[i] = False
        return ok


def arm_kinematics(xml_file=None, body=ARM) -> PlanarArm:
    """The PlanarArm of an arm MJCF: base and link lengths from the compiled bodies and site."""
    spec = body_spec(body)
    if spec.hand is None:
        raise ValueError(f"body: expected an arm with a hand site, got {spec.name!r}")
    model, index = build_model(xml_file, body=spec)
    joints = [model.joint(name).id for name in spec.joints]
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # at q = 0 every link lies along +x
    anchors = [data.xanchor[j] for j in joints] + [data.site(spec.hand).xpos]
    points = np.array(anchors)
    if np.ptp(points[:, 2]) > 1e-12 or np.abs(points[:, 1] - points[0, 1]).max() > 1e-12:
        raise ValueError(f"xml_file: expected a planar arm lying along +x at q = 0, got "
                         f"joint and hand positions {points.tolist()}")
    axes = data.xaxis[joints]
    if not np.allclose(axes, [0, 0, 1], atol=1e-12):
        raise ValueError(f"xml_file: expected hinge axes along +z, got {axes.tolist()}")
    return PlanarArm(points[0, :2], np.diff(points[:, 0]), index.range_low[0, :, 0],
                     index.range_high[0, :, 0])


def arm_features(features=None, xml_file=None, body=ARM) -> KinematicFeatures:
    """The task features φ (default ``RBFFeatures()``) of the arm's hand, as functions of its
    joint angles: ``ifc.KinematicFeatures`` over ``arm_kinematics``."""
    features = RBFFeatures() if features is None else features
    arm = arm_kinematics(xml_file, body)
    return KinematicFeatures(features, arm.forward, arm.jacobian, inverse=arm.inverse,
                             n_joints=arm.n_joints)
