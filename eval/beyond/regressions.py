"""Other regressions (section 5: "any regression method"): least squares, ridge, Huber, lasso.

Each infers the task of 4.2's one demonstration either directly (flat, eq. 3) or as
coefficients on the full learner's dictionary (eq. 6), then reproduces it from new starts on
the body. The dictionary is the reproduction's, learned at the first noisy level; the test
demonstrations are observed with that Gaussian noise, and in a second condition also with
glitches: 2% of the positions displaced by N(0, 0.02²), which Huber is meant to withstand.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import (Trajectory, demo_stats, flat_betas, infer_coefficients, mix, regression_data,
                 relative_l2)
from ifc_bench.ifc.regularizers import huber_fit, lasso_from_stats

from .. import streams
from ..body import Body
from ..observation import observe, response_of
from ..paper import protocol
from ..plotting import panel_row, save_figure
from ..stats import summarize

__all__ = ["FIGURE", "TITLE", "REGRESSIONS", "run_regressions", "run", "plot_regressions",
           "summary"]

FIGURE, TITLE = "fig10_regressions.png", "Other regressions: ridge, Huber, lasso"

REGRESSIONS = ("least_squares", "ridge", "huber", "lasso")
GLITCH_RATE, GLITCH_SIZE = 0.02, 0.02
RIDGE, L1 = 1e-3, 1e-3
"""Ridge and lasso weights, relative to the Gram matrices' mean diagonal."""


def _glitch(positions, rng):
    hit = rng.random(positions.shape[:2]) < GLITCH_RATE
    return positions + hit[..., None] * rng.normal(0.0, GLITCH_SIZE, positions.shape)


def _huber_rows(dataset, seen, demo, design):
    """Huber fits, one per demonstration: design(phi) maps Φ_i to the regressors."""
    out = []
    for i in range(len(seen)):
        y, phi = regression_data(Trajectory(seen[i], demo.commands[i], demo.mask[i], demo.dt),
                                 dataset.make_features(), dataset.lam,
                                 response=response_of(dataset))
        out.append(huber_fit(y, design(phi)))
    return np.array(out)


def run_regressions(dataset, models, config, body):
    """New-start rel L2 of every regression × step × condition (a JSON-able dict)."""
    level = 1 if len(config.noise_levels) > 1 else 0
    noise = config.noise_levels[level]
    dictionary = models[level]["full"]
    p = protocol(dataset, config, body)
    n_new = config.n_new_starts
    out = {"noise": noise, "glitch_rate": GLITCH_RATE, "glitch_size": GLITCH_SIZE,
           "ridge_relative": RIDGE, "l1_relative": L1, "conditions": {}}
    for condition in ("gaussian", "gaussian_and_glitches"):
        rng = streams.generator(config.seed, streams.REGRESSIONS,
                                condition == "gaussian_and_glitches")
        seen = observe(p.demo.positions, noise, rng)
        if condition == "gaussian_and_glitches":
            seen = _glitch(seen, rng)
        stats = demo_stats(None, dataset.make_features(), dataset.lam, positions=seen,
                           mask=p.demo.mask, dt=p.demo.dt, response=response_of(dataset))
        unit = stats.relative_ridge(1.0)
        betas = {
            ("flat", "least_squares"): flat_betas(stats, 1e-9 * unit),
            ("flat", "ridge"): flat_betas(stats, RIDGE * unit),
            ("flat", "huber"): _huber_rows(dataset, seen, p.demo, lambda phi: phi),
            ("flat", "lasso"): lasso_from_stats(stats, L1 * unit),
            ("coefficients", "least_squares"): mix(dictionary, infer_coefficients(
                stats, dictionary, 1e-9 * unit)),
            ("coefficients", "ridge"): mix(dictionary, infer_coefficients(
                stats, dictionary, RIDGE * unit)),
            ("coefficients", "huber"): mix(dictionary, _huber_rows(
                dataset, seen, p.demo, lambda phi: phi @ dictionary)),
            ("coefficients", "lasso"): mix(dictionary, infer_coefficients(
                stats, dictionary, 1e-9 * unit, l1=L1 * unit)),
        }
        table = {}
        for (step, regression), beta in betas.items():
            new = body.run_betas(np.repeat(beta, n_new, axis=0), p.new_starts)
            table.setdefault(step, {})[regression] = summarize(
                relative_l2(p.ref_new.positions, new.positions), "rel_l2")
        out["conditions"][condition] = table
    return out


def plot_regressions(section, path):
    """Mean new-start error with its 95% CI: regressions × step, one panel per condition."""
    conditions = section["conditions"]
    fig, axes = panel_row(len(conditions))
    for ax, (condition, table) in zip(axes, conditions.items()):
        x = np.arange(len(REGRESSIONS))
        for j, step in enumerate(table):
            means = np.array([table[step][r]["rel_l2_mean"] for r in REGRESSIONS])
            ci = np.array([table[step][r]["rel_l2_ci95"] for r in REGRESSIONS]).T
            ax.bar(x + (j - 0.5) * 0.38, means, 0.38, yerr=np.abs(ci - means), capsize=3,
                   label={"flat": "flat imitator (eq. 3)",
                          "coefficients": "coefficients on the full learner's D (eq. 6)"}[step])
        ax.set_xticks(x, [r.replace("_", " ") for r in REGRESSIONS])
        ax.set_ylabel("new-start rel L2 (mean, 95% CI)")
        ax.set_title(condition.replace("_", " "))
        ax.legend(fontsize=8)
    fig.suptitle(f"Regression methods (observation noise σ = {section['noise']:g})")
    save_figure(fig, path)


def run(rep, quick=False, progress=None):
    """The section of results.json for the reproduction ``rep`` (``beyond.source``)."""
    dataset, config = rep.dataset, rep.config
    return run_regressions(dataset, rep.models(), config,
                           Body.for_dataset(dataset, config.n_steps))


def summary(section):
    """The report's sentence: least squares and Huber against the best, per condition."""
    parts = []
    for condition, table in section["conditions"].items():
        best = min(((step, r, v["rel_l2_mean"]) for step, rows in table.items()
                    for r, v in rows.items()), key=lambda x: x[2])
        ls = table["coefficients"]["least_squares"]["rel_l2_mean"]
        hub = table["coefficients"]["huber"]["rel_l2_mean"]
        parts.append(f"{condition.replace('_', ' ')}: coefficients by least squares "
                     f"{ls:.3g}, by Huber {hub:.3g}; best {best[1].replace('_', ' ')} "
                     f"({best[0]}) {best[2]:.3g}")
    return f"Mean new-start rel L2 (σ = {section['noise']:g}): " + "; ".join(parts) + "."
