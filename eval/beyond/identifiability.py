"""Does constraining the coefficients make the learned atoms the demonstrator's? (section 5)

Five full learners on the same demonstrations: unconstrained; non-negative; non-negative
sparse (an L1 penalty); the sparsest rotation of the unconstrained solution
(``ifc.rotation``, an L1 criterion solved exactly by linear programs) refined by the
non-negative learner; and unconstrained with the roughness prior, its weight chosen by
held-out loss (``model_selection.select_roughness``). The penalized ones start inside the
unconstrained solution's span (its atoms flipped so that most coefficients are positive) and
from random atoms; the lowest objective is kept. Atoms are compared after order- and
scale-invariant matching (cosine per atom) and by the principal angles between the spans.

Two diagnostics say why a learner falls short. The span ceiling is, per true atom, the
cosine to its projection on the learned span: what the best change of basis could reach.
And the non-negative sparse learner is also started from the demonstrator's own atoms: if it
stays near them at a lower objective than it reaches blind, the constraints do single out
the demonstrator's atoms and the blind runs fail at the search, not at identifiability.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import DictionaryLearner, match_atoms, principal_angles
from ifc_bench.ifc.rotation import sparsest_rotation

from .. import streams
from ..observation import response_of, train_stats
from ..plotting import panel_row, save_figure, style_cosine_panel
from .model_selection import select_roughness

__all__ = ["FIGURE", "TITLE", "VARIANTS", "run_identifiability", "run", "plot_identifiability",
           "summary", "span_ceiling"]

FIGURE, TITLE = "fig6_identifiability.png", "Identifiability under constraints"

VARIANTS = {"unconstrained": {}, "non_negative": {"positive": True},
            "non_negative_sparse": {"positive": True, "l1": 1e-3},
            "sparsest_rotation": {"positive": True}, "unconstrained_smooth": {}}
"""Learner keyword arguments; ``l1`` is relative to the Gram matrices' mean diagonal. The
roughness weight of ``unconstrained_smooth`` is chosen per noise level."""


def span_ceiling(true, learned):
    """Per true atom, |cosine| to its orthogonal projection on span(learned): (K,)."""
    basis = np.linalg.qr(np.asarray(learned, dtype=float))[0]
    true = np.asarray(true, dtype=float)
    projected = basis @ (basis.T @ true)
    return np.linalg.norm(projected, axis=0) / np.linalg.norm(true, axis=0)

TARGET_COSINE = 0.95


def _fit(stats, features, k, ridge, scale, kwargs, init, n_init, seed):
    kwargs = dict(kwargs)
    if "l1" in kwargs:
        kwargs["l1"] *= scale
    return DictionaryLearner(features, k, ridge=ridge, init=init, n_init=n_init,
                             random_state=seed, **kwargs).fit(stats)


def run_identifiability(dataset, config, noise_levels=(0.0, 0.0005), n_init=3):
    """Cosines and principal angles of each variant at each noise level (a JSON-able dict)."""
    features = dataset.make_features()
    k = dataset.dictionary.shape[1]
    out = {"target_cosine": TARGET_COSINE, "l1_relative": VARIANTS["non_negative_sparse"]["l1"],
           "levels": []}
    for index, noise in enumerate(noise_levels):
        stats = train_stats(dataset, noise, streams.IDENTIFIABILITY_LEVELS + index, config.seed,
                            response_of(dataset))
        ridge = stats.relative_ridge(config.coef_ridge)
        scale = stats.relative_ridge(1.0)
        roughness, roughness_rows = select_roughness(dataset, config, noise)
        level = {"noise": noise, "variants": {}, "roughness": roughness,
                 "roughness_selection": roughness_rows}
        free = None
        for name, kwargs in VARIANTS.items():
            if free is None:
                model = _fit(stats, features, k, ridge, scale, kwargs, "flat", n_init, config.seed)
                free = model
            elif name == "sparsest_rotation":
                rotated, _, _ = sparsest_rotation(free.components_, free.coefficients_, stats,
                                                  random_state=config.seed)
                model = _fit(stats, features, k, ridge, scale, kwargs, rotated, 1, config.seed)
            elif name == "unconstrained_smooth":
                model = _fit(stats, features, k, ridge, scale, {"roughness": roughness}, "flat",
                             n_init, config.seed)
            else:
                signs = np.where(free.coefficients_.sum(axis=0) < 0, -1.0, 1.0)
                inside = _fit(stats, features, k, ridge, scale, kwargs,
                              free.components_ * signs, 1, config.seed)
                outside = _fit(stats, features, k, ridge, scale, kwargs, "random", n_init,
                               config.seed)
                model = min((inside, outside), key=lambda m: m.loss_history_[-1])
            level["variants"][name] = _scores(dataset.dictionary, model, stats)
        # Started from the demonstrator's atoms: is their basin the lower one?
        blind = level["variants"]["non_negative_sparse"]
        kwargs = VARIANTS["non_negative_sparse"]
        from_truth = _fit(stats, features, k, ridge, scale, kwargs, dataset.dictionary, 1,
                          config.seed)
        level["from_truth"] = {**_scores(dataset.dictionary, from_truth, stats),
                               "blind_objective": blind["objective"],
                               "truth_basin_lower": bool(from_truth.loss_history_[-1]
                                                         < blind["objective"])}
        out["levels"].append(level)
    return out


def _scores(true, model, stats):
    _, cosine, _ = match_atoms(true, model.components_)
    ceiling = span_ceiling(true, model.components_)
    return {"cosine": cosine.tolist(), "min_cosine": float(cosine.min()),
            "all_atoms_recovered": bool(cosine.min() >= TARGET_COSINE),
            "span_ceiling": ceiling.tolist(), "span_ceiling_min": float(ceiling.min()),
            "principal_angles_deg": np.degrees(principal_angles(true, model.components_)).tolist(),
            "relative_loss": model.loss_ / float(stats.yy.sum()),
            "objective": float(model.loss_history_[-1]), "n_iter": model.n_iter_}


def plot_identifiability(section, path):
    """Per-atom cosine similarity of each variant, one panel per noise level; the
    non-negative sparse learner started from the truth is hatched (a diagnostic)."""
    levels = section["levels"]
    fig, axes = panel_row(len(levels), 6.0)
    for ax, level in zip(axes, levels):
        bars = [(name.replace("_", " "), v, None) for name, v in level["variants"].items()]
        if "from_truth" in level:
            bars.append(("non negative sparse, from the truth", level["from_truth"], "//"))
        k = len(bars[0][1]["cosine"])
        width = 0.8 / len(bars)
        for j, (label, v, hatch) in enumerate(bars):
            if label == "unconstrained smooth":
                label += f" (roughness {level['roughness']:g})"
            ax.bar(np.arange(k) + (j - (len(bars) - 1) / 2) * width, v["cosine"], width,
                   label=label, hatch=hatch, edgecolor="white" if hatch else None)
        ax.axhline(section["target_cosine"], color="black", ls="--", lw=1, label="target 0.95")
        ax.set_xticks(range(k), [f"atom {i + 1}" for i in range(k)])
        style_cosine_panel(ax, "|cosine| to the matched true atom", level["noise"])
    fig.suptitle("Identifiability: learned atoms against the demonstrator's after matching")
    save_figure(fig, path)


def run(rep, quick=False, progress=None):
    """The section of results.json for the reproduction ``rep`` (``beyond.source``)."""
    return run_identifiability(rep.dataset, rep.config, n_init=1 if quick else 3)


def summary(section):
    """The report's sentence: the worst matched atom of each variant, and from the truth."""
    parts = []
    for level in section["levels"]:
        parts.append(f"σ = {level['noise']:g}: " + ", ".join(
            f"{name.replace('_', ' ')} min cosine {v['min_cosine']:.2f}"
            for name, v in level["variants"].items()))
    truth = "; ".join(
        f"σ = {level['noise']:g}: {level['from_truth']['min_cosine']:.2f}, objective "
        f"{'below' if level['from_truth']['truth_basin_lower'] else 'not below'} the blind "
        f"run's" for level in section["levels"] if "from_truth" in level)
    return ("Worst matched atom (target ≥ 0.95 for every atom): " + "; ".join(parts)
            + ". The non-negative sparse learner started from the demonstrator's atoms: "
            + truth + ".")
