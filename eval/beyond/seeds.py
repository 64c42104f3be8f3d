"""The headline comparison of 4.2 over several seeds: across-seed means, intervals and targets.

Each seed records its own training set and evaluation tasks on the MuJoCo body, with the
reproduction's configuration and dictionary, tunes every method on its validation split and
runs the whole protocol; the reproduction's own seed is read from its results. Per seed, the
paired ratios of 4.2 come with their bootstrap 95% interval; across seeds, each mean comes
with its 95% t-interval. The targets are issue 10's (``paper.targets.TARGETS``): each must
hold on every seed, as the upper end of the paired interval.
"""

from __future__ import annotations

import dataclasses

from ..body import Body
from ..dictionary_file import from_dataset
from ..paper import METHODS, STAND_STILL, Evaluation
from ..paper.targets import targets
from ..pipeline import fit, record
from ..plotting import METHOD_LABELS, panel_row, save_figure
from ..stats import t_interval

__all__ = ["FIGURE", "TITLE", "N_SEEDS", "run_seeds", "run", "plot_seeds", "summary"]

FIGURE, TITLE = "fig11_seeds.png", "The 4.2 comparison over seeds"
N_SEEDS, QUICK_SEEDS = 5, 2


def _band(values):
    """Mean and 95% t-interval of per-seed values, as results.json keeps them."""
    mean, low, high = t_interval(values)
    return {"mean": mean, "ci95": [low, high]}


def _per_seed(levels):
    """What one seed contributes at each level: method means and the paired ratios."""
    out = []
    for level in levels:
        exp42 = level["experiment_4_2"]
        out.append({"noise": level["noise"],
                    "field_error": {m: exp42[m]["policy_field"]["field_error_mean"]
                                    for m in (*METHODS, STAND_STILL)},
                    "new_start_rel_l2": {m: exp42[m]["new_start"]["rel_l2_mean"]
                                         for m in (*METHODS, STAND_STILL)},
                    "ratios": exp42["ratios"],
                    "hyperparameters": exp42["hyperparameters"]})
    return out


def run_seeds(base, seeds, known, record_like, body_factory, progress=None):
    """The comparison at every level over ``seeds``; ``known``: seed → levels already run."""
    say = progress or (lambda message: None)
    per_seed = {}
    for seed in seeds:
        if seed in known:
            per_seed[seed] = _per_seed(known[seed])
            continue
        say(f"seeds: seed {seed}")
        config = dataclasses.replace(base, seed=seed)
        dataset = record_like(config)
        evaluation = Evaluation(dataset, body_factory(dataset, config.n_steps), config)
        # validated in parallel, each level evaluated here once a core would idle
        fit(dataset, config, on_level=evaluation.add)
        levels, _ = evaluation.result()
        per_seed[seed] = _per_seed(levels)
    out = {"seeds": list(seeds), "per_seed": [per_seed[s] for s in seeds], "levels": []}
    for index, noise in enumerate(base.noise_levels):
        runs = [per_seed[s][index] for s in seeds]
        out["levels"].append({
            "noise": noise,
            "field_error": {m: _band([r["field_error"][m] for r in runs])
                            for m in (*METHODS, STAND_STILL)},
            "new_start_rel_l2": {m: _band([r["new_start_rel_l2"][m] for r in runs])
                                 for m in (*METHODS, STAND_STILL)},
            "targets": targets(noise, [r["ratios"] for r in runs])})
    return out


def run(rep, quick=False, progress=None):
    """The section of results.json for the reproduction ``rep`` (``beyond.source``)."""
    config = rep.config
    seeds = tuple(config.seed + i for i in range(QUICK_SEEDS if quick else N_SEEDS))

    def record_like(c):
        return record(c, demonstrator=from_dataset(rep.dataset))
    return run_seeds(config, seeds, {config.seed: rep.results["levels"]}, record_like,
                     Body.for_dataset, progress)


def plot_seeds(section, path):
    """One panel per level: each method's policy-field error per seed, and its mean band."""
    levels = section["levels"]
    fig, panels = panel_row(len(levels), 5.2)
    methods = (*METHODS, STAND_STILL)
    for ax, index in zip(panels, range(len(levels))):
        level = levels[index]
        for m, method in enumerate(methods):
            values = [run[index]["field_error"][method] for run in section["per_seed"]]
            band = level["field_error"][method]
            ax.plot([m] * len(values), values, "o", alpha=0.6, color=f"C{m}")
            ax.errorbar([m + 0.25], [band["mean"]],
                        yerr=[[band["mean"] - band["ci95"][0]], [band["ci95"][1] - band["mean"]]],
                        fmt="s", color=f"C{m}", capsize=3)
        ax.set_xticks(range(len(methods)))
        ax.set_xticklabels([METHOD_LABELS.get(m, "stand still") for m in methods],
                           rotation=35, ha="right", fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel("policy-field error (mean over test tasks)")
        ax.set_title(f"σ = {level['noise']:g}")
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(f"4.2 over {len(section['seeds'])} seeds: dots per seed; squares the "
                 "across-seed mean with its 95% t-interval")
    save_figure(fig, path)


def summary(section):
    """The report's sentence: the full learner against the others, and the targets."""
    parts = []
    for level in section["levels"]:
        field = level["field_error"]
        text = (f"σ = {level['noise']:g}: full {field['full']['mean']:.3g}, oracle "
                f"{field['oracle']['mean']:.3g}, flat + roughness "
                f"{field['flat_roughness']['mean']:.3g}, behavior cloning "
                f"{field['behavior_cloning']['mean']:.3g}")
        missed = [pair for pair, t in level["targets"].items() if not t["met_on_every_seed"]]
        if level["targets"]:
            text += (f" (targets met on every seed: {len(level['targets']) - len(missed)} of "
                     f"{len(level['targets'])}" + (f"; missed {', '.join(missed)}" if missed
                                                   else "") + ")")
        parts.append(text)
    return (f"Mean policy-field error over {len(section['seeds'])} seeds, " + "; ".join(parts)
            + ".")
