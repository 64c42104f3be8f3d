"""The LASA figures: primitives as cost maps, shapes and reproductions, usage, fits, distributions."""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import CostFunction

from ..plotting import METHOD_LABELS, plt, save_figure
from .loso import METHODS, METRICS

__all__ = ["FIGURES", "make_figures"]

FIGURES = {
    "fig_lasa_primitives.png": "The shared primitives learned on every shape, as cost maps",
    "fig_lasa_shapes.png": "Each shape held out: its 7 demonstrations (grey) and the "
                           "reproductions of the other 6 when demonstration 1 is seen",
    "fig_lasa_usage.png": "Which primitives each shape uses (share of |ā_k|·‖d_k‖)",
    "fig_lasa_representability.png": "Fit of one field per shape on its own demonstrations",
    "fig_lasa_distribution.png": "Leave one shape out: per-shape scores, every method",
}
COLORS = {"full": "tab:red", "flat": "tab:blue", "flat_roughness": "tab:cyan",
          "behavior_cloning": "tab:green", "stand_still": "tab:gray"}
LABELS = {**METHOD_LABELS, "full": "full learner", "stand_still": "stand still"}


def _box(ax):
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _primitives(dictionary, features, path):
    k = dictionary.shape[1]
    cols = min(k, 6)
    rows = -(-k // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(max(2.4 * cols, 6.5), 2.5 * rows),
                             squeeze=False, constrained_layout=True)
    for i, ax in enumerate(axes.flat):
        _box(ax)
        if i >= k:
            ax.axis("off")
            continue
        values = CostFunction(features, dictionary[:, i]).grid_values(64)
        vmax = np.abs(values).max()
        ax.imshow(values, origin="lower", extent=(0, 1, 0, 1), cmap="RdBu_r", vmin=-vmax,
                  vmax=vmax)
        ax.set_title(f"primitive {i + 1}", fontsize=9)
    fig.suptitle(FIGURES[path.name], fontsize=10)
    save_figure(fig, path)


def _shapes(names, trajectories, arrays, path):
    cols = 6
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(2.3 * cols, 2.4 * rows), squeeze=False,
                             constrained_layout=True)
    for ax in axes.flat[len(names):]:
        ax.axis("off")
    for ax, name, trajs in zip(axes.flat, names, trajectories):
        _box(ax)
        for t in trajs:
            ax.plot(*t.positions.T, color="0.7", lw=0.8)
        for method in ("full", "flat", "behavior_cloning"):
            for q in arrays[name][f"{method}/seen0"]:
                ax.plot(*q.T, color=COLORS[method], lw=0.7)
        ax.plot(*trajs[0].positions.T, color="black", lw=1.2)
        ax.set_title(name, fontsize=8)
    handles = [plt.Line2D([], [], color=COLORS[m], label=LABELS[m])
               for m in ("full", "flat", "behavior_cloning")]
    handles.append(plt.Line2D([], [], color="black", label="the demonstration seen"))
    fig.legend(handles=handles, loc="lower right", fontsize=8)
    fig.suptitle(FIGURES[path.name], fontsize=10)
    save_figure(fig, path)


def _usage(usage, path):
    names = list(usage)
    table = np.array([usage[n] for n in names])
    fig, ax = plt.subplots(figsize=(1.0 + 0.5 * table.shape[1], 0.28 * len(names) + 1.2),
                           constrained_layout=True)
    image = ax.imshow(table, cmap="Greys", vmin=0, vmax=1, aspect="auto")
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.set_xticks(range(table.shape[1]), [str(i + 1) for i in range(table.shape[1])])
    ax.set_xlabel("primitive")
    fig.colorbar(image, ax=ax, label="share")
    ax.set_title("Primitive use per shape", fontsize=9)
    save_figure(fig, path)


def _representability(section, path):
    grids = section["grids"]
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    keys = sorted(grids, key=int)
    for offset, (kind, color) in enumerate((("gradient", "tab:red"), ("policy", "tab:green"))):
        values = [[row[kind] for row in grids[g]["shapes"].values()] for g in keys]
        ax.boxplot(values, positions=np.arange(len(keys)) * 3 + offset, widths=0.8,
                   patch_artist=True, boxprops={"facecolor": color, "alpha": 0.5})
        ax.plot([], [], color=color, lw=6, alpha=0.5,
                label={"gradient": "gradient of an RBF cost (eq. 1)",
                       "policy": "linear policy on the same RBFs (no gradient)"}[kind])
    ax.set_xticks(np.arange(len(keys)) * 3 + 0.5, [f"{g}×{g}" for g in keys])
    ax.set_xlabel("RBF grid")
    ax.set_ylabel("relative velocity error, own demonstrations")
    ax.axhline(1, color="black", ls=":", lw=0.8)
    ax.legend(fontsize=8)
    ax.set_title(FIGURES[path.name], fontsize=10)
    save_figure(fig, path)


def _distribution(summary, path):
    fig, axes = plt.subplots(1, len(METRICS), figsize=(3.3 * len(METRICS), 4),
                             constrained_layout=True)
    for ax, metric in zip(axes, METRICS):
        values = [summary[metric]["per_shape"][m] for m in METHODS]
        ax.boxplot(values, widths=0.6)
        for i, v in enumerate(values):
            ax.plot(np.full(len(v), i + 1), v, ".", color=COLORS[METHODS[i]], ms=3)
        ax.set_xticks(range(1, len(METHODS) + 1), [LABELS[m] for m in METHODS], rotation=60,
                      fontsize=7)
        ax.set_title(metric.replace("_", " "), fontsize=9)
    fig.suptitle(FIGURES[path.name], fontsize=10)
    save_figure(fig, path)


def make_figures(out, *, data, results, arrays, dictionary):
    """Draw every figure into folder ``out``; returns their file names."""
    _primitives(dictionary, data.features, out / "fig_lasa_primitives.png")
    _shapes(data.names, data.trajectories, arrays, out / "fig_lasa_shapes.png")
    _usage(results["shared_dictionary"]["usage"], out / "fig_lasa_usage.png")
    _representability(results["representability"], out / "fig_lasa_representability.png")
    _distribution(results["leave_one_shape_out"]["summary"], out / "fig_lasa_distribution.png")
    return list(FIGURES)
