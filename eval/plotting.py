"""The house style of every figure: a headless backend, method labels, panel rows, cosine panels."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")   # headless: no display is needed, and none is the normal case
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plt", "METHOD_LABELS", "panel_row", "panel_grid", "style_cosine_panel", "save_figure"]

METHOD_LABELS = {"flat": "flat imitator", "flat_roughness": "flat + roughness",
                 "from_coefficients": "from coefficients (4.1)", "full": "full learner (4.2)",
                 "oracle": "demonstrator's dictionary", "behavior_cloning": "behavior cloning"}
"""Method → its label in the figures and videos."""


def panel_row(n, width=6.2, height=4.2):
    """A figure with one row of ``n`` panels: (fig, list of n axes)."""
    fig, rows = panel_grid(1, n, width, height)
    return fig, rows[0]


def panel_grid(n_rows, n, width=6.2, height=4.2):
    """A figure of ``n_rows`` rows of ``n`` panels: (fig, list of rows, each a list of axes)."""
    fig, axes = plt.subplots(n_rows, n, figsize=(width * n, height * n_rows), squeeze=False,
                             constrained_layout=True)
    return fig, [list(row) for row in axes]


def style_cosine_panel(ax, ylabel, noise):
    """Axes of a |cosine| bar panel: [0, 1] with room for the legend above the bars."""
    ax.set_ylim(0, 1.25)
    ax.set_yticks(np.linspace(0, 1, 6))
    ax.set_ylabel(ylabel)
    ax.set_title(f"observation noise σ = {noise:g}")
    ax.legend(fontsize=7, loc="upper center", ncol=3)


def save_figure(fig, path):
    """Write ``fig`` to ``path`` as a PNG at the house resolution, and free it."""
    fig.savefig(path, dpi=110)
    plt.close(fig)
