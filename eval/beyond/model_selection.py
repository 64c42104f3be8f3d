"""How many primitives do the demonstrations hold? Held-out reconstruction loss against K.

A quarter of the demonstrations is held out. The full learner is fitted on the rest for each
K, from the largest K down: each fit is the better of a fresh one and one started from the
K + 1 fit's K leading directions (usage-weighted), since fresh fits can stop in a local
minimum exactly at the true K. Each held-out demonstration's coefficients are inferred from
its first half and its second half is predicted (loss / ‖Y‖² of that half). K is chosen by
the one-standard-error rule: the smallest K whose mean held-out loss is within one standard
error of the best.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import DictionaryLearner, demo_stats, dictionary_loss

from .. import streams
from ..observation import observe, response_of
from ..plotting import panel_row, save_figure

__all__ = ["FIGURE", "TITLE", "run_model_selection", "run", "plot_model_selection", "summary",
           "select_roughness", "one_standard_error"]

FIGURE, TITLE = "fig7_model_selection.png", "Model selection: held-out loss against K"


def _half_stats(dataset, positions, rows, first):
    """Statistics of the first or second half of the trajectories ``rows``."""
    t = dataset.mask.shape[1]
    late = np.arange(t) >= t // 2
    mask = dataset.mask[rows] | (late if first else ~late)
    return demo_stats(None, dataset.make_features(), dataset.lam, positions=positions[rows],
                      mask=mask, dt=dataset.dt, response=response_of(dataset))


def _split(dataset, config, noise):
    """The noisy training statistics and the held-out demonstrations' two halves."""
    rng = streams.generator(config.seed, streams.MODEL_SELECTION)
    positions = observe(dataset.positions, noise, rng)
    order = rng.permutation(len(dataset))
    held, train = order[: len(order) // 4], order[len(order) // 4:]
    stats = demo_stats(None, dataset.make_features(), dataset.lam, positions=positions[train],
                       mask=dataset.mask[train], dt=dataset.dt, response=response_of(dataset))
    first = _half_stats(dataset, positions, held, True)
    second = _half_stats(dataset, positions, held, False)
    usable = (first.n_samples > 0) & (second.n_samples > 0) & (second.yy > 0)
    return stats, first[np.flatnonzero(usable)], second[np.flatnonzero(usable)], usable


def _heldout(model, first, second):
    """Each held-out demonstration's second-half loss / ‖Y‖², coefficients from its first."""
    a = model.transform(first)
    return np.array([dictionary_loss(second[[i]], model.components_, a[[i]])
                     for i in range(len(second))]) / second.yy


ROUGHNESS_GRID = (0.0, 1e-5, 1e-4, 1e-3, 1e-2)
"""Relative roughness weights ``select_roughness`` tries."""


def select_roughness(dataset, config, noise, grid=ROUGHNESS_GRID, n_init=1):
    """The roughness prior (``DictionaryLearner(roughness=)``) with the lowest mean held-out
    loss at K = ``config.n_components``, on the same split as the model selection; the true
    dictionary is not looked at. Returns (the chosen weight, rows of weight and loss)."""
    stats, first, second, _ = _split(dataset, config, noise)
    ridge = stats.relative_ridge(config.coef_ridge)
    rows = []
    for weight in grid:
        model = DictionaryLearner(dataset.make_features(), config.n_components, ridge=ridge,
                                  roughness=weight, n_init=n_init,
                                  random_state=config.seed).fit(stats)
        losses = _heldout(model, first, second)
        rows.append({"roughness": float(weight), "heldout_mean": float(losses.mean()),
                     "heldout_se": float(losses.std(ddof=1) / np.sqrt(len(losses)))})
    return min(rows, key=lambda r: r["heldout_mean"])["roughness"], rows


def _select(dataset, config, ks, noise, n_init):
    """One noise level: the rows (K, losses) and the selected K."""
    stats, first, second, usable = _split(dataset, config, noise)
    ridge = stats.relative_ridge(config.coef_ridge)
    rows, previous = [], None
    for k in sorted((k for k in ks if k <= min(stats.n_features, len(stats))), reverse=True):
        fits = [DictionaryLearner(dataset.make_features(), k, ridge=ridge, n_init=n_init,
                                  random_state=config.seed).fit(stats)]
        if previous is not None:
            used = previous.components_ * np.linalg.norm(previous.coefficients_, axis=0)
            start = np.linalg.svd(used, full_matrices=False)[0][:, :k]
            fits.append(DictionaryLearner(dataset.make_features(), k, ridge=ridge, init=start,
                                          random_state=config.seed).fit(stats))
        model = previous = min(fits, key=lambda m: m.loss_)
        losses = _heldout(model, first, second)
        rows.append({"k": int(k), "train_relative_loss": model.loss_ / float(stats.yy.sum()),
                     "heldout_mean": float(losses.mean()),
                     "heldout_se": float(losses.std(ddof=1) / np.sqrt(len(losses)))})
    rows.reverse()
    chosen = one_standard_error(rows)
    true_k = int(dataset.dictionary.shape[1])
    return {"noise": noise, "rows": rows, "n_heldout": int(usable.sum()),
            "n_heldout_unusable": int((~usable).sum()), "selected_k": int(chosen),
            "found_true_k": chosen == true_k}


def one_standard_error(rows):
    """The one-standard-error rule: the smallest ``k`` of ``rows`` (dicts with ``k``,
    ``heldout_mean``, ``heldout_se``) whose mean is within one SE of the lowest mean."""
    best = min(rows, key=lambda r: r["heldout_mean"])
    return min(r["k"] for r in rows
               if r["heldout_mean"] <= best["heldout_mean"] + best["heldout_se"])


def run_model_selection(dataset, config, ks=range(2, 13), noise_levels=(0.0, 0.0005),
                        n_init=2):
    """Held-out loss for each K at each noise level (a JSON-able dict), and the K selected."""
    return {"true_k": int(dataset.dictionary.shape[1]),
            "levels": [_select(dataset, config, ks, noise, n_init) for noise in noise_levels]}


def plot_model_selection(section, path):
    """Held-out and training loss against K, the true and the selected K marked, per level."""
    levels = section["levels"]
    fig, axes = panel_row(len(levels))
    for ax, level in zip(axes, levels):
        rows = level["rows"]
        k = [r["k"] for r in rows]
        ax.errorbar(k, [r["heldout_mean"] for r in rows], yerr=[r["heldout_se"] for r in rows],
                    marker="o", capsize=3, label="held-out (second halves)")
        ax.plot(k, [r["train_relative_loss"] for r in rows], "s--", label="training")
        ax.axvline(section["true_k"], color="black", ls=":", label=f"true K = {section['true_k']}")
        ax.axvline(level["selected_k"], color="tab:red", ls="--",
                   label=f"selected K = {level['selected_k']} (one-SE rule)")
        ax.set_yscale("log")
        ax.set_xlabel("K, primitives in the learned dictionary")
        ax.set_ylabel("loss / ‖Y‖²")
        ax.set_title(f"observation noise σ = {level['noise']:g}")
        ax.legend(fontsize=8)
    fig.suptitle("Model selection: held-out loss against K")
    save_figure(fig, path)


def run(rep, quick=False, progress=None):
    """The section of results.json for the reproduction ``rep`` (``beyond.source``)."""
    return run_model_selection(rep.dataset, rep.config,
                               ks=range(2, 9) if quick else range(2, 13),
                               n_init=1 if quick else 2)


def summary(section):
    """The report's sentence: the K selected at each noise level."""
    return ("The one-SE rule on held-out loss selects " + ", ".join(
        f"K = {level['selected_k']} at σ = {level['noise']:g}" for level in section["levels"])
        + f" (true K = {section['true_k']}).")
