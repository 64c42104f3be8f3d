"""Incremental discovery: each primitive in turn is withheld and learned beside the others.

A new atom is determined only up to what the known atoms already span: with free
coefficients, d and d + D_known r explain the demonstrations equally well. So the recovered
part is compared first: the cosine between the components of the learned and the true atom
orthogonal to span(known). With non-negative coefficients the raw cosine is reported too.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc.incremental import IncrementalDictionaryLearner

from .. import streams
from ..observation import response_of, train_stats
from ..plotting import panel_row, save_figure, style_cosine_panel

__all__ = ["FIGURE", "TITLE", "run_incremental", "run", "plot_incremental", "summary"]

FIGURE, TITLE = "fig9_incremental.png", "Incremental discovery of a withheld primitive"


def _the_others(n_atoms):
    """The other atoms, counted in words: "the other five" beside one of the six PRIMITIVES."""
    n = n_atoms - 1
    return "the other " + (("one", "two", "three", "four", "five")[n - 1] if 1 <= n <= 5
                           else str(n))


def _cosine(a, b):
    return float(abs(a @ b) / max(np.linalg.norm(a) * np.linalg.norm(b), 1e-300))


def run_incremental(dataset, config, noise_levels=(0.0, 0.0005), n_init=3):
    """Cosines of each withheld primitive, learned with free and non-negative coefficients."""
    features, true = dataset.make_features(), dataset.dictionary
    k = true.shape[1]
    names = list(dataset.meta.get("primitives") or [f"atom {j + 1}" for j in range(k)])
    out = {"primitives": names, "levels": []}
    for index, noise in enumerate(noise_levels):
        stats = train_stats(dataset, noise, streams.INCREMENTAL_LEVELS + index, config.seed,
                            response_of(dataset))
        ridge = stats.relative_ridge(config.coef_ridge)
        rows = []
        for j in range(true.shape[1]):
            known = np.delete(true, j, axis=1)
            basis, _ = np.linalg.qr(known)
            unexplained = true[:, j] - basis @ (basis.T @ true[:, j])
            row = {"withheld": names[j],
                   "n_demos_using_it": int((dataset.coefficients[:, j] > 0).sum())}
            for label, positive in (("free", False), ("non_negative", True)):
                new = IncrementalDictionaryLearner(
                    features, known, lam=dataset.lam, ridge=ridge, positive=positive,
                    n_init=n_init, random_state=config.seed).fit(stats).new_atoms_[:, 0]
                row[f"{label}_unexplained_cosine"] = _cosine(
                    new - basis @ (basis.T @ new), unexplained)
                row[f"{label}_cosine"] = _cosine(new, true[:, j])
            rows.append(row)
        out["levels"].append({"noise": noise, "rows": rows})
    return out


def plot_incremental(section, path):
    """Per withheld primitive: cosine of the unexplained part, free and non-negative."""
    levels = section["levels"]
    fig, axes = panel_row(len(levels), 6.5, 4.4)
    for ax, level in zip(axes, levels):
        rows = level["rows"]
        x = np.arange(len(rows))
        bars = (("free_unexplained_cosine", "free a: part outside span(known)"),
                ("non_negative_unexplained_cosine", "a ≥ 0: part outside span(known)"),
                ("non_negative_cosine", "a ≥ 0: whole atom"))
        for j, (key, label) in enumerate(bars):
            ax.bar(x + (j - 1) * 0.27, [r[key] for r in rows], 0.27, label=label)
        ax.set_xticks(x, [r["withheld"].replace("_", "\n") for r in rows], fontsize=8)
        style_cosine_panel(ax, "|cosine| to the withheld primitive", level["noise"])
    fig.suptitle("Incremental discovery: one primitive withheld, learned beside "
                 + _the_others(len(levels[0]["rows"]) if levels else 6))
    save_figure(fig, path)


def run(rep, quick=False, progress=None):
    """The section of results.json for the reproduction ``rep`` (``beyond.source``)."""
    return run_incremental(rep.dataset, rep.config, n_init=1 if quick else 3)


def summary(section):
    """The report's sentence: the cosines of the withheld primitives, free and non-negative."""
    parts = []
    for level in section["levels"]:
        rows = level["rows"]
        parts.append(f"σ = {level['noise']:g}: the part outside the known span at cosine "
                     f"{min(r['free_unexplained_cosine'] for r in rows):.2f}–"
                     f"{max(r['free_unexplained_cosine'] for r in rows):.2f} (free "
                     f"coefficients), whole atoms at "
                     f"{min(r['non_negative_cosine'] for r in rows):.2f}–"
                     f"{max(r['non_negative_cosine'] for r in rows):.2f} (non-negative)")
    n_atoms = len(section["levels"][0]["rows"]) if section["levels"] else 6
    return (f"Each primitive withheld in turn and learned beside {_the_others(n_atoms)}: "
            + "; ".join(parts) + ".")
