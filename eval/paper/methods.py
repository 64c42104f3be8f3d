"""4.2's imitators as functions of their hyperparameters: what each infers from demonstrations.

One definition serves the validation split (``tuning``) and the test tasks (``experiments``),
so a method is scored the same way where its hyperparameters are chosen and where it is
reported. Ridges and roughness weights are relative to the demonstrations' Gram matrices'
mean diagonal (``DemoStats.relative_ridge``); ``prior_scale`` is the weight s of the
empirical-Bayes prior on the coefficients (``ifc.prior``). A dictionary method's setting
with ``max_support`` s > 0 infers a non-negative mixture of at most s atoms under that prior
(``ifc.infer_with_prior``; all K of them if K ≤ s), the full learner's of its sparse fit
(``tuning.SPARSE_SUPPORT``).
"""

from __future__ import annotations

from ifc_bench.ifc import BehaviorCloning, Trajectory, flat_betas, infer_with_prior, mix

__all__ = ["COST_METHODS", "DICTIONARY_METHODS", "cost_betas", "fit_cloner"]

DICTIONARY_METHODS = ("from_coefficients", "full", "oracle")
"""Methods that infer coefficients on a dictionary, with a prior fitted on the training set."""
COST_METHODS = ("flat", "flat_roughness", *DICTIONARY_METHODS)
"""Methods that infer a cost β (F,) per demonstration; behavior cloning infers a policy."""


def cost_betas(method, stats, features, params, model=None, coef_ridge=0.0):
    """Each demonstration's β under ``method`` with hyperparameters ``params``: (M, F).

    ``model`` is (D (F, K), ``ifc.prior.CoefficientPrior``) for the dictionary methods;
    ``coef_ridge`` their relative A-step ridge (eq. 6).
    """
    if method == "flat":
        return flat_betas(stats, stats.relative_ridge(params["ridge"]))
    if method == "flat_roughness":
        smooth = stats.with_roughness(features, stats.relative_ridge(params["roughness"]))
        return flat_betas(smooth, stats.relative_ridge(params["ridge"]))
    if method in DICTIONARY_METHODS:
        dictionary, prior = model
        return mix(dictionary, infer_with_prior(stats, dictionary, prior, params["prior_scale"],
                                                ridge=stats.relative_ridge(coef_ridge),
                                                max_support=_support(params, dictionary)))
    raise ValueError(f"method: expected one of {COST_METHODS}, got {method!r}")


def _support(params, dictionary):
    """A setting's bound on the atoms a task mixes, at most the dictionary's K; None if
    Gaussian."""
    return min(params["max_support"], dictionary.shape[1]) if params.get("max_support") else None


def fit_cloner(features, positions, commands, mask, dt, params) -> BehaviorCloning:
    """Behavior cloning fitted per demonstration: positions (M, T + 1, S), commands (M, T, S)."""
    return BehaviorCloning(features, ridge=params["ridge"]).fit(
        [Trajectory(positions[i], commands[i], mask[i], dt) for i in range(len(positions))])
