"""The paper's figures 1–3 and the error distributions, from a results directory."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ifc_bench.ifc import match_atoms

from ..body import cost_symbol
from ..models import model_key
from ..paper import METHODS, error_key
from ..plotting import METHOD_LABELS, plt, save_figure
from .joint_paths import JOINT_FIGURE, figure_joint_paths
from .results_dir import ResultsDir

__all__ = ["FIGURES", "BODY_FIGURES", "figure_names", "make_figures"]

FIGURES = {
    "fig1_dictionaries.png": "Figure 1: primitive tasks as cost maps",
    "fig2_reproductions.png": "Figure 2: demonstrations and their reproduction (4.1)",
    "fig3_imitators.png": "Figure 3: one task, three imitators",
    "fig4_errors.png": "Error distributions of experiment 4.2",
}
"""File name → title, in report order: the figures of every body."""
BODY_FIGURES = {JOINT_FIGURE: "The arm's joint-space paths (4.2, one task)"}
"""And those of a body whose joint space is not its task space (the arm's), after them."""

_CMAP = "RdBu_r"   # dark red: high cost; blue: low cost


def _matched(true, learned):
    """Learned atoms reordered and rescaled (sign included) onto the true ones."""
    order, cosine, scale = match_atoms(true, learned)
    return learned[:, order] * scale, cosine


def _show_map(ax, values, vmax):
    return ax.imshow(values, origin="lower", extent=(0, 1, 0, 1), cmap=_CMAP,
                     vmin=-vmax, vmax=vmax, interpolation="bilinear")


def _draw_trajectory(ax, q, color, label=None):
    ax.plot(q[:, 0], q[:, 1], "-", color=color, lw=1.6, label=label)
    ax.plot(q[1::10, 0], q[1::10, 1], "o", color=color, ms=2.5)
    ax.plot(q[0, 0], q[0, 1], "*", color=color, ms=12, mec="black", mew=0.6)


def _axes_style(ax):
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xticks([0, 0.5, 1])
    ax.set_yticks([0, 0.5, 1])


def figure_dictionaries(res: ResultsDir, path):
    """Figure 1: true, 4.1 and 4.2 dictionaries as cost maps, learned atoms matched."""
    true = res.dataset.dictionary
    rows = [("demonstrator", true, None)]
    for key, name in (("from_coefficients", "learned, 4.1"), ("full", "learned, 4.2")):
        matched, cosine = _matched(true, res.models[model_key(0, key)])
        rows.append((name, matched, cosine))
    k = true.shape[1]
    fig, axes = plt.subplots(3, k, figsize=(2.3 * k + 1.2, 7.4), constrained_layout=True)
    names = res.dataset.meta.get("primitives") or []   # as recorded: PRIMITIVES or atom j
    for r, (label, dictionary, cosine) in enumerate(rows):
        maps = [res.cost_map(dictionary[:, j]) for j in range(k)]
        vmax = max(np.abs(m).max() for m in maps) or 1.0
        for j in range(k):
            ax = axes[r, j]
            im = _show_map(ax, maps[j], vmax)
            _axes_style(ax)
            title = names[j] if r == 0 and j < len(names) else f"atom {j + 1}"
            if cosine is not None:
                title += f"\ncos = {cosine[j]:.3f}"
            ax.set_title(title, fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{label}\ny (m)")
            if r == 2:
                ax.set_xlabel("x (m)")
        fig.colorbar(im, ax=axes[r, :].tolist(), shrink=0.9,
                     label=f"cost {cost_symbol(res.dataset.body)}")
    over = "Q" if res.dataset.body == "slider" else "the hand's task box"
    fig.suptitle(f"Primitive tasks as cost maps over {over} = [0, 1]²; learned atoms matched "
                 "in order, sign and scale", fontsize=11)
    save_figure(fig, path)


def figure_reproductions(res: ResultsDir, path):
    """Figure 2: demonstrations of mixed tasks and the 4.1 learner's reproductions."""
    coefficients = res.example("4.1", "coefficients")
    n = len(coefficients)
    d_hat = res.models[model_key(0, "from_coefficients")]
    fig, axes = plt.subplots(2, n, figsize=(3.0 * n + 1.0, 6.4), constrained_layout=True)
    axes = np.atleast_2d(axes).reshape(2, n)
    for j in range(n):
        for r, (beta, traj, color, label) in enumerate((
                (res.dataset.dictionary @ coefficients[j],
                 res.trajectory("4.1", "demonstrator")[j], "black", "demonstrator"),
                (d_hat @ coefficients[j], res.trajectory("4.1", "imitator")[j], "tab:orange",
                 "imitator (4.1)"))):
            values = res.cost_map(beta)
            im = _show_map(axes[r, j], values, np.abs(values).max() or 1.0)
            _draw_trajectory(axes[r, j], traj, color)
            _axes_style(axes[r, j])
            axes[r, j].set_title(f"task {j + 1}: {label}", fontsize=9)
            axes[r, j].set_xlabel("x (m)")
            if j == 0:
                axes[r, j].set_ylabel("y (m)")
        fig.colorbar(im, ax=axes[:, j].tolist(), shrink=0.6, label="cost")
    fig.suptitle("Demonstrations (top, true cost) and their reproduction by the 4.1 learner "
                 "(bottom, inferred cost); ★ start", fontsize=11)
    save_figure(fig, path)


def figure_imitators(res: ResultsDir, path, task=0):
    """Figure 3: one task, its demonstration and three imitators, same and new starts."""
    columns = [("demonstrator", res.example("beta")[task], "black")] + [
        (METHOD_LABELS[m], res.example(m, "beta")[task], color)
        for m, color in (("flat", "tab:green"), ("from_coefficients", "tab:orange"),
                         ("full", "tab:purple"))]
    keys = ["demonstrator", "flat", "from_coefficients", "full"]
    fig, axes = plt.subplots(2, 4, figsize=(13.5, 6.8), constrained_layout=True)
    for c, ((label, beta, color), key) in enumerate(zip(columns, keys)):
        values = res.cost_map(beta)
        vmax = np.abs(values).max() or 1.0
        for r in range(2):
            ax = axes[r, c]
            im = _show_map(ax, values, vmax)
            _axes_style(ax)
            if r == 0:
                _draw_trajectory(ax, res.trajectory(key, "same_start")[task], color)
                ax.set_title(f"{label}\n(demonstrator's start)", fontsize=9)
            else:
                for q in res.trajectory("demonstrator", "new_start")[task]:
                    if key != "demonstrator":
                        ax.plot(q[:, 0], q[:, 1], ":", color="black", lw=1.0)
                for q in res.trajectory(key, "new_start")[task]:
                    _draw_trajectory(ax, q, color)
                ax.set_title(f"{label}\n(new starts; dotted: demonstrator)", fontsize=9)
            ax.set_xlabel("x (m)")
            if c == 0:
                ax.set_ylabel("y (m)")
        fig.colorbar(im, ax=axes[:, c].tolist(), shrink=0.6, label="cost (own model)")
    fig.suptitle("One demonstrated task and its imitations; each map is the cost the agent "
                 "believes in; ★ start", fontsize=11)
    save_figure(fig, path)


_FLOOR = 1e-6
"""Errors below this are drawn at it on Figure 4's log axes (exact imitations score 0); each
panel says how many."""
_METRICS = {"rel_l2": ("rel L2, the paper's error", "‖q − q̂‖ / ‖q‖"),
            "disp_l2": ("disp L2, relative to the distance travelled", "‖q − q̂‖ / ‖q − q₀‖")}
_STARTS = {"same_start": ("tab:blue", "from the demonstrator's start"),
           "new_start": ("tab:red", "from new starts")}


def figure_errors(res: ResultsDir, path):
    """Experiment 4.2's error distributions: methods × same/new start × noise level."""
    from matplotlib.patches import Patch  # here: as plotting imports matplotlib lazily

    levels = res.results["levels"]
    fig, axes = plt.subplots(2, len(levels), figsize=(6 * len(levels), 8.2), squeeze=False,
                             sharey="row", constrained_layout=True)
    for r, (metric, (name, formula)) in enumerate(_METRICS.items()):
        for c, level in enumerate(levels):
            ax = axes[r, c]
            data, positions, colors, clipped, total = [], [], [], 0, 0
            for m, method in enumerate(METHODS):
                for s, (start, (color, _)) in enumerate(_STARTS.items()):
                    values = res.samples[error_key(c, "4.2", method, start, metric=metric)]
                    values = values[np.isfinite(values)]
                    clipped += int(np.sum(values < _FLOOR))
                    total += values.size
                    data.append(np.maximum(values, _FLOOR))
                    positions.append(3 * m + s)
                    colors.append(color)
            box = ax.boxplot(data, positions=positions, patch_artist=True, showfliers=True,
                             widths=0.8, flierprops={"markersize": 2})
            for patch, color in zip(box["boxes"], colors):
                patch.set_facecolor(color)
                patch.set_alpha(0.5)
            ax.set_yscale("log")
            ax.axhline(_FLOOR, color="0.4", lw=0.8, ls="--")
            ax.set_xticks([3 * m + 0.5 for m in range(len(METHODS))],
                          [METHOD_LABELS[m] for m in METHODS], rotation=30, ha="right",
                          fontsize=8)
            ax.set_title(f"{name}; observation noise σ = {level['noise']:g}\n{clipped} of "
                         f"{total} errors below {_FLOOR:g}, drawn at it (dashed)", fontsize=9)
            if c == 0:
                ax.set_ylabel(formula)
            ax.grid(axis="y", alpha=0.3)
    handles = [Patch(facecolor=color, alpha=0.5, label=label)
               for color, label in _STARTS.values()]
    fig.legend(handles=handles, loc="outside upper right", ncol=2, fontsize=9)
    fig.suptitle("Experiment 4.2: imitation error per trajectory (log scale, y shared along "
                 "each row)", fontsize=11)
    save_figure(fig, path)


def figure_names(res: ResultsDir):
    """The file names of the figures ``make_figures`` draws for ``res``, in report order."""
    body = [] if res.dataset.body == "slider" else [JOINT_FIGURE]  # joint space = task space
    return [*FIGURES, *body]


def make_figures(results_dir, out_dir=None, names=None):
    """Write every figure of FIGURES into ``out_dir`` (default: the results directory), and
    the body's (``figure_names``); with ``names``, those of them only.

    ``results_dir``: a folder, or its ``ResultsDir``. Returns the list of paths written.
    """
    res = results_dir if isinstance(results_dir, ResultsDir) else ResultsDir(results_dir)
    out = Path(out_dir) if out_dir is not None else res.path
    out.mkdir(parents=True, exist_ok=True)
    makers = dict(zip(FIGURES, (figure_dictionaries, figure_reproductions, figure_imitators,
                                figure_errors)), **{JOINT_FIGURE: figure_joint_paths})
    paths = []
    for name in figure_names(res):
        if names is None or name in names:
            makers[name](res, out / name)
            paths.append(out / name)
    return paths
