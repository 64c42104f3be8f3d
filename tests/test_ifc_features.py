"""Features, tasks and regression data (paper §3.2, §4)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ifc_bench.ifc import (CostFunction, GradientPolicy, RBFFeatures, Trajectory, demo_stats, mix,
                 regression_data)


def test_default_grid_is_the_papers():
    features = RBFFeatures()
    assert features.n_features == 25 and features.n_states == 2
    assert np.allclose(features.centers.min(axis=0), 0) and np.allclose(features.centers.max(axis=0), 1)
    # The paper's 1/(2πσ) normalization, at a centre.
    assert np.isclose(features.phi(features.centers[7])[7], 1 / (2 * np.pi * features.sigma))


@pytest.mark.parametrize("grid", [(5, 5), (7,), (3, 4, 5)])
def test_roughness_vanishes_on_affine_costs_only(grid):
    s = len(grid)
    features = RBFFeatures(grid=grid, low=(0.0,) * s, high=(1.0,) * s)
    r = features.roughness()
    f = features.n_features
    assert r.shape == (f, f) and np.allclose(r, r.T)
    affine = np.column_stack([np.ones(f), features.centers])           # 1 + S directions
    assert np.allclose(r @ affine, 0, atol=1e-12)
    # Exactly those: the null space has dimension 1 + S, and curvature costs.
    assert np.sum(np.linalg.eigvalsh(r) > 1e-9) == f - 1 - s
    bowl = (features.centers ** 2).sum(axis=1)
    assert bowl @ r @ bowl > 0


@pytest.mark.parametrize("batch", [(), (4,), (3, 5)])
def test_shapes(batch):
    features = RBFFeatures(grid=(3, 4), sigma=0.3)
    q = np.random.default_rng(0).uniform(size=batch + (2,))
    assert features.phi(q).shape == batch + (12,)
    assert features.jacobian(q).shape == batch + (12, 2)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.05, 1.0), st.lists(st.floats(-0.2, 1.2), min_size=2, max_size=2))
def test_jacobian_matches_central_differences(sigma, q):
    features = RBFFeatures(sigma=sigma)
    q = np.array(q)
    eps = 1e-6
    numeric = np.stack([(features.phi(q + eps * e) - features.phi(q - eps * e)) / (2 * eps)
                        for e in np.eye(2)], axis=-1)
    scale = np.abs(features.jacobian(q)).max() + 1e-12
    assert np.allclose(features.jacobian(q), numeric, atol=1e-7 * scale, rtol=1e-5)


@pytest.mark.parametrize("kwargs, match", [
    ({"sigma": 0.0}, "sigma"), ({"sigma": -1.0}, "sigma"), ({"sigma": np.nan}, "sigma"),
    ({"grid": ()}, "grid"), ({"grid": (0, 5)}, "grid"),
    ({"low": (0, 0, 0)}, "low"), ({"low": (1, 1), "high": (0, 0)}, "high"),
])
def test_bad_features(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RBFFeatures(**kwargs)


def test_bad_state_shape():
    with pytest.raises(ValueError, match=r"q: expected shape \(\.\.\., 2\), got \(3,\)"):
        RBFFeatures().phi(np.zeros(3))


def test_policy_is_negative_gain_times_gradient():
    features = RBFFeatures()
    rng = np.random.default_rng(1)
    dictionary, a = rng.standard_normal((25, 6)), rng.uniform(size=6)
    beta = mix(dictionary, a)
    assert np.allclose(beta, dictionary @ a)
    q = rng.uniform(size=(10, 2))
    policy = GradientPolicy(features, beta, lam=0.3)
    assert np.allclose(policy(q), -0.3 * CostFunction(features, beta).gradient(q))
    clipped = GradientPolicy(features, beta, lam=100.0, ctrl_range=[[-1, 1], [-1, 1]])
    assert np.all(np.abs(clipped(q)) <= 1) and np.any(np.abs(clipped.raw(q)) > 1)


def test_mix_rejects_mismatched_coefficients():
    with pytest.raises(ValueError, match="coefficients"):
        mix(np.zeros((25, 6)), np.zeros(5))


def _trajectory(rng, n=30, mask=None):
    positions = np.cumsum(rng.normal(0, 0.01, (n + 1, 2)), axis=0) + 0.5
    return Trajectory(positions, np.zeros((n, 2)),
                      np.zeros(n, bool) if mask is None else mask, dt=0.02)


def test_regression_data_is_equation_2():
    features = RBFFeatures()
    rng = np.random.default_rng(2)
    traj = _trajectory(rng)
    y, phi = regression_data(traj, features, lam=0.5)
    assert y.shape == (60,) and phi.shape == (60, 25)
    t = 7
    assert np.allclose(y[2 * t:2 * t + 2], (traj.positions[t + 1] - traj.positions[t]) / 0.02)
    assert np.allclose(phi[2 * t:2 * t + 2], -0.5 * features.jacobian(traj.positions[t]).T)


def _gapped_pair(seed):
    """Two trajectories: 30 steps with masked transitions 3, 4 and 20, and 12 steps."""
    rng = np.random.default_rng(seed)
    mask = np.zeros(30, bool)
    mask[[3, 4, 20]] = True
    return [_trajectory(rng, mask=mask), _trajectory(rng, n=12)]


def test_sufficient_statistics_match_the_stacked_regression():
    features = RBFFeatures()
    trajs = _gapped_pair(3)
    stats = demo_stats(trajs, features, lam=0.7)
    for i, traj in enumerate(trajs):
        y, phi = regression_data(traj, features, lam=0.7)
        assert np.allclose(stats.gram[i], phi.T @ phi)
        assert np.allclose(stats.moment[i], phi.T @ y)
        assert np.isclose(stats.yy[i], y @ y)
        assert stats.n_samples[i] == y.size
    assert stats.n_samples[0] == 2 * 27


def test_unmasked_nan_is_rejected_and_masked_nan_is_dropped():
    features = RBFFeatures()
    rng = np.random.default_rng(4)
    traj = _trajectory(rng, n=10)
    positions = traj.positions.copy()
    positions[5] = np.nan
    with pytest.raises(ValueError, match=r"non-finite values in transitions \[4, 5\]"):
        demo_stats([Trajectory(positions, traj.commands, traj.mask, 0.02)], features)
    mask = np.zeros(10, bool)
    mask[[4, 5]] = True
    stats = demo_stats([Trajectory(positions, traj.commands, mask, 0.02)], features)
    assert stats.n_samples[0] == 16 and np.all(np.isfinite(stats.gram))


def test_trajectory_validation_names_both_sizes():
    with pytest.raises(ValueError, match=r"one fewer commands than positions"):
        Trajectory(np.zeros((11, 2)), np.zeros((11, 2)), np.zeros(10, bool), 0.02)
    with pytest.raises(ValueError, match="mask"):
        Trajectory(np.zeros((11, 2)), np.zeros((10, 2)), np.zeros(10), 0.02)


def test_actuator_response_is_modelled_exactly():
    # A body whose realized velocity lags the command: y_t = 0.7 u_t + 0.3 u_{t−1}.
    features = RBFFeatures()
    rng = np.random.default_rng(5)
    beta = rng.standard_normal(25) * 0.1
    taps = (0.7, 0.3)
    q, previous = np.array([0.3, 0.6]), np.zeros(2)
    positions = [q]
    for _ in range(150):
        command = GradientPolicy(features, beta).raw(q)
        q = q + 0.02 * (taps[0] * command + taps[1] * previous)
        previous = command
        positions.append(q)
    traj = Trajectory(np.array(positions), np.zeros((150, 2)), np.zeros(150, bool), 0.02)
    assert np.all((traj.positions > 0) & (traj.positions < 1))
    from ifc_bench.ifc import flat_betas
    exact = flat_betas(demo_stats([traj], features, response=taps), ridge=1e-12)[0]
    first_order = flat_betas(demo_stats([traj], features), ridge=1e-12)[0]
    y, phi = regression_data(traj, features, response=taps)
    assert np.allclose(phi @ beta, y, atol=1e-12)
    assert np.linalg.norm(phi @ (exact - beta)) < 1e-7 * np.linalg.norm(y)   # ridge bias only
    assert np.linalg.norm(phi @ (first_order - beta)) > 1e-3 * np.linalg.norm(y)


def test_response_drops_transitions_after_a_masked_one():
    features = RBFFeatures()
    rng = np.random.default_rng(6)
    mask = np.zeros(30, bool)
    mask[10] = True
    traj = _trajectory(rng, mask=mask)
    assert demo_stats([traj], features, response=(0.8, 0.15, 0.05)).n_samples[0] == 2 * 27
    with pytest.raises(ValueError, match="response"):
        demo_stats([traj], features, response=[np.nan])


def _differenced_noise_covariance(keep, ratio):
    """I + ratio·K on the kept transitions (ifc.regression's docstring), built densely."""
    kept = np.flatnonzero(keep)
    c = np.eye(kept.size) * (1 + 2 * ratio)
    for a in range(kept.size - 1):
        if kept[a + 1] == kept[a] + 1:
            c[a, a + 1] = c[a + 1, a] = -ratio
    return kept, c


def test_position_noise_statistics_are_generalized_least_squares():
    # Mask gaps break the lag-1 chain; a response tap drops the transition after each gap.
    features = RBFFeatures()
    trajs = _gapped_pair(7)
    taps = (0.8, 0.2)
    stats = demo_stats(trajs, features, lam=0.7, response=taps, position_noise=3.0)
    for i, traj in enumerate(trajs):
        y, phi = regression_data(traj, features, lam=0.7, response=taps)
        keep = ~traj.mask
        keep[1:] &= ~traj.mask[:-1]
        _, c = _differenced_noise_covariance(keep, 3.0)
        w = np.kron(np.linalg.inv(c), np.eye(2))        # rows of y and phi are (t, s)
        assert np.allclose(stats.gram[i], phi.T @ w @ phi)
        assert np.allclose(stats.moment[i], phi.T @ w @ y)
        assert np.isclose(stats.yy[i], y @ w @ y)
        assert stats.n_samples[i] == y.size
    plain = demo_stats(trajs, features, lam=0.7, response=taps)
    same = demo_stats(trajs, features, lam=0.7, response=taps, position_noise=0.0)
    for name in ("gram", "moment", "yy", "n_samples"):
        assert np.array_equal(getattr(plain, name), getattr(same, name))
    with pytest.raises(ValueError, match="position_noise"):
        demo_stats(trajs, features, position_noise=-1.0)


def test_position_noise_model_estimates_better_under_position_noise():
    # Positions observed with white noise: the finite-difference velocities carry lag-1
    # correlated noise, which the generalized least-squares statistics model.
    from ifc_bench.ifc import flat_betas
    features = RBFFeatures()
    rng = np.random.default_rng(8)
    beta = rng.standard_normal(25) * 0.1
    q, positions = np.array([0.3, 0.6]), []
    positions.append(q)
    for _ in range(200):
        q = q + 0.02 * GradientPolicy(features, beta).raw(q)
        positions.append(q)
    clean = np.array(positions)
    errors = {0.0: [], 100.0: []}
    for _ in range(20):
        seen = clean + rng.normal(0, 2e-3, clean.shape)
        traj = Trajectory(seen, np.zeros((200, 2)), np.zeros(200, bool), 0.02)
        y_clean, phi_clean = regression_data(Trajectory(clean, traj.commands, traj.mask, 0.02),
                                             features)
        for ratio in errors:
            stats = demo_stats([traj], features, position_noise=ratio)
            b = flat_betas(stats, stats.relative_ridge(1e-4))[0]
            errors[ratio].append(np.linalg.norm(phi_clean @ (b - beta)))
    assert np.mean(errors[100.0]) < 0.5 * np.mean(errors[0.0])
