"""Does constraining the coefficients make the learned atoms the demonstrator's? (section 5)

Four full learners on the same demonstrations: unconstrained; non-negative; non-negative
sparse (an L1 penalty); and the sparsest rotation of the unconstrained solution
(``ifc.rotation``, an L1 criterion solved exactly by linear programs) refined by the
non-negative learner. The penalized ones start inside the unconstrained solution's span (its
atoms flipped so that most coefficients are positive) and from random atoms; the lowest
objective is kept. Atoms are compared after order- and scale-invariant matching (cosine per
atom) and by the principal angles between the spans.
"""

from __future__ import annotations

import numpy as np

from ifc import DictionaryLearner, match_atoms, principal_angles
from ifc.rotation import sparsest_rotation

from .experiments import _relative_ridge, _train_stats, response_of

__all__ = ["VARIANTS", "run_identifiability", "plot_identifiability"]

VARIANTS = {"unconstrained": {}, "non_negative": {"positive": True},
            "non_negative_sparse": {"positive": True, "l1": 1e-3},
            "sparsest_rotation": {"positive": True}}
"""Learner keyword arguments; ``l1`` is relative to the Gram matrices' mean diagonal."""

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
        stats = _train_stats(dataset, noise, 10 + index, config.seed, response_of(dataset))
        ridge = _relative_ridge(stats, config.coef_ridge)
        scale = _relative_ridge(stats, 1.0)
        level = {"noise": noise, "variants": {}}
        free = None
        for name, kwargs in VARIANTS.items():
            if free is None:
                model = _fit(stats, features, k, ridge, scale, kwargs, "flat", n_init, config.seed)
                free = model
            elif name == "sparsest_rotation":
                rotated, _, _ = sparsest_rotation(free.components_, free.coefficients_, stats,
                                                  random_state=config.seed)
                model = _fit(stats, features, k, ridge, scale, kwargs, rotated, 1, config.seed)
            else:
                signs = np.where(free.coefficients_.sum(axis=0) < 0, -1.0, 1.0)
                inside = _fit(stats, features, k, ridge, scale, kwargs,
                              free.components_ * signs, 1, config.seed)
                outside = _fit(stats, features, k, ridge, scale, kwargs, "random", n_init,
                               config.seed)
                model = min((inside, outside), key=lambda m: m.loss_history_[-1])
            _, cosine, _ = match_atoms(dataset.dictionary, model.components_)
            level["variants"][name] = {
                "cosine": cosine.tolist(), "min_cosine": float(cosine.min()),
                "all_atoms_recovered": bool(cosine.min() >= TARGET_COSINE),
                "principal_angles_deg": np.degrees(
                    principal_angles(dataset.dictionary, model.components_)).tolist(),
                "relative_loss": model.loss_ / float(stats.yy.sum()), "n_iter": model.n_iter_}
        out["levels"].append(level)
    return out


def plot_identifiability(section, path):
    """Per-atom cosine similarity of each variant, one panel per noise level."""
    import matplotlib.pyplot as plt

    from .figures import panel_row, style_cosine_panel
    levels = section["levels"]
    fig, axes = panel_row(len(levels), 6.0)
    for ax, level in zip(axes, levels):
        names = list(level["variants"])
        k = len(level["variants"][names[0]]["cosine"])
        width = 0.8 / len(names)
        for j, name in enumerate(names):
            ax.bar(np.arange(k) + (j - (len(names) - 1) / 2) * width,
                   level["variants"][name]["cosine"], width, label=name.replace("_", " "))
        ax.axhline(section["target_cosine"], color="black", ls="--", lw=1, label="target 0.95")
        ax.set_xticks(range(k), [f"atom {i + 1}" for i in range(k)])
        style_cosine_panel(ax, "|cosine| to the matched true atom", level["noise"])
    fig.suptitle("Identifiability: learned atoms against the demonstrator's after matching")
    fig.savefig(path, dpi=110)
    plt.close(fig)
