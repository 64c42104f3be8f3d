"""Measurement: does the blind sparse search find the demonstrator's atoms under noise? As JSON.

    python -m benchmarks.bench_sparse_identification --out bench_sparse.json \\
        --cells 0:1:2,1:1:2 [--max-support 3]

Each cell is a seed, a noise level index and a noise model index of ``Config``'s defaults,
and is played on 4.2's validation split, as ``eval/paper/tuning.py`` plays it: the learners
fit on the split's training part, and each held-out demonstration is a task seen once,
scored by its mean policy-field error against the demonstrator's task. Nothing here touches
a test task. Per cell, in the same run:

- ``gaussian``: the full learner as ``reproduce`` fits it without the roughness prior (16
  starts, then 200 EM iterations, ``ifc.em``), the anchor;
- ``blind``: ``ifc.sparse.identify_sparse`` from that fit: the smallest cone around its
  coefficients, a non-negative L1 fit, then the fit with at most ``--max-support`` atoms a
  task;
- ``from_truth``: ``ifc.sparse.sparse_dictionary_fit`` from the demonstrator's own atoms,
  the basin the blind search is after (a diagnostic: it uses the truth);
- ``oracle``: the demonstrator's atoms with the prior of its own coefficients.

Each dictionary is scored with three inferences of the held-out tasks: the empirical-Bayes
Gaussian prior (``ifc.infer_with_prior``, the best of ``tuning.PRIOR_SCALES``, as 4.2 now
infers), non-negative (scale 0, ``positive=True``) and sparse non-negative
(``ifc.sparse.sparse_nonneg_code``); every error is also given over the oracle's with the
same inference. ``min_cosine`` is the worst matched atom (``ifc.match_atoms``).
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time

from ifc_bench.eval import pipeline
from ifc_bench.eval.blas import one_blas_thread
from ifc_bench.eval.config import Config
from ifc_bench.eval.observation import observed_train, response_of, train_stats
from ifc_bench.eval.paper.fitting import FINAL_STARTS
from ifc_bench.eval.paper.tuning import EM_ITER, PRIOR_SCALES, Validation, validation_split
from ifc_bench.ifc import CoefficientPrior, DictionaryLearner, infer_with_prior, match_atoms, mix
from ifc_bench.ifc.em import em_dictionary
from ifc_bench.ifc.sparse import identify_sparse, sparse_dictionary_fit, sparse_nonneg_code

INFERENCES = ("gaussian", "non_negative", "sparse")


def _scores(val, held, dictionary, prior, ridge, max_support):
    """Mean policy-field error of the held-out tasks under each inference."""
    gaussian = min(val.score_betas(mix(dictionary, infer_with_prior(
        held, dictionary, prior, scale, ridge=ridge))) for scale in PRIOR_SCALES)
    nonneg = val.score_betas(mix(dictionary, infer_with_prior(held, dictionary, prior, 0.0,
                                                              ridge=ridge, positive=True)))
    sparse = val.score_betas(mix(dictionary, sparse_nonneg_code(held, dictionary, max_support,
                                                                ridge)[0]))
    return dict(zip(INFERENCES, (gaussian, nonneg, sparse)))


def _cell(seed, level, model):
    """Seed ``seed``'s validation split at noise level ``level`` under noise model ``model``:
    (config, train, features, positions, stats, split)."""
    config = Config(seed=seed)
    train = pipeline.record(config)
    split = validation_split(train.positions[:, 0], config.validation_fraction, seed,
                             min_fit=max(config.n_components, train.dictionary.shape[1]))
    noise, r = config.noise_levels[level], config.position_noise[model]
    positions = observed_train(train, noise, level, seed)
    stats = train_stats(train, noise, level, seed, response_of(train), positions, r)
    return config, train, train.make_features(), positions, stats, split


def _gaussian(config, train, features, part):
    """The full learner as ``reproduce`` fits it without the roughness prior: (D, prior)."""
    model = DictionaryLearner(features, config.n_components, lam=train.lam,
                              ridge=part.relative_ridge(config.coef_ridge),
                              n_init=FINAL_STARTS * config.n_init,
                              random_state=config.seed).fit(part)
    dictionary, prior, _ = em_dictionary(part, model.components_, model.coefficients_,
                                         n_iter=EM_ITER)
    return dictionary, prior


def split_data(seed, level=1, model=2):
    """What ``identify_sparse`` starts from on a cell: (the split's training DemoStats, the
    features, the Gaussian fit's D, the relative A-step ridge)."""
    config, train, features, _, stats, (fit, _) = _cell(seed, level, model)
    part = stats[fit]
    return part, features, _gaussian(config, train, features, part)[0], part.relative_ridge(
        config.coef_ridge)


def run_cell(seed, level, model, max_support):
    config, train, features, positions, stats, split = _cell(seed, level, model)
    noise, r = config.noise_levels[level], config.position_noise[model]
    fit, held_out = split
    val = Validation(features, train.lam, {r: stats[held_out]}, positions[held_out],
                     train.commands[held_out], train.mask[held_out], train.dt,
                     mix(train.dictionary, train.coefficients[held_out]), config.coef_ridge)
    part, held = stats[fit], stats[held_out]
    ridge_fit = part.relative_ridge(config.coef_ridge)
    ridge_held = held.relative_ridge(config.coef_ridge)
    true = train.dictionary
    cell = {"seed": seed, "noise": noise, "position_noise": r, "max_support": max_support}

    def record(name, dictionary, prior, seconds, objective=None):
        entry = {"seconds": seconds, "min_cosine": float(match_atoms(true, dictionary)[1].min()),
                 "error": _scores(val, held, dictionary, prior, ridge_held, max_support)}
        if objective is not None:
            entry["objective"] = objective
        cell[name] = entry

    record("oracle", true, CoefficientPrior.fit(part, true, train.coefficients[fit]), 0.0)
    t = time.perf_counter()
    gaussian, gaussian_prior = _gaussian(config, train, features, part)
    record("gaussian", gaussian, gaussian_prior, time.perf_counter() - t)
    t = time.perf_counter()
    blind, blind_a, history = identify_sparse(part, features, gaussian, max_support,
                                              ridge=ridge_fit, random_state=seed)
    record("blind", blind, CoefficientPrior.fit(part, blind, blind_a), time.perf_counter() - t,
           history[-1])
    cell["blind"]["n_iter"] = len(history) - 1
    t = time.perf_counter()
    truth, truth_a, history = sparse_dictionary_fit(part, true, max_support, ridge=ridge_fit)
    record("from_truth", truth, CoefficientPrior.fit(part, truth, truth_a),
           time.perf_counter() - t, history[-1])
    for name in ("gaussian", "blind", "from_truth"):
        cell[name]["over_oracle"] = {inference: cell[name]["error"][inference]
                                     / cell["oracle"]["error"][inference]
                                     for inference in INFERENCES}
    return cell


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_sparse.json")
    parser.add_argument("--cells", default="0:1:2,1:1:2,2:1:2,0:2:2",
                        help="seed:level:model, comma-separated")
    parser.add_argument("--max-support", type=int, default=3)
    args = parser.parse_args(argv)
    cells = [tuple(int(x) for x in cell.split(":")) for cell in args.cells.split(",")]
    out = {"python": sys.version.split()[0], "machine": platform.machine(), "cells": []}
    with one_blas_thread():
        for seed, level, model in cells:
            cell = run_cell(seed, level, model, args.max_support)
            out["cells"].append(cell)
            print(f"seed {seed} σ = {cell['noise']:g} r = {cell['position_noise']:g}: "
                  + "; ".join(f"{name} cos {cell[name]['min_cosine']:.2f} "
                              + " ".join(f"{inf} {cell[name]['error'][inf]:.4f}"
                                         for inf in INFERENCES)
                              for name in ("oracle", "gaussian", "blind", "from_truth")),
                  flush=True)
    with open(args.out, "w") as handle:
        json.dump(out, handle, indent=1)


if __name__ == "__main__":
    main()
