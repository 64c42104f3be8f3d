"""Robustness curves: experiment 4.2's error from new starts against noise, N and T.

Each point records its own training set on the MuJoCo body, with the reproduction's
dictionary, fits the learners and runs the imitation protocol, for several seeds; the band is
the 95% t-interval of the per-seed means.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..body import Body
from ..config import Config
from ..dictionary_file import from_dataset
from ..paper import METHODS, evaluate, fit_models
from ..pipeline import record
from ..plotting import METHOD_LABELS, panel_row, save_figure
from ..stats import t_interval

__all__ = ["FIGURE", "TITLE", "AXES", "QUICK_AXES", "n_points", "run_robustness", "run",
           "plot_robustness", "summary"]

FIGURE, TITLE = "fig5_robustness.png", "Robustness of 4.2 to noise, N and T"

AXES = {"noise": (0.0, 0.0002, 0.0005, 0.001, 0.002),
        "n_train": (10, 30, 100, 300, 1000),
        "n_steps": (25, 50, 100, 200)}
"""The values of each curve; the others stay at BASE."""
QUICK_AXES = {"noise": (0.0, 0.001), "n_train": (20, 40), "n_steps": (30, 60)}
BASE = {"noise": 0.0005, "n_train": 200, "n_steps": 100}


def n_points(quick=False):
    """Points on all curves (each run once per seed)."""
    return sum(len(v) for v in (QUICK_AXES if quick else AXES).values())


def _point(base: Config, body_factory, record, seed, noise, n_train, n_steps):
    config = dataclasses.replace(base, seed=seed, noise_levels=(noise,), n_train=n_train,
                                 n_steps=n_steps, n_components=min(base.n_components, n_train))
    dataset = record(config)
    fitted = fit_models(dataset, config)
    levels, _ = evaluate(dataset, fitted, body_factory(dataset, n_steps), config)
    return {m: levels[0]["experiment_4_2"][m]["new_start"]["rel_l2_mean"] for m in METHODS}


def run_robustness(base: Config, record, body_factory, seeds=(0, 1, 2), axes=AXES,
                   base_point=BASE, progress=None):
    """Mean and 95% band over seeds of each method's new-start rel L2, along each axis.

    ``record(config)`` makes a DemoDataset; ``body_factory(dataset, n_steps)`` the body.
    """
    say = progress or (lambda message: None)
    out = {"seeds": list(seeds), "base": dict(base_point), "axes": {}}
    for axis, values in axes.items():
        curve = []
        for value in values:
            say(f"robustness: {axis} = {value:g}")
            point = {**base_point, axis: value}
            runs = [_point(base, body_factory, record, seed, point["noise"], point["n_train"],
                           point["n_steps"]) for seed in seeds]
            row = {"value": value}
            for method in METHODS:
                mean, lo, hi = t_interval([r[method] for r in runs])
                row[method] = {"mean": mean, "ci95": [lo, hi],
                               "per_seed": [r[method] for r in runs]}
            curve.append(row)
        out["axes"][axis] = curve
    return out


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
    config = rep.config
    base_point = dict(BASE, n_train=config.n_train, n_steps=config.n_steps) if quick else BASE
    like_it = functools.partial(record, demonstrator=from_dataset(rep.dataset))
    return run_robustness(
        config, like_it, Body.for_dataset,
        seeds=(config.seed,) if quick else tuple(config.seed + i for i in range(3)),
        axes=QUICK_AXES if quick else AXES, base_point=base_point, progress=progress)


def summary(section):
    """The report's sentence: each method's mean at the largest noise."""
    noise = section["axes"].get("noise", [])
    if not noise:
        return None
    last = noise[-1]
    return (f"At the largest noise (σ = {last['value']:g}) the mean new-start rel L2 is "
            + ", ".join(f"{m.replace('_', ' ')} {last[m]['mean']:.3g}" for m in METHODS)
            + f" (over {len(section['seeds'])} seed(s)).")
