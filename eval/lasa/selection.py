"""Every method's hyperparameters for one held-out shape, chosen on the other shapes alone.

The simulated benchmark's rule (``paper.tuning``), on shapes: a quarter of the training
shapes is held out (``validation_split`` over their first starts); each held-out shape is a
task seen once, each of its demonstrations in turn, and every setting of a method's grid
(``tuning.GRIDS``) is scored by its relative velocity error on the shape's other
demonstrations (``scores``); the lowest mean wins. The full learner's K comes first, by the
project's held-out model selection (``beyond.model_selection``): fits from the largest K
down, each started from the last one's leading directions, coefficients inferred from the
first half of each validation demonstration and its second half predicted; the one-SE rule.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ifc_bench.ifc import BehaviorCloning, CoefficientPrior, DictionaryLearner
from ifc_bench.ifc.em import em_dictionary

from ..beyond.model_selection import one_standard_error
from ..paper.methods import cost_betas
from ..paper.tuning import GRIDS, best_params, candidates, refinements
from .scores import cloning_losses, cost_losses, seen_once_errors

__all__ = ["KS", "Options", "Validation", "fit_full", "refined", "k_ladder", "tune_full"]

KS = (2, 3, 4, 6, 8, 12, 16)
"""The numbers of primitives the model selection tries."""


@dataclasses.dataclass(frozen=True)
class Options:
    """What the LASA protocol runs with; kept in results.json."""

    seed: int = 0
    ks: tuple = KS
    tol: float = 1e-4
    """The alternating fit's stop (the simulated benchmark's is 1e-6; see the README)."""
    coef_ridge: float = 1e-8
    """The A-step's relative ridge (``Config.coef_ridge``)."""
    validation_fraction: float = 0.25
    lam: float = 1.0


def _learner(data, k, options, **kwargs):
    return DictionaryLearner(data.features, k, lam=data.lam, tol=options.tol,
                             random_state=options.seed, **kwargs)


def k_ladder(data, fit, held, options):
    """Model selection of K on shapes ``fit``, scored on the halves of shapes ``held``.

    Returns (rows of k, train and held-out loss, the chosen K, the fitted learner at K).
    """
    stats = data.concatenate(fit)
    first, second = data.concatenate(held, "first"), data.concatenate(held, "second")
    ridge = stats.relative_ridge(options.coef_ridge)
    rows, models, previous = [], {}, None
    for k in sorted(options.ks, reverse=True):
        if previous is None:
            model = _learner(data, k, options, ridge=ridge).fit(stats)
        else:
            used = previous.components_ * np.linalg.norm(previous.coefficients_, axis=0)
            start = np.linalg.svd(used, full_matrices=False)[0][:, :k]
            model = _learner(data, k, options, ridge=ridge, init=start).fit(stats)
        betas = model.transform(first) @ model.components_.T
        quad = np.einsum("nf,nfg,ng->n", betas, second.gram, betas)
        losses = (second.yy - 2 * np.einsum("nf,nf->n", betas, second.moment) + quad) / second.yy
        rows.append({"k": int(k), "train_relative_loss": model.loss_ / float(stats.yy.sum()),
                     "heldout_mean": float(losses.mean()),
                     "heldout_se": float(losses.std(ddof=1) / np.sqrt(len(losses)))})
        models[k] = previous = model
    rows.reverse()
    k = one_standard_error(rows)
    return rows, k, models[k]


def fit_full(data, shapes, k, roughness, options, init):
    """The full learner on ``shapes`` at K with a roughness prior, from atoms ``init`` (F, K)
    (a fit at K on part of these shapes): (statistics, the fitted learner)."""
    stats = data.concatenate(shapes)
    return stats, _learner(data, k, options, ridge=stats.relative_ridge(options.coef_ridge),
                           roughness=roughness, init=init).fit(stats)


def refined(data, stats, model, em_iter, em_roughness=1):
    """The learner's (D, prior), refined by ``em_iter`` EM iterations if any (``ifc.em``),
    with the fit's roughness prior or without it (``paper.tuning.refinements``)."""
    if not em_iter:
        return model.components_, CoefficientPrior.fit(stats, model.components_,
                                                       model.coefficients_)
    penalized = (stats.with_roughness(data.features, model.roughness_penalty_)
                 if em_roughness else None)
    dictionary, prior, _ = em_dictionary(stats, model.components_, model.coefficients_,
                                         penalized=penalized, n_iter=em_iter)
    return dictionary, prior


class Validation:
    """The validation shapes of one held-out shape, and every setting's score on them."""

    def __init__(self, data, held, options):
        self.data, self.held, self.options = data, list(held), options
        self.table = {}
        """method → list of {"params", "score"}, in the order tried."""

    def _errors(self, betas_of):
        return float(np.mean([
            seen_once_errors(cost_losses(betas_of(self.data.stats[v]), self.data.stats[v]),
                             self.data.stats[v].yy).mean() for v in self.held]))

    def try_cost(self, method, model=None, fixed=None):
        """Score every setting of a cost method's grid (``fixed`` values held)."""
        rows = self.table.setdefault(method, [])
        for params in candidates(method, fixed):
            grid_params = {n: v for n, v in params.items() if n == "prior_scale"} \
                if method == "full" else params
            score = self._errors(lambda stats: cost_betas(
                method, stats, self.data.features, grid_params, model, self.options.coef_ridge))
            rows.append({"params": params, "score": score})

    def try_cloning(self):
        """Score behavior cloning's ridges."""
        rows = self.table.setdefault("behavior_cloning", [])
        for params in candidates("behavior_cloning"):
            errors = []
            for v in self.held:
                trajs = self.data.trajectories[v]
                cloner = BehaviorCloning(self.data.features, ridge=params["ridge"]).fit(trajs)
                errors.append(seen_once_errors(cloning_losses(cloner, trajs),
                                               self.data.stats[v].yy).mean())
            rows.append({"params": params, "score": float(np.mean(errors))})

    def best(self, method):
        """The setting with the lowest score (``paper.tuning.best_params``)."""
        return dict(best_params(self.table[method]))


def tune_full(validation: Validation, fit, k, model_at_k):
    """Try the full learner's roughness × EM × prior grid at K (``tuning.GRIDS``) on the
    validation shapes, each dictionary fitted on the shapes ``fit``; its fits end at
    ``options.coef_ridge`` (the other ``fit_ridge`` values are not tried)."""
    data, options = validation.data, validation.options
    if options.coef_ridge not in GRIDS["full"]["fit_ridge"]:
        raise ValueError(f"options.coef_ridge: expected one of {GRIDS['full']['fit_ridge']} "
                         f"(the full learner's fit_ridge grid), got {options.coef_ridge!r}")
    stats = data.concatenate(fit)
    for roughness in GRIDS["full"]["roughness"]:
        model = model_at_k if roughness == 0 else fit_full(
            data, fit, k, roughness, options, model_at_k.components_)[1]
        for em in refinements(roughness):
            if em["fit_ridge"] != options.coef_ridge:
                continue                # the fit is not continued at another ridge here
            validation.try_cost("full", refined(data, stats, model, em["em_iter"],
                                                em["em_roughness"]),
                                fixed={"roughness": roughness, **em})
