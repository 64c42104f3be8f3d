"""The arm's MJCF, its analytic kinematics against MuJoCo, and ifc's kinematic features."""

import mujoco
import numpy as np
import pytest

from ifc_bench.envs.bodies import ARM
from ifc_bench.envs.kinematics import arm_features, arm_kinematics
from ifc_bench.envs.model import build_model, build_multi_model
from ifc_bench.ifc import KinematicFeatures, RBFFeatures, descent_velocity, state_grid


@pytest.fixture(scope="module")
def arm():
    return arm_kinematics()


def _poses(arm, n, seed):
    return np.random.default_rng(seed).uniform(arm.low, arm.high, (n, arm.n_joints))


def test_fk_and_jacobian_match_mujoco(arm):
    model, _ = build_model(body=ARM)
    data = mujoco.MjData(model)
    site = model.site(ARM.hand).id
    jacp = np.zeros((3, model.nv))
    worst_x = worst_j = 0.0
    for q in _poses(arm, 200, 0):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        mujoco.mj_jacSite(model, data, jacp, None, site)
        worst_x = max(worst_x, np.abs(arm.forward(q) - data.site_xpos[site, :2]).max())
        worst_j = max(worst_j, np.abs(arm.jacobian(q) - jacp[:2]).max())
        assert np.abs(jacp[2]).max() < 1e-12          # planar: the hand never leaves its plane
    assert worst_x < 1e-10 and worst_j < 1e-10, (worst_x, worst_j)


def test_fk_batched_shapes_and_multi_model_copies(arm):
    q = _poses(arm, 12, 1).reshape(3, 4, 2)
    assert arm.forward(q).shape == (3, 4, 2) and arm.jacobian(q).shape == (3, 4, 2, 2)
    model, index = build_multi_model(3, body=ARM)
    data = mujoco.MjData(model)
    data.qpos[:] = q[0].reshape(-1)[:6]
    mujoco.mj_forward(model, data)
    hands = [data.site(f"mass{i}/hand").xpos[:2] for i in range(3)]
    np.testing.assert_allclose(hands, arm.forward(data.qpos.reshape(3, 2)), atol=1e-12)


def test_inverse_is_the_one_pose_and_the_box_is_reachable(arm):
    g = np.linspace(0, 1, 201)
    box = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    q = arm.inverse(box)                              # raises if any point is out of reach
    np.testing.assert_allclose(arm.forward(q), box, atol=1e-12)
    assert np.all(q > arm.low) and np.all(q < arm.high)
    assert np.all(q[:, 1] > 0)                        # the elbow's one side
    assert arm.reachable(np.array([[0.5, 1.3], [0.5, 1.1]])).tolist() == [False, True]
    with pytest.raises(ValueError, match=r"x\[0\] = \[0.5, 2.0\].*out of reach"):
        arm.inverse(np.array([[0.5, 2.0], [0.5, 0.5]]))


def test_kinematic_features_chain_rule_by_finite_differences(arm):
    features = arm_features()
    q = _poses(arm, 20, 2)
    phi, jac = features.phi_and_jacobian(q)
    np.testing.assert_allclose(phi, RBFFeatures().phi(arm.forward(q)), rtol=0, atol=0)
    eps = 1e-6
    for j in range(2):
        step = np.zeros(2)
        step[j] = eps
        numeric = (features.phi(q + step) - features.phi(q - step)) / (2 * eps)
        np.testing.assert_allclose(jac[..., j], numeric, atol=1e-8)
    beta = np.random.default_rng(3).normal(size=25)
    v = descent_velocity(features, beta, q)
    np.testing.assert_allclose(v, -np.einsum("nsj,nfs,f->nj", arm.jacobian(q),
                                             RBFFeatures().jacobian(arm.forward(q)), beta))


def test_state_grid_maps_the_task_box_back():
    features = arm_features()
    grid = state_grid(features, 11)
    assert grid.shape == (121, 2)
    np.testing.assert_allclose(features.forward(grid), state_grid(RBFFeatures(), 11), atol=1e-12)


def test_kinematic_features_validate_their_arguments():
    with pytest.raises(TypeError, match="forward, jacobian"):
        KinematicFeatures(RBFFeatures(), None, np.sin, n_joints=2)
    features = KinematicFeatures(RBFFeatures(), lambda q: q, lambda q: np.eye(2), n_joints=2)
    with pytest.raises(ValueError, match="no inverse"):
        features.state_grid()
    with pytest.raises(ValueError, match=r"q: expected joint states of shape \(\.\.\., 2\)"):
        features.phi(np.zeros(3))
