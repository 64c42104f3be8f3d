"""The experiments beyond the paper (its section 5), each a section of results.json and a figure.

``run_section`` reads the results directory of a reproduction, runs one experiment, stores
its section under ``results["beyond"][name]`` and draws its figure; the report then shows
every section present.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from .dataset import load_dataset
from .experiments import Config
from .files import DatasetError

__all__ = ["SECTIONS", "run_section", "summary_lines"]

SECTIONS = {
    "robustness": ("fig5_robustness.png", "Robustness of 4.2 to noise, N and T"),
    "identifiability": ("fig6_identifiability.png", "Identifiability under constraints"),
    "model_selection": ("fig7_model_selection.png", "Model selection: held-out loss against K"),
    "online": ("fig8_online.png", "Online learning against the batch learner"),
    "incremental": ("fig9_incremental.png", "Incremental discovery of a withheld primitive"),
    "regressions": ("fig10_regressions.png", "Other regressions: ridge, Huber, lasso"),
}
"""Section name → (figure file, title), in report order."""


def _body_factory(dataset, n_steps):
    from .body import Body
    return Body(dataset.make_features(), lam=dataset.lam, n_steps=n_steps)


def run_section(name, results_dir, quick=False, progress=None):
    """Run experiment ``name`` on the reproduction in ``results_dir``; returns its section.

    The reproduction's configuration (seed, sizes) is read from its results.json; ``quick``
    shrinks the experiment itself (fewer K, seeds, points, initializations) for tests.
    """
    from . import pipeline
    results_dir = Path(results_dir)
    results_path = results_dir / "results.json"
    if not results_path.is_file():
        raise DatasetError(f"{results_path}: missing; run 'ifc-bench reproduce --out "
                           f"{results_dir}' first")
    try:
        results = json.loads(results_path.read_text())
        config = Config(**{**results["config"],
                           "noise_levels": tuple(results["config"]["noise_levels"])})
    except (ValueError, KeyError, TypeError) as exc:
        raise DatasetError(f"{results_path}: not an ifc-bench results file ({exc!r}); run "
                           f"'ifc-bench reproduce --out {results_dir}' again") from None
    say = progress or (lambda message: None)
    if name == "robustness":
        from .robustness import AXES, BASE, QUICK_AXES, plot_robustness, run_robustness
        base_point = dict(BASE, n_train=config.n_train, n_steps=config.n_steps) if quick else BASE
        section = run_robustness(
            config, pipeline.record, _body_factory,
            seeds=(config.seed,) if quick else tuple(config.seed + i for i in range(3)),
            axes=QUICK_AXES if quick else AXES, base_point=base_point, progress=say)
        plot = plot_robustness
    else:
        dataset = load_dataset(results_dir / "demos.npz")
        if name == "identifiability":
            from .identifiability import plot_identifiability, run_identifiability
            section = run_identifiability(dataset, config, n_init=1 if quick else 3)
            plot = plot_identifiability
        elif name == "model_selection":
            from .model_selection import plot_model_selection, run_model_selection
            section = run_model_selection(dataset, config,
                                          ks=range(2, 9) if quick else range(2, 13),
                                          n_init=1 if quick else 2)
            plot = plot_model_selection
        elif name == "online":
            from .online_learning import plot_online, run_online
            section = run_online(dataset, config, batch_size=10 if quick else 20,
                                 n_init=1 if quick else 2, held_out=10 if quick else 40,
                                 n_draws=2 if quick else 5)
            plot = plot_online
        elif name == "regressions":
            from .regressions import plot_regressions, run_regressions
            models = pipeline.load_models(results_dir / "models.npz", config)
            section = run_regressions(dataset, models, config,
                                      _body_factory(dataset, config.n_steps))
            plot = plot_regressions
        elif name == "incremental":
            from .incremental_discovery import plot_incremental, run_incremental
            section = run_incremental(dataset, config, n_init=1 if quick else 3)
            plot = plot_incremental
        else:
            raise ValueError(f"name: expected one of {list(SECTIONS)}, got {name!r}")
    section = pipeline._finite_json({**section, "config": dataclasses.asdict(config),
                                     "quick": bool(quick)})
    figure, _ = SECTIONS[name]
    plot(section, results_dir / figure)
    results.setdefault("beyond", {})[name] = section
    pipeline.write_json_atomic(results_path, results)
    return section


def summary_lines(results):
    """One sentence per section present, with the numbers a reader looks for first."""
    beyond = results.get("beyond", {})
    lines = []
    if "robustness" in beyond:
        axes = beyond["robustness"]["axes"]
        noise = axes.get("noise", [])
        if noise:
            last = noise[-1]
            lines.append(("robustness", f"At the largest noise (σ = {last['value']:g}) the mean "
                          "new-start rel L2 is " + ", ".join(
                              f"{m.replace('_', ' ')} {last[m]['mean']:.3g}"
                              for m in ("flat", "from_coefficients", "full",
                                        "behavior_cloning")) +
                          f" (over {len(beyond['robustness']['seeds'])} seed(s))."))
    if "identifiability" in beyond:
        parts = []
        for level in beyond["identifiability"]["levels"]:
            parts.append(f"σ = {level['noise']:g}: " + ", ".join(
                f"{name.replace('_', ' ')} min cosine {v['min_cosine']:.2f}"
                for name, v in level["variants"].items()))
        truth = "; ".join(
            f"σ = {level['noise']:g}: {level['from_truth']['min_cosine']:.2f}, objective "
            f"{'below' if level['from_truth']['truth_basin_lower'] else 'not below'} the blind "
            f"run's" for level in beyond["identifiability"]["levels"] if "from_truth" in level)
        lines.append(("identifiability", "Worst matched atom (target ≥ 0.95 for every atom): "
                      + "; ".join(parts) + ". The non-negative sparse learner started from the "
                      "demonstrator's atoms: " + truth + "."))
    if "model_selection" in beyond:
        s = beyond["model_selection"]
        lines.append(("model_selection", "The one-SE rule on held-out loss selects " + ", ".join(
            f"K = {level['selected_k']} at σ = {level['noise']:g}" for level in s["levels"])
            + f" (true K = {s['true_k']})."))
    if "online" in beyond:
        s = beyond["online"]
        last, held, default = s["draws"][0]["rows"][-1], s["held_out"], s["default_solver"]
        solvers = sorted(s["solvers"].items(), key=lambda item: item[0] != default)
        d = s["solvers"][default]
        lo, hi = d["final_ratio_ci95"]
        lines.append(("online", f"After all {last['n_seen']} demonstrations the default "
                      f"{default} solver's loss over them is {d['final_ratio_mean']:.3f}× the "
                      f"batch learner's (95% CI {lo:.3f}–{hi:.3f} over {s['n_draws']} noise "
                      f"draws; target ≤ {s['target_ratio']} in every draw: "
                      f"{'met' if d['within_target'] else 'not met'}), in "
                      f"{d['state_bytes'] / 1e3:.0f} kB of state against "
                      f"{last['batch_stats_bytes'] / 1e3:.0f} kB of batch statistics; "
                      + ", ".join(f"{name} {v['final_ratio_mean']:.3f}× "
                                  f"({v['state_bytes'] / 1e3:.0f} kB)"
                                  for name, v in solvers[1:])
                      + f". On the last {held['n_held_out']} demonstrations, held out after "
                      f"streaming the first {held['n_stream']}: " + ", ".join(
                          f"{name} {v['held_out_ratio_mean']:.3f}×" for name, v in solvers)
                      + "."))
    if "regressions" in beyond:
        s = beyond["regressions"]
        parts = []
        for condition, table in s["conditions"].items():
            best = min(((step, r, v["rel_l2_mean"]) for step, rows in table.items()
                        for r, v in rows.items()), key=lambda x: x[2])
            ls = table["coefficients"]["least_squares"]["rel_l2_mean"]
            hub = table["coefficients"]["huber"]["rel_l2_mean"]
            parts.append(f"{condition.replace('_', ' ')}: coefficients by least squares "
                         f"{ls:.3g}, by Huber {hub:.3g}; best {best[1].replace('_', ' ')} "
                         f"({best[0]}) {best[2]:.3g}")
        lines.append(("regressions", "Mean new-start rel L2 (σ = "
                      f"{s['noise']:g}): " + "; ".join(parts) + "."))
    if "incremental" in beyond:
        parts = []
        for level in beyond["incremental"]["levels"]:
            rows = level["rows"]
            parts.append(f"σ = {level['noise']:g}: the part outside the known span at cosine "
                         f"{min(r['free_unexplained_cosine'] for r in rows):.2f}–"
                         f"{max(r['free_unexplained_cosine'] for r in rows):.2f} (free "
                         f"coefficients), whole atoms at "
                         f"{min(r['non_negative_cosine'] for r in rows):.2f}–"
                         f"{max(r['non_negative_cosine'] for r in rows):.2f} (non-negative)")
        lines.append(("incremental", "Each primitive withheld in turn and learned beside the "
                      "other five: " + "; ".join(parts) + "."))
    return lines
