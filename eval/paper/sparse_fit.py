"""The full learner's sparse model in 4.2: its fit, and the choices that follow from it.

``fitting`` validates the sparse fit beside the full learner's Gaussian settings
(``tuning.sparse_settings``); these are the pieces it calls.
"""

from __future__ import annotations

from ifc_bench.ifc import CoefficientPrior
from ifc_bench.ifc.cone import NoConeError
from ifc_bench.ifc.sparse import identify_sparse, sparse_dictionary_fit

from ..config import Config
from .tuning import SPARSE_SUPPORT, best_params

__all__ = ["SPARSE_FIT_ITER", "GAUSSIAN_SETTING", "sparse_fit", "smoothed", "gaussian_fallback",
           "same_inference"]

SPARSE_FIT_ITER = 100
"""At most this many steps of the sparse fit (``ifc.sparse.sparse_dictionary_fit``). On the
10 validation cells of ``benchmarks/bench_sparse_identification.py`` (seeds 0–4, σ = 0.0005
and 0.002, default sizes) it took 9–64; at the ``--quick`` sizes it crawled for 165–1,000
steps (1.1–6.4 s) into minima the validation rejected (field errors over 1)."""

GAUSSIAN_SETTING = ("roughness", "fit_ridge", "em_iter", "em_roughness")
"""The full learner's setting of its fit, before inference (``tuning.GRIDS``)."""


def sparse_fit(features, stats, dictionary, config: Config, start=None):
    """The sparse fit (``ifc.sparse.identify_sparse``, ``tuning.SPARSE_SUPPORT`` atoms a task
    at most) from the full learner's atoms ``dictionary``, and the prior of its
    coefficients: (D, prior), or None where no cone holds the fit's coefficients (seen once,
    at σ = 0.002, from a fit without EM; ``ifc.cone.cone_atoms``) and there is no ``start``.

    ``start`` (F, K), the atoms of a sparse fit on part of these demonstrations (the one
    validated on the split), is a second start (``ifc.sparse.sparse_dictionary_fit``), and
    the fit with the lower objective is kept. On seed 1's demonstrations (an AVX-512 machine,
    σ = 0.0005) the search from the full learner's atoms on all 200 ended at 1.54e-3 of
    ‖Y‖², 72° off the demonstrator's atoms in the policy metric (1.25e-3 to 1.54e-3, 69–81°,
    over 6 cone seeds), where the split's validated atoms had been within 1.1°; from those,
    9 steps ended at 2.29e-4, within 0.9° (the demonstrator's atoms: 2.30e-4)."""
    s = min(SPARSE_SUPPORT, dictionary.shape[1])
    ridge = stats.relative_ridge(config.coef_ridge)
    fits = []
    try:
        sparse, coefficients, history = identify_sparse(
            stats, features, dictionary, s, ridge=ridge, max_iter=SPARSE_FIT_ITER,
            random_state=config.seed)
        fits.append((history[-1], sparse, coefficients))
    except NoConeError:
        pass
    if start is not None:
        sparse, coefficients, history = sparse_dictionary_fit(
            stats, start, s, ridge=ridge, max_iter=SPARSE_FIT_ITER)
        fits.append((history[-1], sparse, coefficients))
    if not fits:
        return None
    _, sparse, coefficients = min(fits, key=lambda fit: fit[0])     # the first among equals
    return sparse, CoefficientPrior.fit(stats, sparse, coefficients)


def smoothed(features, stats, fit, roughness, config: Config):
    """The sparse fit ``fit`` ((D, prior), ``sparse_fit``) fitted again from its atoms with
    the thin-plate roughness prior of relative weight ``roughness``
    (``tuning.SPARSE_ROUGHNESS``) on every task's β = D a_i: (D, prior), the prior that of
    the new coefficients. ``fit`` itself where ``roughness`` is 0.

    The search for the atoms runs without the prior, whose objectives ``sparse_fit``
    compares; under noise the prior then lowers the variance of the atoms it found."""
    if not roughness:
        return fit
    s = min(SPARSE_SUPPORT, fit[0].shape[1])
    penalized = stats.with_roughness(features, stats.relative_ridge(roughness))
    sparse, coefficients, _ = sparse_dictionary_fit(
        penalized, fit[0], s, ridge=stats.relative_ridge(config.coef_ridge),
        max_iter=SPARSE_FIT_ITER)
    return sparse, CoefficientPrior.fit(stats, sparse, coefficients)


def gaussian_fallback(rows, chosen):
    """The full learner's setting when its sparse fit, chosen on ``rows`` (its validation
    rows), gives no fit on all the demonstrations (``sparse_fit`` returned None): the same
    fit under the same noise model, inferred with its best Gaussian row, and
    ``sparse_failed`` 1 to say so. A guard: a sparse row is chosen only where the split's
    search found atoms, and those start the final fit too."""
    same = [row for row in rows if not row["params"].get("max_support")
            and all(row["params"][name] == chosen[name]
                    for name in (*GAUSSIAN_SETTING, "position_noise"))]
    return {**best_params(same), "sparse_failed": 1}


def same_inference(rows, full):
    """A reference's setting (the 4.1 learner's, the oracle's): its best of ``rows`` that
    infer as the full learner's setting ``full`` does, sparse or with the Gaussian prior."""
    sparse = bool(full.get("max_support"))
    return dict(best_params([row for row in rows
                             if bool(row["params"].get("max_support")) == sparse]))
