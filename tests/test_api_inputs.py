"""Bad input to the Python API: a ValueError naming the argument, never a silent NaN or an
AttributeError (issue 11, §2's Python cases)."""

import numpy as np
import pytest

from ifc_bench.ifc import (BehaviorCloning, DictionaryFromCoefficients, DictionaryLearner,
                           FlatImitator, IncrementalDictionaryLearner, OnlineDictionaryLearner,
                           RBFFeatures, Trajectory, demo_stats, first_order_rollout)

FEATURES = RBFFeatures()
DT, LAM = 0.02, 0.05


def _rollout(n=12, n_steps=40, seed=0):
    rng = np.random.default_rng(seed)
    betas = rng.standard_normal((n, 25))
    positions, mask = first_order_rollout(FEATURES, betas, rng.uniform(0.2, 0.8, (n, 2)),
                                          n_steps, dt=DT, lam=LAM)
    return positions, mask


def _trajectories(n=12):
    positions, mask = _rollout(n)
    commands = np.diff(positions, axis=1) / DT
    return [Trajectory(positions[i], commands[i], mask[i], DT) for i in range(n)]


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_first_order_rollout_refuses_non_finite_betas(bad):
    betas = np.zeros((3, 25))
    betas[1, 7] = bad
    with pytest.raises(ValueError, match=r"betas: expected finite values, got non-finite ones "
                                         r"in tasks \[1\]"):
        first_order_rollout(FEATURES, betas, np.full((3, 2), 0.5), 10)


@pytest.mark.parametrize("kwargs, message", [
    ({"q0": [[0.5, np.nan]]}, r"q0: expected finite starts inside the features' box"),
    ({"n_steps": 0}, r"n_steps: expected an int >= 1, got 0"),
    ({"n_steps": 2.5}, r"n_steps: expected an int >= 1, got 2.5"),
    ({"dt": np.nan}, r"dt: expected a finite value > 0, got nan"),
    ({"dt": -0.02}, r"dt: expected a finite value > 0, got -0.02"),
    ({"lam": 0.0}, r"lam: expected a finite value > 0, got 0.0"),
])
def test_first_order_rollout_names_the_bad_argument(kwargs, message):
    args = {"q0": [[0.5, 0.5]], "n_steps": 10, "dt": 0.02, "lam": 1.0} | kwargs
    with pytest.raises(ValueError, match=message):
        first_order_rollout(FEATURES, np.zeros((1, 25)), **args)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_trajectory_refuses_non_finite_commands(bad):
    positions = np.full((6, 2), 0.5)
    commands = np.zeros((5, 2))
    commands[3, 0] = bad
    with pytest.raises(ValueError, match=r"commands: expected finite values, got non-finite "
                                         r"ones in transitions \[3\]"):
        Trajectory(positions, commands, np.zeros(5, bool), DT)


def test_trajectory_refuses_a_dt_that_is_not_a_number():
    with pytest.raises(ValueError, match=r"dt: expected a finite value > 0, got '0.02'"):
        Trajectory(np.full((3, 2), 0.5), np.zeros((2, 2)), np.zeros(2, bool), "0.02")


@pytest.mark.parametrize("solver", ["recursive", "moments", "surrogate"])
@pytest.mark.parametrize("param, value, message", [
    ("forget", np.nan, r"forget: expected a finite value >= 0, got nan"),
    ("forget", -1.0, r"forget: expected a finite value >= 0, got -1.0"),
    ("inner_iter", 0, r"inner_iter: expected an int >= 1, got 0"),
    ("inner_iter", 2.0, r"inner_iter: expected an int >= 1, got 2.0"),
    ("damping", np.nan, r"damping: expected a finite value > 0, got nan"),
    ("flat_ridge", 0.0, r"flat_ridge: expected a finite value > 0"),
])
def test_online_learner_checks_every_parameter_whichever_solver_runs(solver, param, value,
                                                                      message):
    stats = demo_stats(_trajectories(), FEATURES, LAM)
    online = OnlineDictionaryLearner(FEATURES, 3, lam=LAM, solver=solver, **{param: value})
    with pytest.raises(ValueError, match=message):
        online.partial_fit(stats)
    assert not hasattr(online, "components_") and not hasattr(online, "n_seen_")


@pytest.mark.parametrize("solver", ["recursive", "moments", "surrogate"])
def test_online_partial_fit_refuses_an_all_masked_batch_and_counts_nothing(solver):
    positions, mask = _rollout(12)
    online = OnlineDictionaryLearner(FEATURES, 3, lam=LAM, solver=solver)
    online.partial_fit(demo_stats(None, FEATURES, LAM, positions=positions[:8],
                                  mask=mask[:8], dt=DT))
    seen, atoms = online.n_seen_, online.components_.copy()
    masked = np.ones_like(mask[8:])
    with pytest.raises(ValueError, match=r"demonstrations: demonstration 0 of the batch has no "
                                         r"usable sample \(every transition masked; 4 of 4"):
        online.partial_fit(demo_stats(None, FEATURES, LAM, positions=positions[8:],
                                      mask=masked, dt=DT))
    assert online.n_seen_ == seen == 8
    np.testing.assert_array_equal(online.components_, atoms)
    partly = mask[8:].copy()
    partly[2] = True                                      # one demonstration wholly masked
    with pytest.raises(ValueError, match=r"demonstration 2 of the batch has no usable sample"):
        online.partial_fit(demo_stats(None, FEATURES, LAM, positions=positions[8:],
                                      mask=partly, dt=DT))
    assert online.n_seen_ == 8
    with pytest.raises(ValueError, match=r"no usable sample"):   # fit forgets, then refuses
        OnlineDictionaryLearner(FEATURES, 3, lam=LAM, solver=solver).fit(
            demo_stats(None, FEATURES, LAM, positions=positions[8:], mask=masked, dt=DT))


KNOWN = np.linalg.qr(np.random.default_rng(3).standard_normal((25, 2)))[0]
LEARNERS = [FlatImitator(FEATURES, lam=LAM), DictionaryLearner(FEATURES, 2, lam=LAM),
            OnlineDictionaryLearner(FEATURES, 2, lam=LAM),
            IncrementalDictionaryLearner(FEATURES, KNOWN, lam=LAM),
            BehaviorCloning(FEATURES), DictionaryFromCoefficients(FEATURES, lam=LAM)]


def _fit(model, demonstrations):
    if isinstance(model, DictionaryFromCoefficients):
        return model.fit(demonstrations, np.ones((12, 2)))
    return model.fit(demonstrations)


@pytest.mark.parametrize("model", LEARNERS, ids=lambda m: type(m).__name__)
@pytest.mark.parametrize("demonstrations, message", [
    (np.zeros((12, 41, 2)), r"demonstrations: expected a Trajectory.*a sequence of Trajectory"
                            r".*got an ndarray of shape \(12, 41, 2\)"),
    ([np.zeros((41, 2))] * 12, r"demonstrations\[0\]: expected a Trajectory, got an ndarray "
                               r"of shape \(41, 2\)"),
    ("demos.npz", r"demonstrations: expected a Trajectory.*got a str"),
    (None, r"demonstrations: expected a Trajectory.*got None|got a NoneType"),
    ([], r"demonstrations: expected at least one demonstration, got none"),
    (7, r"demonstrations: expected a Trajectory.*got a int"),
])
def test_fit_says_what_it_expected_instead_of_an_attribute_error(model, demonstrations,
                                                                 message):
    with pytest.raises(ValueError, match=message):
        _fit(model, demonstrations)


@pytest.mark.parametrize("model", LEARNERS, ids=lambda m: type(m).__name__)
def test_the_same_learners_fit_the_trajectories_themselves(model):
    trajectories = _trajectories()
    fitted = _fit(model, trajectories)                    # the checks above refuse no good input
    assert any(name.endswith("_") for name in vars(fitted))
    assert _fit(model, tuple(trajectories)) is model
