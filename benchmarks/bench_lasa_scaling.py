"""Benchmark: do the learners scale to the RBF grids the LASA shapes need? As JSON.

    python -m benchmarks.bench_lasa_scaling --out bench_lasa_scaling.json

On all 30 LASA shapes (210 demonstrations, ``eval.lasa``), for each g×g grid: the size of
the statistics ΦᵀΦ (F×F per demonstration), the CPU time to build them, and the CPU time of
one full-learner fit at K = 8 (``DictionaryLearner``, the LASA protocol's tol) on 29 shapes.
CPU time (``time.process_time``), since the machine may be shared.
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from ifc_bench.eval.lasa.data import load_lasa
from ifc_bench.eval.lasa.representability import grid_features
from ifc_bench.eval.lasa.selection import Options
from ifc_bench.ifc import DemoStats, DictionaryLearner, demo_stats


def measure(lasa, g, k=8):
    """One grid's row."""
    features = grid_features(g)
    start = time.process_time()
    stats = DemoStats.concatenate([demo_stats(list(s.trajectories), features)
                                   for s in lasa.shapes[1:]])
    built = time.process_time() - start
    start = time.process_time()
    model = DictionaryLearner(features, k, ridge=stats.relative_ridge(1e-8), tol=Options.tol,
                              random_state=0).fit(stats)
    fitted = time.process_time() - start
    return {"grid": g, "n_features": features.n_features, "n_demos": len(stats),
            "gram_mb": stats.gram.nbytes / 1e6, "stats_cpu_s": built, "fit_cpu_s": fitted,
            "fit_relative_loss": model.loss_ / float(stats.yy.sum()), "n_iter": model.n_iter_}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_lasa_scaling.json")
    parser.add_argument("--grids", default="5,10,15")
    args = parser.parse_args(argv)
    lasa = load_lasa()
    rows = [measure(lasa, int(g)) for g in args.grids.split(",")]
    result = {"rows": rows, "machine": platform.platform(), "numpy": np.__version__}
    with open(args.out, "w") as f:
        json.dump(result, f, indent=2)
    for row in rows:
        print(row)


if __name__ == "__main__":
    main()
