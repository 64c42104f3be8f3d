"""Robustness curves: experiment 4.2's error from new starts against noise, N and T.

A preset of the sweep engine (``eval.sweep``): each point is one cell per seed, which records
its own training set on the MuJoCo body with the reproduction's dictionary, fits the learners
and runs the imitation protocol; the band is the 95% t-interval of the per-seed means.
"""

from __future__ import annotations

import functools

import numpy as np

from ..config import Config
from ..dictionary_file import from_dataset
from ..paper import METHODS
from ..pipeline import record
from ..plotting import METHOD_LABELS, panel_row, save_figure
from ..sweep.aggregate import aggregate, along
from ..sweep.cell import run_cell
from ..sweep.grid import Grid, star_grid

__all__ = ["FIGURE", "TITLE", "AXES", "QUICK_AXES", "BASE", "n_points", "robustness_grid",
           "section_of", "run_robustness", "run", "plot_robustness", "summary"]

FIGURE, TITLE = "fig5_robustness.png", "Robustness of 4.2 to noise, N and T"

AXES = {"noise": (0.0, 0.0002, 0.0005, 0.001, 0.002),
        "n_train": (10, 30, 100, 300, 1000),
        "n_steps": (25, 50, 100, 200)}
"""The values of each curve; the others stay at BASE."""
QUICK_AXES = {"noise": (0.0, 0.001), "n_train": (20, 40), "n_steps": (30, 60)}
BASE = {"noise": 0.0005, "n_train": 200, "n_steps": 100}


def n_points(quick=False):
    """Points on all curves (a progress message each)."""
    return sum(len(v) for v in (QUICK_AXES if quick else AXES).values())


def robustness_grid(config: Config, quick=False, bodies=("slider",)) -> Grid:
    """The curves' cells, a sweep preset: each axis varied alone around the base point, for
    each seed (the reproduction's and the next two; its own alone if ``quick``), on each of
    ``bodies``."""
    base = dict(BASE, n_train=config.n_train, n_steps=config.n_steps) if quick else dict(BASE)
    seeds = (config.seed,) if quick else tuple(config.seed + i for i in range(3))
    return star_grid(seeds, QUICK_AXES if quick else AXES,
                     {**base, "n_components": config.n_components}, preset="robustness",
                     bodies=bodies, n_test=config.n_test, n_new_starts=config.n_new_starts,
                     n_init=config.n_init, position_noise=config.position_noise,
                     sparse=config.sparse)


def section_of(sweep) -> dict:
    """The section of results.json from the sweep of ``robustness_grid`` (``aggregate``):
    per axis, each method's mean new-start rel L2 over seeds, its band, the per-seed means."""
    out = {"seeds": sorted({s for g in sweep["groups"] for s in g["seeds"]}),
           "base": {k: sweep["base"][k] for k in BASE}, "axes": {}}
    for axis in sweep["curves"]:
        out["axes"][axis] = [{"value": group[axis],
                              **{m: group["new_start_rel_l2"][m] for m in METHODS}}
                             for group in along(sweep, axis)]
    return out


def run_robustness(grid: Grid, record, progress=None):
    """Mean and 95% band over seeds of each method's new-start rel L2, along each axis: the
    grid's cells (``sweep.run_cell``) run here, one after another, no Dask needed; a cell on
    several curves runs once.

    ``record(config, body)`` makes a DemoDataset (``sweep.run_cell``'s ``record_like``).
    """
    say = progress or (lambda message: None)
    records = {}
    for axis, values in grid.curves.items():
        for value in values:
            cells = [c for c in grid.cells if getattr(c, axis) == value
                     and all(getattr(c, a) == grid.base[a] for a in BASE if a != axis)]
            if not cells:
                continue
            say(f"robustness: {axis} = {value:g}")
            for cell in cells:
                if cell.key not in records:
                    records[cell.key] = {"result": run_cell(cell, record)}
    return section_of(aggregate(grid, records))


_LABELS = {"noise": "observation noise σ (state units)", "n_train": "training demonstrations N",
           "n_steps": "control steps per trajectory T"}


def plot_robustness(section, path):
    """One panel per axis: each method's mean new-start error with its 95% band."""
    axes = section["axes"]
    fig, panels = panel_row(len(axes), 5.2)
    for ax, (axis, curve) in zip(panels, axes.items()):
        x = np.array([row["value"] for row in curve], dtype=float)
        for method in METHODS:
            mean = [row[method]["mean"] for row in curve]
            lo = [row[method]["ci95"][0] for row in curve]
            hi = [row[method]["ci95"][1] for row in curve]
            line, = ax.plot(x, mean, "o-", label=METHOD_LABELS[method])
            ax.fill_between(x, np.maximum(lo, 1e-6), hi, color=line.get_color(), alpha=0.2)
        ax.set_xscale("symlog", linthresh=1e-4) if axis == "noise" else ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(_LABELS[axis])
        ax.set_ylabel("new-start rel L2 (mean over tasks)")
        others = ", ".join(f"{k} = {v:g}" for k, v in section["base"].items() if k != axis)
        ax.set_title(others, fontsize=9)
        ax.grid(alpha=0.3)
    panels[0].legend(fontsize=8)
    fig.suptitle(f"Robustness of experiment 4.2 from new starts; bands: 95% t-interval over "
                 f"{len(section['seeds'])} seed(s)")
    save_figure(fig, path)


def run(rep, quick=False, progress=None):
    """The section of results.json for the reproduction ``rep`` (``beyond.source``)."""
    like_it = functools.partial(record, demonstrator=from_dataset(rep.dataset))
    return run_robustness(robustness_grid(rep.config, quick), like_it, progress=progress)


def summary(section):
    """The report's sentence: each method's mean at the largest noise."""
    noise = section["axes"].get("noise", [])
    if not noise:
        return None
    last = noise[-1]
    return (f"At the largest noise (σ = {last['value']:g}) the mean new-start rel L2 is "
            + ", ".join(f"{m.replace('_', ' ')} {last[m]['mean']:.3g}" for m in METHODS)
            + f" (over {len(section['seeds'])} seed(s)).")
