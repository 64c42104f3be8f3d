"""4.2's sparse model: sparse inference under the prior, and how the protocol chooses it."""

import dataclasses

import numpy as np
import pytest
from conftest import mixture_stats

from ifc_bench.eval.config import Config
from ifc_bench.eval.paper import fit_models, fitting
from ifc_bench.eval.observation import observed_train, response_of, train_stats
from ifc_bench.eval.paper.sparse_fit import (GAUSSIAN_SETTING, SPARSE_FIT_ITER, smoothed,
                                             sparse_fit)
from ifc_bench.eval.paper.tuning import (PRIOR_SCALES, SPARSE_ROUGHNESS, SPARSE_SUPPORT,
                                         sparse_settings)
from ifc_bench.eval.pipeline import record
from ifc_bench.ifc import (CoefficientPrior, DictionaryLearner, infer_with_prior,
                           policy_metric, principal_angles, state_grid)
from ifc_bench.ifc.sparse import sparse_dictionary_fit, sparse_nonneg_code


def test_sparse_inference_finds_the_mixtures_and_the_prior_holds_back_short_demonstrations():
    _, dictionary, coefficients, clean = mixture_stats(60, 0.0)
    prior = CoefficientPrior.fit(clean, dictionary, coefficients)
    # noise-free, every task mixes at most 3 atoms: found exactly, zeros included
    found = infer_with_prior(clean, dictionary, prior, 0.0, max_support=SPARSE_SUPPORT)
    np.testing.assert_allclose(found, coefficients, atol=1e-6)
    assert ((found > 1e-6) == (coefficients > 0)).all()
    # a few noisy steps barely move: without the prior some weights run far past the
    # demonstrator's (at most 1.5); the prior keeps them near
    _, _, _, noisy = mixture_stats(60, 0.002)        # the same tasks, observed with noise
    prior = CoefficientPrior.fit(noisy, dictionary, coefficients)
    _, _, _, short = mixture_stats(60, 0.002, t=4)
    alone = infer_with_prior(short, dictionary, prior, 0.0, max_support=3)
    held = infer_with_prior(short, dictionary, prior, 1.0, max_support=3)
    assert alone.max() > 5 and held.max() < 3
    assert ((alone > 0).sum(axis=1) <= 3).all() and ((held > 0).sum(axis=1) <= 3).all()
    assert (alone >= 0).all() and (held >= 0).all()
    with pytest.raises(ValueError, match="max_support: expected at most K = 6 atoms per task, "
                                         "got 7"):
        infer_with_prior(clean, dictionary, prior, max_support=7)
    with pytest.raises(ValueError, match="max_support: expected an int >= 1, got 0"):
        infer_with_prior(clean, dictionary, prior, max_support=0)


def test_sparse_settings_always_carry_the_prior():
    settings = sparse_settings({"roughness": 0.0})
    assert [s["prior_scale"] for s in settings] == [s for s in PRIOR_SCALES if s > 0]
    assert all(s["max_support"] == SPARSE_SUPPORT and s["roughness"] == 0.0 for s in settings)


@pytest.fixture(scope="module")
def small():
    config = dataclasses.replace(Config(), n_train=24, n_test=4, n_steps=40, n_new_starts=1,
                                 n_init=1, noise_levels=(0.001,), position_noise=(0.0, 100.0),
                                 sparse=True)
    return config, record(config)


def _oracle_as_sparse_fit(dataset, fail_from=None):
    """A stand-in for ``sparse_fit.sparse_fit`` that returns the demonstrator's atoms (which the
    sparse rows then win with), or None (no cone) from its call ``fail_from`` on."""
    calls, starts = [], []

    def sparse(features, stats, dictionary, config, start=None):
        calls.append(len(stats))
        starts.append(start)
        if fail_from is not None and len(calls) >= fail_from:
            return None
        coefficients = sparse_nonneg_code(stats, dataset.dictionary, SPARSE_SUPPORT)[0]
        return dataset.dictionary, CoefficientPrior.fit(stats, dataset.dictionary,
                                                        coefficients)
    return sparse, calls, starts


def test_a_sparse_fit_that_validates_best_is_fitted_and_the_references_infer_as_it(
        small, monkeypatch):
    config, dataset = small
    sparse, calls, starts = _oracle_as_sparse_fit(dataset)
    monkeypatch.setattr(fitting, "sparse_fit", sparse)
    level, = fit_models(dataset, config)
    # one search per noise model on the validation split, one on the whole training set
    assert calls[-1] == len(dataset) and len(calls) == len(config.position_noise) + 1
    # the split's searches start from nothing else; the final one also from their atoms
    assert all(start is None for start in starts[:-1])
    np.testing.assert_array_equal(starts[-1], dataset.dictionary)
    chosen = level["hyperparameters"]
    assert chosen["full"]["max_support"] == SPARSE_SUPPORT
    # under noise every roughness weight of the sparse fit is validated, under each model
    tried = {(row["params"]["position_noise"], row["params"]["sparse_roughness"])
             for row in level["validation"]["full"] if "max_support" in row["params"]}
    assert tried == {(r, w) for r in config.position_noise for w in SPARSE_ROUGHNESS}
    # the final fit is the stand-in's atoms, refitted with the chosen weight
    stats = train_stats(dataset, 0.001, 0, config.seed, response_of(dataset),
                        observed_train(dataset, 0.001, 0, config.seed),
                        chosen["full"]["position_noise"])
    expected = smoothed(dataset.make_features(), stats, sparse(None, stats, None, config),
                        chosen["full"]["sparse_roughness"], config)[0]
    np.testing.assert_array_equal(level["full"], expected)
    for method in ("from_coefficients", "oracle"):
        assert chosen[method]["max_support"] == SPARSE_SUPPORT
        sparse_rows = [row for row in level["validation"][method]
                       if "max_support" in row["params"]]
        assert chosen[method] == min(sparse_rows, key=lambda row: row["score"])["params"]


def test_noise_free_the_sparse_fit_tries_no_roughness_prior(small, monkeypatch):
    config, dataset = small
    sparse, _, _ = _oracle_as_sparse_fit(dataset)
    monkeypatch.setattr(fitting, "sparse_fit", sparse)
    level, = fit_models(dataset, dataclasses.replace(config, noise_levels=(0.0,)))
    weights = [row["params"]["sparse_roughness"] for row in level["validation"]["full"]
               if "max_support" in row["params"]]
    assert weights and set(weights) == {0.0}
    np.testing.assert_array_equal(level["full"], dataset.dictionary)


def test_when_no_cone_holds_the_final_fit_everyone_infers_with_the_gaussian_prior(
        small, monkeypatch):
    config, dataset = small
    sparse, calls, _ = _oracle_as_sparse_fit(dataset,
                                             fail_from=len(config.position_noise) + 1)
    monkeypatch.setattr(fitting, "sparse_fit", sparse)
    level, = fit_models(dataset, config)
    chosen, table = level["hyperparameters"], level["validation"]
    best = min(table["full"], key=lambda row: row["score"])["params"]
    assert best["max_support"] == SPARSE_SUPPORT         # validation chose the sparse fit
    # the same fit and noise model, with their best Gaussian row, and a note of what failed
    same = [row for row in table["full"] if "max_support" not in row["params"]
            and all(row["params"][name] == best[name]
                    for name in (*GAUSSIAN_SETTING, "position_noise"))]
    assert chosen["full"] == {**min(same, key=lambda row: row["score"])["params"],
                              "sparse_failed": 1}
    for method in ("from_coefficients", "oracle"):
        assert "max_support" not in chosen[method]


def test_the_final_sparse_fit_keeps_the_lower_objective_of_its_two_starts():
    # On seed 1's recorded demonstrations (σ = 0.0005) the search from the full learner's
    # atoms ended 6.7 times above the demonstrator's objective, where the split's validated
    # atoms led to it (sparse_fit's docstring). Here: the demonstrator's atoms as the start.
    features, truth, _, stats = mixture_stats(100, 5e-4, position_noise=100.0)
    config = Config()
    ridge = stats.relative_ridge(config.coef_ridge)

    def objective(atoms):
        a, loss = sparse_nonneg_code(stats, atoms, SPARSE_SUPPORT, ridge)
        return loss + ridge * float(np.vdot(a, a))
    from_start = sparse_dictionary_fit(stats, truth, SPARSE_SUPPORT, ridge=ridge,
                                       max_iter=SPARSE_FIT_ITER)[0]
    gaussian = DictionaryLearner(features, 6, ridge=ridge, n_init=1).fit(stats).components_
    draws = np.random.default_rng(0).standard_normal((features.n_features, 6))
    unrelated = np.linalg.qr(draws)[0]
    for atoms in (gaussian, unrelated):
        alone = sparse_fit(features, stats, atoms, config)
        both = sparse_fit(features, stats, atoms, config, start=truth)
        if alone is not None and objective(alone[0]) < objective(from_start):
            np.testing.assert_array_equal(both[0], alone[0])
        else:       # the start's fit, its prior that of its own coefficients
            np.testing.assert_array_equal(both[0], from_start)
            coefficients = sparse_nonneg_code(stats, from_start, SPARSE_SUPPORT, ridge)[0]
            expected = CoefficientPrior.fit(stats, from_start, coefficients)
            np.testing.assert_allclose(both[1].mean, expected.mean, rtol=1e-10, atol=1e-12)
    # measured: from the Gaussian fit's atoms the search ends at 2.2 times the start's
    # objective; from unrelated atoms no cone holds the coefficients
    assert objective(sparse_fit(features, stats, gaussian, config)[0]) > objective(from_start)


def test_the_roughness_prior_brings_the_sparse_atoms_nearer_the_demonstrators_under_noise():
    # σ = 0.002, 100 demonstrations, the sparse fit from the demonstrator's own atoms: the
    # largest principal angle in the policy metric, measured on 6 data sets, went from
    # 14–38° without the prior to 11–29° with weight 1e-5 (3.2–9.0° nearer on each)
    config = Config()
    for seed in range(6):
        features, truth, _, stats = mixture_stats(100, 0.002, seed=seed, position_noise=100.0)
        ridge = stats.relative_ridge(config.coef_ridge)
        atoms, coefficients, _ = sparse_dictionary_fit(stats, truth, SPARSE_SUPPORT,
                                                       ridge=ridge, max_iter=SPARSE_FIT_ITER)
        fit = (atoms, CoefficientPrior.fit(stats, atoms, coefficients))
        assert smoothed(features, stats, fit, 0.0, config) is fit
        rough, prior = smoothed(features, stats, fit, 1e-5, config)
        metric = policy_metric(features, state_grid(features, 41))
        off = [np.degrees(principal_angles(truth, d, metric)).max() for d in (atoms, rough)]
        assert off[1] < off[0] - 1.0, (seed, off)
        # the prior is that of the refitted coefficients, which a fresh code reproduces
        refitted = sparse_nonneg_code(stats.with_roughness(features, stats.relative_ridge(1e-5)),
                                      rough, SPARSE_SUPPORT, ridge)[0]
        np.testing.assert_allclose(prior.mean, refitted.mean(axis=0), rtol=1e-8, atol=1e-12)


@pytest.mark.slow  # record, fit and evaluate at the --quick sizes
def test_fit_and_evaluate_with_sparse_and_the_models_say_so(tmp_path, capsys):
    import json

    from ifc_bench.eval import cli
    demos, models, out = tmp_path / "demos.npz", tmp_path / "models.npz", tmp_path / "results"
    common = ["--quick", "--noise", "0.002", "--position-noise", "0,100"]
    assert cli.main(["record", "--quick", "--noise", "0.002", "--out", str(demos)]) == 0
    assert cli.main(["fit", *common, "--sparse", "--dataset", str(demos),
                     "--out", str(models)]) == 0
    evaluate = ["evaluate", *common, "--dataset", str(demos), "--models", str(models),
                "--out", str(out)]
    capsys.readouterr()
    assert cli.main(evaluate) == 2              # the models were fitted with the sparse model
    err = capsys.readouterr().err
    assert "sparse True (this run: False)" in err and err.count("\n") == 1
    assert not out.exists()
    assert cli.main([*evaluate, "--sparse"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["config"]["sparse"] is True
    table = results["levels"][0]["experiment_4_2"]["validation"]
    for method in ("from_coefficients", "oracle"):   # the sparse rows, under each model
        assert sum("max_support" in row["params"] for row in table[method]) == 2 * len(
            sparse_settings())
