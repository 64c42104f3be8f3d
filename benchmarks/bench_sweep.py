"""Benchmark of the sweep engine on a LocalCluster, written as JSON.

    python -m benchmarks.bench_sweep --out bench_sweep.json

- the speedup of ``--cells`` equal cells (seeds 0, 1, ...; one size) on 2 workers over 1
  worker, both in one run (target ≥ 1.7× on 2 cores);
- the scheduling and transfer overhead per cell: the sweep's wall time on W workers, times W,
  less the cells' compute time inside the workers, over that compute time (target ≤ 5%);
- whether the 1-worker and 2-worker cell files are the same bytes.

Each cluster is started and its workers have imported ifc-bench before the clock starts; the
wall time runs from the first submission to the last result stored. ``--repeats`` runs of
each, medians reported.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

from ifc_bench import envs  # noqa: F401 - first: it sets MUJOCO_GL before anything imports MuJoCo
from ifc_bench.eval.sweep import SweepFolder, product_grid
from ifc_bench.eval.sweep.engine import local_cluster, run_cells

SIZES = {"quick": {"n_train": 40, "n_steps": 60, "n_test": 12, "n_new_starts": 2, "n_init": 1},
         "tiny": {"n_train": 20, "n_steps": 30, "n_test": 4, "n_new_starts": 1, "n_init": 1}}
"""A cell's sizes, one noise level: ``reproduce --quick``'s, or the sweep tests' (smaller)."""


def _warm(client):
    """Every worker imports the cell's code (MuJoCo, scipy) before the clock starts."""
    import importlib
    client.run(importlib.import_module, "ifc_bench.eval.sweep.cell")


def _sweep(n_workers, grid, folder):
    from distributed import Client
    with local_cluster(n_workers) as cluster, Client(cluster) as client:
        client.wait_for_workers(n_workers)
        _warm(client)
        run = run_cells(client, SweepFolder(folder, grid))
    compute = sum(run.compute_s.values())
    assert not run.failed, run.failed
    cpu = sum(run.cpu_s.values())
    return {"wall_s": run.wall_s, "compute_s": compute, "cpu_s": cpu,
            "mean_cell_compute_s": compute / len(run.compute_s),
            "overhead_fraction": (run.wall_s * n_workers - compute) / compute,
            "cells": {p.name: p.read_bytes() for p in sorted((folder / "cells").iterdir())}}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_sweep.json")
    parser.add_argument("--cells", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--sizes", choices=sorted(SIZES), default="quick")
    args = parser.parse_args(argv)
    sizes = SIZES[args.sizes]
    grid = product_grid(range(args.cells), (0.0005,), (sizes["n_train"],), (sizes["n_steps"],),
                        (6,), n_test=sizes["n_test"], n_new_starts=sizes["n_new_starts"],
                        n_init=sizes["n_init"])
    runs = {1: [], 2: []}
    for _ in range(args.repeats):
        for n_workers in (1, 2):
            with tempfile.TemporaryDirectory() as tmp:
                runs[n_workers].append(_sweep(n_workers, grid, Path(tmp) / "s"))
    same_bytes = all(r["cells"] == runs[1][0]["cells"] for n in runs for r in runs[n])
    med = {n: {k: statistics.median(r[k] for r in rs) for k in rs[0] if k != "cells"}
           for n, rs in runs.items()}
    speedups = [a["wall_s"] / b["wall_s"] for a, b in zip(runs[1], runs[2])]
    result = {
        "cells": args.cells, "cell_sizes": sizes, "repeats": args.repeats,
        "cpu_count": os.cpu_count(), "load_average_1min_at_end": os.getloadavg()[0],
        "one_worker": med[1], "two_workers": med[2],
        "speedup_2_over_1": {"median": statistics.median(speedups), "runs": speedups,
                             "target": 1.7},
        "overhead_per_cell_fraction": {"one_worker": med[1]["overhead_fraction"],
                                       "two_workers": med[2]["overhead_fraction"],
                                       "target": 0.05},
        "same_bytes_1_and_2_workers": same_bytes,
    }
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps({k: v for k, v in result.items() if k not in ("one_worker", "two_workers")},
                     indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
