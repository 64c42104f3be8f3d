"""The three learners on ideal first-order data (paper §3.2, §3.3, §4.1, §4.2)."""

import numpy as np
import pytest

from ifc_bench.ifc import (DemoStats, DictionaryFromCoefficients, DictionaryLearner, FlatImitator,
                 infer_coefficients, match_atoms,
                 NotFittedError, RBFFeatures, demo_stats, dictionary_loss, first_order_rollout,
                 principal_angles)

LAM, DT = 0.05, 0.02
FEATURES = RBFFeatures()


def _tasks(rng, n, k, starts_per_task=1, n_steps=100, noise=0.0):
    """Dense random mixtures of a random dictionary, each task shown from several starts,
    optionally observed with Gaussian noise of standard deviation ``noise`` on positions."""
    dictionary = rng.standard_normal((25, k))
    coefficients = rng.uniform(-1, 1, (n, k))
    betas = np.repeat(coefficients @ dictionary.T, starts_per_task, axis=0)
    positions, mask = first_order_rollout(FEATURES, betas, rng.uniform(0, 1, (len(betas), 2)),
                                          n_steps, dt=DT, lam=LAM)
    if noise:
        positions = positions + noise * rng.standard_normal(positions.shape)
    per_start = demo_stats(None, FEATURES, LAM, positions=positions, mask=mask, dt=DT)
    r = starts_per_task
    stats = DemoStats(per_start.gram.reshape(n, r, 25, 25).sum(1),
                      per_start.moment.reshape(n, r, 25).sum(1),
                      per_start.yy.reshape(n, r).sum(1), per_start.n_samples.reshape(n, r).sum(1))
    return dictionary, coefficients, stats


def test_flat_imitator_recovers_beta_exactly():
    rng = np.random.default_rng(0)
    dictionary, coefficients, stats = _tasks(rng, 20, 6, starts_per_task=12)
    beta = coefficients @ dictionary.T
    flat = FlatImitator(FEATURES, lam=LAM).fit(stats)
    assert flat.coef_.shape == (20, 25)
    assert np.linalg.norm(flat.coef_ - beta) / np.linalg.norm(beta) < 1e-9


def test_dictionary_from_coefficients_recovers_d():
    rng = np.random.default_rng(1)
    dictionary, coefficients, stats = _tasks(rng, 100, 6, starts_per_task=3)
    model = DictionaryFromCoefficients(FEATURES, lam=LAM).fit(stats, coefficients)
    error = np.linalg.norm(model.components_ - dictionary) / np.linalg.norm(dictionary)
    assert error < 1e-9
    # Imitation protocol, step 1: the coefficients of the training tasks come back.
    assert np.allclose(model.transform(stats), coefficients, atol=1e-5)


def test_gradient_and_exact_solvers_agree():
    # Equation 7's descent needs ~√cond(Σ (a aᵀ) ⊗ G_i) steps; on the 5×5 grid that
    # condition number is ~1e5, so agreement is tested on a coarser, well-posed 3×3 grid.
    features = RBFFeatures(grid=(3, 3))
    rng = np.random.default_rng(2)
    coefficients = rng.uniform(-1, 1, (60, 3))
    betas = np.repeat(coefficients @ rng.standard_normal((9, 3)).T, 8, axis=0)
    positions, mask = first_order_rollout(features, betas, rng.uniform(0, 1, (480, 2)), 100,
                                          dt=DT, lam=LAM)
    stats = demo_stats(None, features, LAM, positions=positions, mask=mask, dt=DT)
    coefficients = np.repeat(coefficients, 8, axis=0)
    exact = DictionaryFromCoefficients(features, lam=LAM).fit(stats, coefficients)
    grad = DictionaryFromCoefficients(features, lam=LAM, solver="gradient").fit(stats, coefficients)
    assert 1 < grad.n_iter_ < grad.max_iter
    assert (np.linalg.norm(grad.components_ - exact.components_)
            / np.linalg.norm(exact.components_)) < 1e-6
    assert np.isclose(grad.loss_, exact.loss_, rtol=0, atol=1e-9 * stats.yy.sum())


def test_exact_d_step_on_single_start_demonstrations_with_walls():
    # The paper's setting: one trajectory per task, masses stopping at walls (masked).
    rng = np.random.default_rng(3)
    dictionary = rng.standard_normal((25, 6))
    coefficients = np.zeros((200, 6))
    for i in range(200):
        used = rng.choice(6, size=rng.integers(2, 4), replace=False)
        coefficients[i, used] = rng.uniform(0.2, 1.0, len(used))
    positions, mask = first_order_rollout(FEATURES, coefficients @ dictionary.T,
                                          rng.uniform(0, 1, (200, 2)), 100, dt=DT, lam=LAM)
    assert mask.any()
    stats = demo_stats(None, FEATURES, LAM, positions=positions, mask=mask, dt=DT)
    model = DictionaryFromCoefficients(FEATURES, lam=LAM).fit(stats, coefficients)
    assert np.linalg.norm(model.components_ - dictionary) / np.linalg.norm(dictionary) < 1e-9


# The gradient D-step measured over 5 s (README, Tests): slow.
@pytest.mark.parametrize("d_step", ["projected", "exact",
                                    pytest.param("gradient", marks=pytest.mark.slow)])
def test_full_learner_recovers_the_span(d_step):
    rng = np.random.default_rng(4)
    dictionary, coefficients, stats = _tasks(rng, 200, 6, starts_per_task=4)
    model = DictionaryLearner(FEATURES, 6, lam=LAM, d_step=d_step, max_iter=3000, tol=1e-12,
                              random_state=0).fit(stats)
    assert model.components_.shape == (25, 6) and model.coefficients_.shape == (200, 6)
    assert model.loss_ < (1e-6 if d_step == "gradient" else 1e-10) * stats.yy.sum()
    # Equation 7's steps crawl (see test_projected_step_converges_in_few_iterations).
    assert np.degrees(principal_angles(dictionary, model.components_)).max() < (
        1.0 if d_step == "gradient" else 1e-2)
    assert np.isclose(model.loss_, dictionary_loss(stats, model.components_, model.coefficients_),
                      rtol=1e-6, atol=1e-12 * stats.yy.sum())
    history = np.array(model.loss_history_)
    assert np.all(np.diff(history) <= 1e-9 * history[0])


def _sparse_tasks(seed, n=200, k=6):
    """The paper's setting: each task mixes 2 or 3 of K random atoms, shown from one start."""
    rng = np.random.default_rng(seed)
    dictionary = rng.standard_normal((25, k))
    coefficients = np.zeros((n, k))
    for i in range(n):
        used = rng.choice(k, size=rng.integers(2, 4), replace=False)
        coefficients[i, used] = rng.uniform(0.2, 1.0, len(used))
    positions, mask = first_order_rollout(FEATURES, coefficients @ dictionary.T,
                                          rng.uniform(0, 1, (n, 2)), 100, dt=DT, lam=LAM)
    return dictionary, demo_stats(None, FEATURES, LAM, positions=positions, mask=mask, dt=DT)


# The random start measured over 5 s (README, Tests): slow.
@pytest.mark.parametrize("seed, params", [
    (2, {}), pytest.param(0, {"init": "random", "random_state": 0}, marks=pytest.mark.slow)])
def test_default_fit_reaches_the_floor_and_the_span_from_a_single_start(seed, params):
    # Measured: the floor is ~5e-11 relative (the ridge) and 0.3°; the K-atom fit alone
    # (overparam=0) from the flat start stops at 5e-6 to 1e-5 and 80-90° on these data.
    dictionary, stats = _sparse_tasks(seed)
    model = DictionaryLearner(FEATURES, 6, lam=LAM, ridge=1e-9, **params).fit(stats)
    assert model.components_.shape == (25, 6) and model.coefficients_.shape == (200, 6)
    assert model.loss_ < 1e-9 * stats.yy.sum()
    assert np.degrees(principal_angles(dictionary, model.components_)).max() < 1.0
    history = np.array(model.loss_history_)                 # the fit at K atoms
    assert np.all(np.diff(history) <= 1e-9 * history[0])


@pytest.mark.parametrize("name, value, expected", [
    *[("overparam", v, "an int >= 0") for v in (-1, 1.5, True, "4", None)],
    *[("escapes", v, "a sequence of ints >= 1") for v in (-1, (0,), (1.5,), True, "4", None,
                                                           (1, True))]])
def test_bad_continuation_settings_are_caught_in_fit(name, value, expected):
    import re
    _, _, stats = _tasks(np.random.default_rng(12), 20, 3, starts_per_task=2)
    with pytest.raises(ValueError, match=rf"{name}: expected {expected} .*got "
                                         + re.escape(repr(value))):
        DictionaryLearner(FEATURES, 3, lam=LAM, **{name: value}).fit(stats)


def test_continuation_does_not_apply_to_init_arrays_positive_l1_or_other_d_steps():
    rng = np.random.default_rng(15)
    dictionary, _, stats = _tasks(rng, 60, 3, starts_per_task=2)
    start = dictionary + 0.1 * rng.standard_normal(dictionary.shape)
    # An init array's fit does try the escapes (below); without them it runs at K alone.
    for params in ({"init": start, "escapes": ()}, {"positive": True, "ridge": 1e-9},
                   {"l1": 1e-3}, {"d_step": "exact"}):
        fits = [DictionaryLearner(FEATURES, 3, lam=LAM, max_iter=30, overparam=p,
                                  **params).fit(stats) for p in (0, 4)]
        assert fits[0].components_.tobytes() == fits[1].components_.tobytes()
        assert fits[0].n_iter_ == fits[1].n_iter_


def _default_mixtures(seed, n=30, n_steps=60):
    """Mixed tasks of the demonstrator's dictionary (2–3 positive weights), one start each."""
    from ifc_bench.ifc.primitives import default_dictionary, sample_mixtures
    rng = np.random.default_rng(seed)
    dictionary = default_dictionary(FEATURES)
    positions, mask = first_order_rollout(FEATURES, sample_mixtures(rng, n) @ dictionary.T,
                                          rng.uniform(0, 1, (n, 2)), n_steps, dt=DT)
    return dictionary, demo_stats(None, FEATURES, positions=positions, mask=mask, dt=DT)


def test_escapes_leave_the_minimum_the_continuation_stops_in():
    # Measured on these data (N = 30, T = 60), BLAS on one thread as in every command: the
    # continuation alone stops at 5.4e-9 of ‖Y‖², the span 82° off; with the escapes, at
    # round-off and 0.07°. 8 of 40 such seeds stop above 1e-10 alone, 1 with the escapes.
    from ifc_bench.eval.blas import one_blas_thread
    dictionary, stats = _default_mixtures(8)
    ridge = stats.relative_ridge(1e-12)
    with one_blas_thread():
        alone = DictionaryLearner(FEATURES, 6, ridge=ridge, escapes=()).fit(stats)
        model = DictionaryLearner(FEATURES, 6, ridge=ridge).fit(stats)
    assert model.loss_history_[-1] <= alone.loss_history_[-1]
    assert model.loss_ < 1e-12 * stats.yy.sum()
    assert np.degrees(principal_angles(dictionary, model.components_)).max() < 0.5
    assert model.n_iter_ > alone.n_iter_


@pytest.mark.slow
def test_a_fit_from_an_init_array_escapes_the_minimum_it_starts_in():
    # The full learner's fit ridge 1e-12 (eval.paper.tuning.FIT_RIDGES) continues a fit at
    # 1e-8. Which of these 40 data sets leave that fit stuck depends on the machine's
    # rounding, BLAS on one thread: more than 10° off at K alone on 8 and with the escapes
    # on 2 (seeds 0, 16, 31 among the 8) on one machine, on 4 (seeds 6, 8, 12, 37) and 0 on
    # another. So the test counts, over all 40, rather than naming seeds.
    from ifc_bench.eval.blas import one_blas_thread
    stuck = np.zeros(2, dtype=int)
    left = 0
    for seed in range(40):
        dictionary, stats = _default_mixtures(seed)
        ridge = stats.relative_ridge(1e-12)
        with one_blas_thread():
            start = DictionaryLearner(FEATURES, 6, ridge=stats.relative_ridge(1e-8)).fit(stats)
            alone = DictionaryLearner(FEATURES, 6, ridge=ridge, init=start.components_,
                                      escapes=()).fit(stats)
            model = DictionaryLearner(FEATURES, 6, ridge=ridge, init=start.components_).fit(stats)
        assert model.loss_history_[-1] <= alone.loss_history_[-1], seed
        angles = np.array([np.degrees(principal_angles(dictionary, m.components_)).max()
                           for m in (alone, model)])
        stuck += angles > 10
        left += bool(angles[0] > 10 and angles[1] < 0.5 and model.loss_ < 1e-12 * stats.yy.sum())
    assert left >= 1, "no continued fit here was stuck and then left by the escapes"
    assert stuck[1] < stuck[0], f"stuck more than 10° off: {stuck[0]} alone, {stuck[1]} escaping"
    with one_blas_thread():                 # overparam=0: no room for an escape either
        no_room = DictionaryLearner(FEATURES, 6, ridge=ridge, init=start.components_,
                                    overparam=0).fit(stats)
    assert no_room.components_.tobytes() == alone.components_.tobytes()


def test_an_escape_is_kept_only_if_its_objective_is_lower():
    from ifc_bench.ifc.continuation import escape
    _, _, stats = _tasks(np.random.default_rng(19), 30, 3, starts_per_task=2)
    rng = np.random.default_rng(0)
    ends, calls = iter([5.0, 1.0]), []                  # each escape's objective at K = 3

    def learn(n_atoms, start, tol, last):
        calls.append((n_atoms, last))
        end = next(ends) if n_atoms == 3 else 0.0
        return (rng.standard_normal((25, n_atoms)), rng.standard_normal((30, n_atoms)),
                [end], 10, end)
    start = (np.eye(25)[:, :3], rng.standard_normal((30, 3)), [3.0], 7, 3.0)
    kept = escape(learn, stats, start, 3, (1, 2), 1e-6)
    assert calls == [(4, False), (3, True), (5, False), (4, False), (3, True)]
    assert kept[2] == [1.0] and kept[3] == 7 + 10 * 5      # the second; every fit counted
    ends = iter([5.0])
    assert escape(learn, stats, start, 3, (1,), 1e-6)[0] is start[0]


def test_gradient_atoms_are_orthonormal_and_outside_the_span():
    from ifc_bench.ifc.continuation import gradient_atoms
    rng = np.random.default_rng(18)
    dictionary, coefficients, stats = _tasks(rng, 30, 4, starts_per_task=2)
    wrong = dictionary[:, :3] + 0.3 * rng.standard_normal((25, 3))
    atoms = gradient_atoms(stats, wrong, coefficients[:, :3], 2)
    assert atoms.shape == (25, 2)
    np.testing.assert_allclose(atoms.T @ atoms, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(wrong.T @ atoms, 0.0, atol=1e-10)


def test_extra_atoms_fit_in_what_the_demonstrations_allow():
    from ifc_bench.ifc.continuation import extra_atoms
    _, _, stats = _tasks(np.random.default_rng(16), 8, 3, starts_per_task=4)
    assert extra_atoms(stats, 3, 4, 0.0) == 4
    assert extra_atoms(stats, 6, 4, 0.0) == 2                 # K + p <= N = 8
    assert extra_atoms(stats, 8, 4, 0.0) == 0
    assert extra_atoms(stats, 3, 0, 0.0) == 0
    short = DemoStats(stats.gram, stats.moment, stats.yy, np.array([5] * 7 + [1000]))
    assert extra_atoms(short, 3, 4, 0.0) == 2 and extra_atoms(short, 3, 4, 1e-9) == 4
    model = DictionaryLearner(FEATURES, 8, lam=LAM, ridge=1e-9, max_iter=20).fit(stats)
    assert model.components_.shape == (25, 8)


def test_fits_above_k_see_evenly_spaced_demonstrations():
    from ifc_bench.ifc.continuation import stage_demos
    _, _, stats = _tasks(np.random.default_rng(17), 8, 3, starts_per_task=2)
    assert stage_demos(stats) is stats
    assert np.array_equal(stage_demos(stats, 3).yy, stats.yy[[0, 4, 7]])


def test_projected_step_converges_in_few_iterations():
    rng = np.random.default_rng(5)
    _, _, stats = _tasks(rng, 200, 6, starts_per_task=4)
    fast = DictionaryLearner(FEATURES, 6, lam=LAM, tol=1e-12).fit(stats)
    slow = DictionaryLearner(FEATURES, 6, lam=LAM, d_step="exact", tol=1e-12).fit(stats)
    assert fast.n_iter_ < 20 < slow.n_iter_
    assert fast.loss_ <= slow.loss_ + 1e-10 * stats.yy.sum()


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_nonnegative_coefficients():
    rng = np.random.default_rng(6)
    dictionary = rng.standard_normal((25, 3))
    coefficients = rng.uniform(0, 1, (80, 3))
    betas = np.repeat(coefficients @ dictionary.T, 3, axis=0)
    positions, mask = first_order_rollout(FEATURES, betas, rng.uniform(0, 1, (240, 2)), 100,
                                          dt=DT, lam=LAM)
    stats = demo_stats(None, FEATURES, LAM, positions=positions, mask=mask, dt=DT)
    model = DictionaryLearner(FEATURES, 3, lam=LAM, positive=True, ridge=1e-12,
                              max_iter=50).fit(stats)
    assert np.all(model.coefficients_ >= 0)
    assert np.all(model.transform(stats) >= 0)


def test_random_state_makes_fits_reproducible():
    rng = np.random.default_rng(7)
    _, _, stats = _tasks(rng, 50, 3, starts_per_task=2)
    fits = [DictionaryLearner(FEATURES, 3, lam=LAM, init="random", n_init=2, max_iter=20,
                              random_state=11).fit(stats).components_ for _ in range(2)]
    assert fits[0].tobytes() == fits[1].tobytes()


def test_hyperparameters_are_stored_unchanged():
    model = DictionaryLearner(FEATURES, 4, lam=0.1, tol=1e-3, random_state=3)
    assert (model.n_components, model.lam, model.tol, model.random_state) == (4, 0.1, 1e-3, 3)


@pytest.mark.parametrize("make", [
    lambda: DictionaryLearner(FEATURES, 3, lam=LAM),
    lambda: DictionaryFromCoefficients(FEATURES, lam=LAM),
])
def test_transform_before_fit(make):
    with pytest.raises(NotFittedError, match="not fitted yet"):
        make().transform(DemoStats(np.eye(25)[None], np.zeros((1, 25)), np.zeros(1), np.ones(1)))


@pytest.mark.parametrize("k, match", [(0, r"1 <= K <= min\(F, N\)"), (26, r"got 26"),
                                      (2.5, "expected an int")])
def test_bad_n_components(k, match):
    _, _, stats = _tasks(np.random.default_rng(8), 30, 3)
    with pytest.raises(ValueError, match=match):
        DictionaryLearner(FEATURES, k, lam=LAM).fit(stats)


def test_k_larger_than_the_number_of_demonstrations():
    _, _, stats = _tasks(np.random.default_rng(9), 4, 3, starts_per_task=2)
    with pytest.raises(ValueError, match=r"min\(25, 4\) = 4, got 5"):
        DictionaryLearner(FEATURES, 5, lam=LAM).fit(stats)


def test_fewer_samples_than_unknowns():
    _, _, stats = _tasks(np.random.default_rng(10), 3, 2, n_steps=5)
    with pytest.raises(ValueError, match="usable samples for 25 unknowns"):
        FlatImitator(FEATURES, lam=LAM).fit(stats)
    with pytest.raises(ValueError, match=r"usable samples for 84 unknowns \(F·K \+ N·K\)"):
        DictionaryLearner(FEATURES, 3, lam=LAM).fit(stats)


def test_wrong_coefficient_shape():
    _, coefficients, stats = _tasks(np.random.default_rng(11), 20, 3)
    with pytest.raises(ValueError, match=r"coefficients: expected shape \(20, K\).*got \(19, 3\)"):
        DictionaryFromCoefficients(FEATURES, lam=LAM).fit(stats, coefficients[1:])


@pytest.mark.parametrize("params, match", [
    ({"d_step": "newton"}, "d_step"), ({"init": "pca"}, "init"), ({"ridge": -1.0}, "ridge"),
    ({"max_iter": 0}, "max_iter"), ({"n_init": 0}, "n_init"), ({"lam": 0.0}, "lam"),
])
def test_bad_hyperparameters_are_caught_in_fit(params, match):
    _, _, stats = _tasks(np.random.default_rng(12), 20, 3, starts_per_task=2)
    model = DictionaryLearner(FEATURES, 3, **({"lam": LAM} | params))
    with pytest.raises(ValueError, match=match):
        model.fit(stats if "lam" not in params else [])


def test_l1_makes_coefficients_sparse_and_is_a_penalty_not_a_clip():
    rng = np.random.default_rng(13)
    dictionary, _, stats = _tasks(rng, 60, 4, starts_per_task=3)
    scale = np.trace(stats.gram, axis1=1, axis2=2).mean() / 25
    plain = infer_coefficients(stats, dictionary)
    for positive in (False, True):
        sparse = infer_coefficients(stats, dictionary, positive=positive, l1=0.5 * scale)
        assert (np.abs(sparse) < 1e-12).sum() > (np.abs(plain) < 1e-12).sum()
        if positive:
            assert np.all(sparse >= 0)
    # The lasso's optimality: |2(b − M a)_k| <= l1 where a_k = 0, = l1 sign(a_k) elsewhere.
    l1 = 0.5 * scale
    a = infer_coefficients(stats, dictionary, l1=l1)
    m = np.einsum("fk,nfg,gl->nkl", dictionary, stats.gram, dictionary)
    grad = 2 * (stats.moment @ dictionary - np.einsum("nkl,nl->nk", m, a))
    zero = np.abs(a) < 1e-10
    assert np.all(np.abs(grad[zero]) <= l1 * (1 + 1e-6))
    assert np.allclose(grad[~zero], l1 * np.sign(a[~zero]), rtol=1e-5, atol=1e-8 * l1)


def test_roughness_prior_recovers_smooth_atoms_under_noise():
    # Six smooth costs (bumps, a slope, a valley), sparse positive mixtures, noisy positions.
    c = FEATURES.centers

    def bump(x, y, width):
        return np.exp(-((c[:, 0] - x) ** 2 + (c[:, 1] - y) ** 2) / (2 * width ** 2))

    dictionary = 3 * np.column_stack([-bump(.2, .2, .3), -bump(.8, .8, .3), -bump(.2, .8, .3),
                                      bump(.5, .5, .2), -c[:, 0], (c[:, 0] - c[:, 1]) ** 2])
    rng = np.random.default_rng(21)
    a = rng.uniform(0, 1, (150, 6)) * (rng.uniform(size=(150, 6)) < 0.5)
    positions, mask = first_order_rollout(FEATURES, a @ dictionary.T, rng.uniform(0, 1, (150, 2)),
                                          100, dt=DT, lam=LAM)
    positions = positions + 5e-4 * rng.standard_normal(positions.shape)
    stats = demo_stats(None, FEATURES, LAM, positions=positions, mask=mask, dt=DT)
    stats = stats[np.flatnonzero(stats.n_samples >= 12)]
    plain = DictionaryLearner(FEATURES, 6, lam=LAM, ridge=1e-9).fit(stats)
    smooth = DictionaryLearner(FEATURES, 6, lam=LAM, ridge=1e-9, roughness=1e-3).fit(stats)
    assert plain.roughness_penalty_ == 0 and smooth.roughness_penalty_ > 0
    # The noise spreads the plain span over directions the demonstrations barely excite; the
    # prior fills them with smooth costs (measured: median angle 51° against 7°).
    plain_angles = np.degrees(principal_angles(dictionary, plain.components_))
    smooth_angles = np.degrees(principal_angles(dictionary, smooth.components_))
    assert np.median(smooth_angles) < 0.5 * np.median(plain_angles)
    # loss_ is equation 5 without the penalty; transform infers with it.
    assert np.isclose(smooth.loss_, dictionary_loss(stats, smooth.components_,
                                                    smooth.coefficients_))
    penalized = DemoStats(stats.gram + smooth.roughness_penalty_ * FEATURES.roughness(),
                          stats.moment, stats.yy, stats.n_samples)
    assert np.allclose(smooth.transform(stats[np.arange(5)]),
                       infer_coefficients(penalized[np.arange(5)], smooth.components_, 1e-9))
    with pytest.raises(ValueError, match=r"roughness: expected a finite value >= 0"):
        DictionaryLearner(FEATURES, 6, lam=LAM, roughness=-1).fit(stats)


def test_init_array_starts_from_given_atoms():
    rng = np.random.default_rng(14)
    dictionary, _, stats = _tasks(rng, 100, 3, starts_per_task=3)
    model = DictionaryLearner(FEATURES, 3, lam=LAM, init=dictionary, max_iter=1).fit(stats)
    assert model.loss_history_[0] < 1e-9 * stats.yy.sum()
    with pytest.raises(ValueError, match=r"init: expected 2 atoms"):
        DictionaryLearner(FEATURES, 2, lam=LAM, init=dictionary).fit(stats)


@pytest.mark.parametrize("solver", ["recursive", "moments", "surrogate"])
def test_online_learner_keeps_constant_memory_and_approaches_the_batch_loss(solver):
    from ifc_bench.ifc.online import OnlineDictionaryLearner
    rng = np.random.default_rng(15)
    dictionary, _, stats = _tasks(rng, 200, 6, starts_per_task=4)
    online = OnlineDictionaryLearner(FEATURES, 6, lam=LAM, solver=solver)
    sizes, losses = [], []
    for start in range(0, 200, 50):
        online.partial_fit(stats[np.arange(start, start + 50)])
        sizes.append(online.state_nbytes_)
        losses.append(dictionary_loss(stats, online.components_, online.transform(stats)))
    assert online.n_seen_ == 200 and len(set(sizes)) == 1
    # One pass never revisits a demonstration, so it is approximate: the loss over all the
    # demonstrations falls as they arrive.
    assert all(later < earlier for earlier, later in zip(losses, losses[1:]))
    if solver == "surrogate":
        # Noise-free, to a small fraction of ‖Y‖², and the span comes within a few degrees
        # (the batch learner, test_full_learner_recovers_the_span: 0.01°). Here, where each
        # task is seen from four starts, the others stay far from that: the moments solver
        # is biased (its meaning is tested below), and the recursive one takes one damped
        # step per batch (its strength, noisy single-start demonstrations, is tested below).
        assert losses[-1] < 1e-4 * stats.yy.sum()
        assert np.degrees(principal_angles(dictionary, online.components_)).max() < 10
    assert online.fit(stats[np.arange(50)]).n_seen_ == 50


def test_online_recursive_solver_tracks_the_batch_learner_on_noisy_single_starts():
    from ifc_bench.ifc.online import OnlineDictionaryLearner
    rng = np.random.default_rng(18)
    _, _, stats = _tasks(rng, 240, 6, noise=5e-4)
    stats = stats[np.flatnonzero(stats.n_samples >= 12)[:200]]     # drop masses that stuck
    assert len(stats) == 200
    batch = DictionaryLearner(FEATURES, 6, lam=LAM).fit(stats)
    ratio = {}
    for solver in ("recursive", "surrogate"):
        online = OnlineDictionaryLearner(FEATURES, 6, lam=LAM, solver=solver)
        for start in range(0, 200, 20):
            online.partial_fit(stats[np.arange(start, start + 20)])
        ratio[solver] = dictionary_loss(stats, online.components_,
                                        online.transform(stats)) / batch.loss_
    # One demonstration per task and noise: the surrogate's stale coefficients cost it.
    assert ratio["recursive"] < 1.1
    assert ratio["recursive"] < ratio["surrogate"]


def test_online_moments_solver_is_the_batch_flat_initialization_in_one_pass():
    from ifc_bench.ifc.flat import flat_subspace
    from ifc_bench.ifc.online import OnlineDictionaryLearner
    rng = np.random.default_rng(16)
    _, _, stats = _tasks(rng, 60, 4, starts_per_task=3)
    online = OnlineDictionaryLearner(FEATURES, 4, lam=LAM, solver="moments")
    for start in range(0, 60, 7):                        # uneven batches, the last one short
        online.partial_fit(stats[np.arange(start, min(start + 7, 60))])
    assert online.n_seen_ == 60
    batch = flat_subspace(stats, 4)
    # Same span (the ridge is relative to the Gram diagonal seen so far, so each batch's
    # estimates differ slightly from the batch learner's); atoms of unit norm.
    assert np.degrees(principal_angles(batch, online.components_)).max() < 1
    assert np.allclose(np.linalg.norm(online.components_, axis=0), 1)


def test_online_learner_rejects_what_it_cannot_do():
    from ifc_bench.ifc.online import OnlineDictionaryLearner
    rng = np.random.default_rng(17)
    _, _, stats = _tasks(rng, 20, 3, starts_per_task=2)
    for solver in ("recursive", "moments"):
        with pytest.raises(ValueError, match=rf"solver: '{solver}' learns a subspace"):
            OnlineDictionaryLearner(FEATURES, 3, lam=LAM, solver=solver,
                                    positive=True).partial_fit(stats)
    with pytest.raises(ValueError, match=r"damping: expected a finite value > 0"):
        OnlineDictionaryLearner(FEATURES, 3, lam=LAM, damping=-1).partial_fit(stats)
    with pytest.raises(ValueError, match=r"solver: expected one of \['recursive', 'moments', "
                                         r"'surrogate'\]"):
        OnlineDictionaryLearner(FEATURES, 3, lam=LAM, solver="sgd").partial_fit(stats)
    with pytest.raises(ValueError, match=r"flat_ridge: expected a finite value > 0"):
        OnlineDictionaryLearner(FEATURES, 3, lam=LAM, solver="moments",
                                flat_ridge=0).partial_fit(stats)
    online = OnlineDictionaryLearner(FEATURES, 3, lam=LAM, solver="surrogate").partial_fit(stats)
    online.solver = "moments"
    with pytest.raises(ValueError, match=r"solver: expected the solver of the earlier"):
        online.partial_fit(stats)
    online.solver, online.n_components = "surrogate", 2
    with pytest.raises(ValueError, match=r"n_components: expected the fitted 3"):
        online.partial_fit(stats)
    assert online.fit(stats).components_.shape == (FEATURES.n_features, 2)


def test_incremental_learner_finds_the_unexplained_part_of_a_withheld_atom():
    from ifc_bench.ifc.incremental import IncrementalDictionaryLearner
    rng = np.random.default_rng(16)
    dictionary, _, stats = _tasks(rng, 150, 4, starts_per_task=2)
    known = dictionary[:, :3]
    model = IncrementalDictionaryLearner(FEATURES, known, lam=LAM, random_state=0).fit(stats)
    assert model.components_.shape == (25, 4)
    assert np.array_equal(model.components_[:, :3], known)       # the known atoms stay put
    basis, _ = np.linalg.qr(known)
    truth = dictionary[:, 3] - basis @ (basis.T @ dictionary[:, 3])
    found = model.new_atoms_[:, 0] - basis @ (basis.T @ model.new_atoms_[:, 0])
    assert abs(found @ truth) / np.linalg.norm(found) / np.linalg.norm(truth) > 1 - 1e-8
    with pytest.raises(ValueError, match="known"):
        IncrementalDictionaryLearner(FEATURES, known[:10], lam=LAM).fit(stats)


def test_huber_ignores_gross_outliers_that_least_squares_follows():
    from ifc_bench.ifc.regularizers import huber_fit
    rng = np.random.default_rng(17)
    x = rng.standard_normal((400, 5))
    w = rng.standard_normal(5)
    y = x @ w + 0.01 * rng.standard_normal(400)
    y[:20] += 50.0                                   # 5% gross outliers
    least_squares = np.linalg.lstsq(x, y, rcond=None)[0]
    assert np.linalg.norm(huber_fit(y, x) - w) < 0.01 < np.linalg.norm(least_squares - w)
    with pytest.raises(ValueError, match="y, x"):
        huber_fit(y[:-1], x)


def test_lasso_from_stats_satisfies_its_optimality_conditions():
    from ifc_bench.ifc.regularizers import lasso_from_stats
    rng = np.random.default_rng(18)
    _, _, stats = _tasks(rng, 10, 3, starts_per_task=6)
    l1 = 0.1 * np.trace(stats.gram, axis1=1, axis2=2).mean() / 25
    beta = lasso_from_stats(stats, l1)
    grad = 2 * (stats.moment - np.einsum("nfg,ng->nf", stats.gram, beta))
    zero = np.abs(beta) < 1e-10
    assert zero.any() and (~zero).any()
    assert np.all(np.abs(grad[zero]) <= l1 * (1 + 1e-5))
    assert np.allclose(grad[~zero], l1 * np.sign(beta[~zero]), rtol=1e-4, atol=1e-6 * l1)


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_sparsest_rotation_undoes_an_unknown_mixing():
    from ifc_bench.ifc.rotation import sparsest_rotation
    rng = np.random.default_rng(19)
    dictionary = rng.standard_normal((25, 4))
    coefficients = np.zeros((120, 4))
    for row in coefficients:
        used = rng.choice(4, size=2, replace=False)
        row[used] = rng.uniform(0.5, 1.5, 2)
    mixing = rng.standard_normal((4, 4))                  # what an unconstrained fit returns
    found, codes, zeros = sparsest_rotation(dictionary @ mixing,
                                            coefficients @ np.linalg.inv(mixing).T)
    _, cosine, _ = match_atoms(dictionary, found)
    assert np.all(cosine > 1 - 1e-9)
    assert np.allclose(found @ codes.T, dictionary @ coefficients.T)
    assert np.all(zeros >= 50) and np.all(codes > -1e-9)


def _every_learner():
    """One instance of every learner, with some non-default arguments."""
    from ifc_bench.ifc import BehaviorCloning, IncrementalDictionaryLearner, OnlineDictionaryLearner
    known = np.linalg.qr(np.random.default_rng(20).standard_normal((25, 2)))[0]
    return [FlatImitator(FEATURES, lam=LAM, ridge=1e-3),
            DictionaryFromCoefficients(FEATURES, lam=LAM, solver="gradient"),
            DictionaryLearner(FEATURES, 3, lam=LAM, init=known[:, :1].repeat(3, axis=1),
                              n_init=2, random_state=0),
            OnlineDictionaryLearner(FEATURES, 2, lam=LAM, solver="moments"),
            IncrementalDictionaryLearner(FEATURES, known, n_new=2, lam=LAM),
            BehaviorCloning(FEATURES, ridge=1e-4)]


@pytest.mark.parametrize("model", _every_learner(), ids=lambda m: type(m).__name__)
def test_every_learner_has_the_estimator_params_contract(model):
    import inspect
    params = model.get_params(deep=False)
    names = [n for n in inspect.signature(type(model).__init__).parameters if n != "self"]
    assert list(params) == names
    assert all(params[n] is getattr(model, n) for n in names)
    clone = type(model)(**params)                          # get_params round-trips
    assert clone.get_params(deep=False).keys() == params.keys()
    assert all(clone.get_params(deep=False)[n] is params[n] for n in names)
    assert model.get_params(deep=True).keys() == params.keys()   # RBFFeatures has no params
    assert clone.set_params(ridge=0.5) is clone and clone.ridge == 0.5 != model.ridge
    with pytest.raises(ValueError, match="not a parameter of"):
        clone.set_params(no_such_parameter=1)
    text = repr(model)
    assert text.startswith(f"{type(model).__name__}(features=RBFFeatures(grid=(5, 5)")
    assert "ridge=0.5" in repr(clone) and "0x" not in text and "random_state=None" not in text


def test_repr_shows_only_what_differs_from_the_defaults():
    model = DictionaryLearner(FEATURES, 3, l1=0.5)
    assert repr(model) == (f"DictionaryLearner(features={FEATURES!r}, n_components=3, "
                           f"l1=0.5)")
    known = np.ones((25, 2))
    from ifc_bench.ifc import IncrementalDictionaryLearner
    assert "known=array(shape=(25, 2))" in repr(IncrementalDictionaryLearner(FEATURES, known))
