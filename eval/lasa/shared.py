"""The shared primitives of all 30 shapes, for the pictures: the dictionary and who uses what.

The same choice as for a held-out shape (``loso.choose``: K by model selection, every
hyperparameter by the validation rule), on every shape. This fit describes the set; it
takes no part in the leave-one-shape-out scores.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import infer_with_prior

from .loso import choose

__all__ = ["shared_dictionary"]


def shared_dictionary(data, options):
    """The section of results.json, and the dictionary D (F, K).

    ``usage``: per shape, each primitive's share of Σ_k |ā_k|·‖d_k‖, ā the mean coefficients
    of its 7 demonstrations (inferred with the chosen prior).
    """
    choice, (dictionary, prior) = choose(data, list(range(len(data))), options)
    scale = choice["hyperparameters"]["full"]["prior_scale"]
    norms = np.linalg.norm(dictionary, axis=0)
    usage = {}
    for name, stats in zip(data.names, data.stats):
        a = infer_with_prior(stats, dictionary, prior, scale,
                             ridge=stats.relative_ridge(options.coef_ridge))
        weight = np.abs(a.mean(axis=0)) * norms
        usage[name] = (weight / weight.sum()).tolist()
    return {**choice, "usage": usage}, dictionary
