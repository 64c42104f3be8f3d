"""Benchmark: does the full learner's default fit reach the loss floor on recorded data? As JSON.

    python -m benchmarks.bench_fit_floor --out bench_fit_floor.json [--seeds 20]

Data: the training demonstrations recorded by the project's own pipeline (``eval.pipeline.record``
on the MuJoCo body), at the default and at the ``--quick`` sizes, one dataset per seed
(``Config(seed=s)``), observed at noise 0 (``eval.observation.train_stats``). Each is fitted the
way ``eval/paper/fitting.py`` fits the full learner, by two procedures:

- ``default``: ``DictionaryLearner`` as it now comes (continuation K + 4 → K, ``overparam=4``),
  with the configuration's ``n_init`` (4, 1 at ``--quick``);
- ``old``: the K-atom fit alone (``overparam=0``), with the same restarts;
- ``reference``, only to find the floor: the continuation from the flat start and from
  ``REFERENCE_STARTS`` − 1 random ones drawn from another seed, the best kept.

Target: the default reaches the floor on every seed, at both sizes. A fit reaches the floor when
its relative loss L/‖Y‖² (eq. 5) is within 1% of the lowest found by any of the three on that
dataset. The relative ridge on the coefficients makes the fitted objective (L + ridge·‖A‖²)
differ from L; both are reported, and "reached_objective_floor" applies the same 1% to it.

Noise-free the model is exact, so the loss's floor is round-off: the loss comes from the
sufficient statistics, yy − 2hᵀβ + βᵀGβ, and cancels there. As a yardstick each dataset also
gets the loss of the demonstrator's own dictionary (unit atoms, as the learner's; coefficients
from the same A-step and ridge), an exact minimizer in exact arithmetic: a fit's
``loss_over_demonstrator`` near 1 is at that floor, whatever the 1% rule says.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time

import numpy as np

from ifc_bench.ifc import DictionaryLearner
from ifc_bench.ifc.steps import a_step, unit_atoms

from ifc_bench.eval.blas import one_blas_thread
from ifc_bench.eval.config import QUICK, Config
from ifc_bench.eval.observation import response_of, train_stats
from ifc_bench.eval.pipeline import record

REFERENCE_STARTS = 4


def _fit(train, config, stats, **params):
    start = time.perf_counter()
    model = DictionaryLearner(train.make_features(), config.n_components, lam=train.lam,
                              ridge=stats.relative_ridge(config.coef_ridge),
                              **({"n_init": config.n_init, "random_state": config.seed}
                                 | params)).fit(stats)
    yy = float(stats.yy.sum())
    return {"relative_loss": model.loss_ / yy, "relative_objective": model.loss_history_[-1] / yy,
            "n_iter": model.n_iter_, "seconds": time.perf_counter() - start}


def one_dataset(size, seed):
    """Record one dataset, fit it both ways; the two fits and whether each reached the floor."""
    config = Config(seed=seed, **(QUICK if size == "quick" else {}))
    train = record(config)
    stats = train_stats(train, 0.0, 0, config.seed, response_of(train))
    fits = {"default": _fit(train, config, stats),
            "old": _fit(train, config, stats, overparam=0),
            "reference": _fit(train, config, stats, n_init=REFERENCE_STARTS,
                              random_state=config.seed + 1000)}
    _, truth = a_step(stats, unit_atoms(train.dictionary),
                      ridge=stats.relative_ridge(config.coef_ridge))
    truth = truth / float(stats.yy.sum())
    best_loss = min(f["relative_loss"] for f in fits.values())
    best_objective = min(f["relative_objective"] for f in fits.values())
    for f in fits.values():
        f["reached_floor"] = f["relative_loss"] <= 1.01 * best_loss
        f["reached_objective_floor"] = f["relative_objective"] <= 1.01 * best_objective
        f["loss_over_demonstrator"] = f["relative_loss"] / truth
    return {"size": size, "seed": seed, "n_train": config.n_train, "n_steps": config.n_steps,
            "best_relative_loss": best_loss, "demonstrator_relative_loss": truth, **fits}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_fit_floor.json")
    parser.add_argument("--seeds", type=int, default=20)
    args = parser.parse_args(argv)
    rows = []
    for size in ("quick", "default"):
        for seed in range(args.seeds):
            with one_blas_thread():         # as every ifc-bench command fits
                row = one_dataset(size, seed)
            rows.append(row)
            print(f"{size:7} seed {seed:2}: " + ", ".join(
                f"{name} {row[name]['relative_loss']:.3e} (objective "
                f"{row[name]['relative_objective']:.3e}, {row[name]['seconds']:.2f} s, "
                f"{row[name]['loss_over_demonstrator']:.3g}× the demonstrator's"
                f"{', floor' if row[name]['reached_floor'] else ''})"
                for name in ("default", "old", "reference")), flush=True)
    summary = {}
    for size in ("quick", "default"):
        sized = [r for r in rows if r["size"] == size]
        summary[size] = {name: {
            "reached_floor": sum(r[name]["reached_floor"] for r in sized),
            "reached_objective_floor": sum(r[name]["reached_objective_floor"] for r in sized),
            "of": len(sized),
            "at_demonstrator_loss": sum(r[name]["loss_over_demonstrator"] <= 1.01
                                        for r in sized),
            "worst_loss_over_demonstrator": max(r[name]["loss_over_demonstrator"]
                                                for r in sized),
            "median_s": float(np.median([r[name]["seconds"] for r in sized])),
            "worst_loss_over_best": max(r[name]["relative_loss"] / r["best_relative_loss"]
                                        for r in sized)}
            for name in ("default", "old", "reference")}
    result = {"machine": {"python": platform.python_version(), "numpy": np.__version__,
                          "processor": platform.processor() or platform.machine()},
              "target": "default reaches the floor on every seed, at both sizes",
              "summary": summary, "datasets": rows}
    with open(args.out, "w") as f:
        json.dump(result, f, indent=2)
    for size, by_name in summary.items():
        for name, s in by_name.items():
            print(f"{size:7} {name:7}: floor {s['reached_floor']}/{s['of']}, objective floor "
                  f"{s['reached_objective_floor']}/{s['of']}, at the demonstrator's loss "
                  f"{s['at_demonstrator_loss']}/{s['of']} (worst "
                  f"{s['worst_loss_over_demonstrator']:.3g}×), median {s['median_s']:.2f} s, "
                  f"worst loss/best {s['worst_loss_over_best']:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
