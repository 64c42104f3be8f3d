"""The arm's joint-space paths: one 4.2 task's demonstration and imitations in (shoulder, elbow)."""

from __future__ import annotations

import numpy as np

from ..body import joint_range
from ..plotting import METHOD_LABELS, plt, save_figure

__all__ = ["JOINT_FIGURE", "figure_joint_paths"]

JOINT_FIGURE = "fig5_joint_paths.png"
"""The figure's file name (made for bodies whose joint space is not the task space)."""

_METHODS = (("full", "tab:red"), ("flat_roughness", "tab:green"), ("behavior_cloning", "tab:purple"))


def figure_joint_paths(res, path, task=0):
    """The demonstrator's and three imitators' paths of 4.2's first example task, in joint
    space within the joint ranges: from the demonstrator's start (left) and new starts."""
    box = joint_range(res.dataset.body)
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 4.4), constrained_layout=True)
    for ax, start in zip(axes, ("same_start", "new_start")):
        runs = [("demonstrator", "black")] + [(m, c) for m, c in _METHODS
                                              if _has(res, m, start)]
        for key, color in runs:
            paths = np.asarray(res.example(key, start)[task])
            for i, q in enumerate(paths.reshape(-1, *paths.shape[-2:])):
                ax.plot(q[:, 0], q[:, 1], color=color, lw=1.4,
                        label=METHOD_LABELS.get(key, key) if i == 0 else None)
                ax.plot(q[0, 0], q[0, 1], "*", color=color, ms=8)
        (lo0, lo1), (hi0, hi1) = box["low"], box["high"]
        ax.add_patch(plt.Rectangle((lo0, lo1), hi0 - lo0, hi1 - lo1, fill=False, ls="--",
                                   color="grey"))
        ax.set_xlabel("shoulder (rad)")
        ax.set_ylabel("elbow (rad)")
        ax.set_title("demonstrator's start" if start == "same_start" else "new starts",
                     fontsize=10)
    axes[0].legend(fontsize=8, loc="best")
    fig.suptitle("The arm in joint space: one task (dashed: the joint ranges; ★ start)",
                 fontsize=11)
    save_figure(fig, path)


def _has(res, method, start):
    try:
        res.example(method, start)
    except KeyError:
        return False
    return True
