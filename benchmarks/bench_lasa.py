"""Benchmark: ``ifc-bench lasa --no-videos`` with its held-out shapes in-process and on dask. As JSON.

    python -m benchmarks.bench_lasa --out bench_lasa.json --repeats 3

Each repeat runs ``run_lasa`` (all 30 shapes, no videos, BLAS on one thread as the command
runs it) twice, in turn: the leave-one-shape-out loop in this process, then on a new local
cluster of ``--workers`` single-threaded worker processes (its start counted). Reported:
the median wall time of each and their ratio, each stage's median wall time (timing.json),
whether results.json is the same bytes every time, and how ``ShapeData`` reaches the
workers: pickled size and scatter time, against loading it on a worker from the package.
The machine may be shared: the load average is recorded beside the times.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import pickle
import statistics
import sys
import tempfile
import time
from pathlib import Path

from ifc_bench import envs  # noqa: F401 - first: it sets MUJOCO_GL before anything imports MuJoCo
from ifc_bench.eval.blas import one_blas_thread
from ifc_bench.eval.lasa.command import run_lasa
from ifc_bench.eval.lasa.data import load_lasa
from ifc_bench.eval.lasa.shapes import shape_data
from ifc_bench.eval.sweep.engine import connect
from ifc_bench.ifc import RBFFeatures


def _run(engine, folder):
    """One ``run_lasa`` into ``folder``: (wall s, its timing.json, results.json's bytes)."""
    start = time.perf_counter()
    with one_blas_thread():
        run_lasa(folder, videos=False, engine=engine)
    wall = time.perf_counter() - start
    return wall, json.loads((folder / "timing.json").read_text()), \
        (folder / "results.json").read_bytes()


def _load_here():
    """The 30 shapes' ``ShapeData`` built where this runs: its build time in seconds."""
    start = time.perf_counter()
    shape_data(load_lasa(), RBFFeatures())
    return time.perf_counter() - start


def transfer(n_workers, repeats=3):
    """How the data reach the workers: pickled MB, the median seconds of a broadcast scatter
    (until every worker holds it), and those of each worker building the data itself from
    the installed package instead; the workers warmed (imports done) before any timing."""
    data = shape_data(load_lasa(), RBFFeatures())
    scatter_s, built = [], []
    with connect(None, n_workers) as client:
        client.wait_for_workers(n_workers)
        client.run(_load_here)         # warm: the imports out of the timing
        for _ in range(repeats):
            start = time.perf_counter()
            future = client.scatter(data, broadcast=True, hash=False)  # back once all hold it
            scatter_s.append(time.perf_counter() - start)
            del future
            built += list(client.run(_load_here).values())
    return {"pickled_mb": len(pickle.dumps(data)) / 1e6,
            "scatter_broadcast_s": statistics.median(scatter_s),
            "load_on_worker_s": statistics.median(built)}


def _median_stages(timings):
    return {stage: statistics.median(t["stages"][stage]["wall_s"] for t in timings)
            for stage in timings[0]["stages"]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_lasa.json")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    ways = {"in_process": None,
            "engine": functools.partial(connect, None, args.workers)}
    runs = {way: [] for way in ways}
    with tempfile.TemporaryDirectory() as tmp:
        for repeat in range(args.repeats):
            for way, engine in ways.items():
                wall, timing, results = _run(engine, Path(tmp) / f"{way}-{repeat}")
                runs[way].append({"wall_s": wall, "timing": timing, "results": results,
                                  "load_average_1min": os.getloadavg()[0]})
                print(f"{way} {repeat}: {wall:.1f} s", file=sys.stderr)
    every = [r["results"] for rs in runs.values() for r in rs]
    medians = {way: statistics.median(r["wall_s"] for r in rs) for way, rs in runs.items()}
    result = {
        "command": "ifc-bench lasa --no-videos (run_lasa, all 30 shapes, one BLAS thread)",
        "repeats": args.repeats, "workers": args.workers, "cpu_count": os.cpu_count(),
        "wall_s": {way: {"median": medians[way], "runs": [r["wall_s"] for r in rs]}
                   for way, rs in runs.items()},
        "ratio_in_process_over_engine": medians["in_process"] / medians["engine"],
        "stages_wall_s_median": {way: _median_stages([r["timing"] for r in rs])
                                 for way, rs in runs.items()},
        "cpu_s_in_process_median": statistics.median(
            r["timing"]["total_cpu_s"] for r in runs["in_process"]),
        "load_average_1min": {way: [r["load_average_1min"] for r in rs]
                              for way, rs in runs.items()},
        "same_results_json_bytes": all(b == every[0] for b in every),
        "data_to_workers": transfer(args.workers),
    }
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps({k: v for k, v in result.items() if k != "stages_wall_s_median"},
                     indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
