"""The policy-field error and the policy metric M (ifc.fields), and metric-aware comparisons."""

import numpy as np
import pytest

from ifc_bench.ifc import (BehaviorCloning, RBFFeatures, Trajectory, descent_field, descent_velocity,
                 field_error, match_atoms, policy_metric, principal_angles, state_grid)


@pytest.fixture
def features():
    return RBFFeatures()


def test_grid_covers_the_box_with_its_borders(features):
    grid = state_grid(features, 5)
    assert grid.shape == (25, 2)
    np.testing.assert_array_equal(grid.min(axis=0), features.low)
    np.testing.assert_array_equal(grid.max(axis=0), features.high)
    assert len(np.unique(grid, axis=0)) == 25


def test_descent_field_is_eq_1_at_every_state(features):
    rng = np.random.default_rng(0)
    betas, grid = rng.normal(size=(3, features.n_features)), state_grid(features, 7)
    field = descent_field(features, betas, grid, lam=0.7)
    assert field.shape == (3, len(grid), 2)
    for i, beta in enumerate(betas):
        expected = descent_velocity(features, np.repeat(beta[None], len(grid), 0), grid, 0.7)
        np.testing.assert_allclose(field[i], expected, rtol=1e-12, atol=1e-15)


def test_a_given_jacobian_is_used_and_checked_against_the_states(features):
    rng = np.random.default_rng(2)
    betas, grid = rng.normal(size=(2, features.n_features)), state_grid(features, 6)
    jac = features.jacobian(grid)
    np.testing.assert_array_equal(descent_field(features, betas, grid, 0.5, jac),
                                  descent_field(features, betas, grid, 0.5))
    # J of other states, or of another feature set, is a clear error, not a wrong field
    with pytest.raises(ValueError, match=r"jacobian: expected J\(q\) of shape .*\(36, 25, 2\)"
                                         r".*got \(25, 25, 2\)"):
        descent_field(features, betas, grid, jacobian=features.jacobian(state_grid(features, 5)))
    with pytest.raises(ValueError, match=r"got \(36, 2, 25\)"):
        descent_field(features, betas, grid, jacobian=np.swapaxes(jac, 1, 2))


def test_exact_scores_zero_standing_still_one_and_scale_matters(features):
    rng = np.random.default_rng(1)
    betas, grid = rng.normal(size=(4, features.n_features)), state_grid(features)
    reference = descent_field(features, betas, grid)
    np.testing.assert_array_equal(field_error(reference, reference), np.zeros(4))
    np.testing.assert_allclose(field_error(reference, np.zeros_like(reference)), 1.0)
    np.testing.assert_allclose(field_error(reference, 1.5 * reference), 0.5)
    with pytest.raises(ValueError, match="field: expected the reference's shape"):
        field_error(reference, reference[:, :-1])


def test_the_field_error_is_a_norm_in_the_policy_metric(features):
    rng = np.random.default_rng(2)
    beta, beta_hat = rng.normal(size=(2, features.n_features))
    grid = state_grid(features, 21)
    metric = policy_metric(features, grid)
    np.testing.assert_allclose(metric, metric.T)
    assert np.linalg.eigvalsh(metric).min() > -1e-12
    lam = 1.3
    error = field_error(descent_field(features, beta, grid, lam),
                        descent_field(features, beta_hat, grid, lam))[0]
    d = beta_hat - beta
    np.testing.assert_allclose(error**2, (d @ metric @ d) / (beta @ metric @ beta), rtol=1e-10)


def test_comparisons_in_a_metric(features):
    rng = np.random.default_rng(3)
    true = rng.normal(size=(features.n_features, 3))
    eye = np.eye(features.n_features)
    order, cosine, _ = match_atoms(true, true[:, [2, 0, 1]] * [2.0, -1.0, 0.5], eye)
    np.testing.assert_array_equal(order, [1, 2, 0])
    np.testing.assert_allclose(cosine, 1.0)
    np.testing.assert_allclose(principal_angles(true, true, eye), principal_angles(true, true))
    metric = policy_metric(features, state_grid(features))
    mixed = true @ rng.normal(size=(3, 3))                   # the same span, other atoms
    assert np.degrees(principal_angles(true, mixed, metric)).max() < 1e-5
    other = rng.normal(size=(features.n_features, 3))
    root = np.linalg.cholesky(metric + 1e-12 * np.eye(len(metric))).T
    np.testing.assert_allclose(principal_angles(true, other, metric),
                               principal_angles(root @ true, root @ other), atol=1e-6)
    with pytest.raises(ValueError, match="metric: expected a finite"):
        match_atoms(true, true, np.eye(3))


def test_behavior_cloning_field_is_its_policy_at_every_state(features):
    rng = np.random.default_rng(4)
    demos = [Trajectory(rng.uniform(0, 1, (31, 2)), rng.normal(size=(30, 2)),
                        np.zeros(30, bool), 0.02) for _ in range(2)]
    cloner = BehaviorCloning(features).fit(demos)
    grid = state_grid(features, 6)
    field = cloner.field(grid)
    assert field.shape == (2, len(grid), 2)
    for i in range(2):
        np.testing.assert_allclose(field[i], cloner.policy(np.full(len(grid), i))(grid),
                                   rtol=1e-12)
