"""Benchmark of the whole reproduction and of the pictures, written as JSON.

    python -m benchmarks.bench_reproduce --out bench_reproduce.json

- ``ifc-bench reproduce --no-videos`` at the default size (target: under 60 s), its stages
  timed in-process: recording, fitting with each level evaluated as it is fitted, figures;
- all figures plus 8 videos of 100 frames (target: under 30 s), in the processes the CLI
  draws them in (``memory.picture_processes``).

Each figure is the median of ``--repeats`` runs, beside its target.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from ifc_bench import envs  # noqa: F401 - first: it sets MUJOCO_GL before anything imports MuJoCo
from ifc_bench.eval import pipeline
from ifc_bench.eval.cli import main as cli_main
from ifc_bench.eval.config import Config
from ifc_bench.eval.dataset import save_dataset
from ifc_bench.eval.files import write_json_atomic
from ifc_bench.eval.memory import picture_processes
from ifc_bench.eval.models import save_models
from ifc_bench.eval.processes import usable_cores
from ifc_bench.eval.report import make_pictures


def _stages(out: Path, config):
    """The CLI's stages, each timed: the fits with each level evaluated as it is fitted,
    then the pictures in the processes the CLI draws them in."""
    times = {}
    start = time.perf_counter()
    dataset = pipeline.record(config)
    save_dataset(out / "demos.npz", dataset)
    times["record_s"] = time.perf_counter() - start
    t = time.perf_counter()
    fitted, results, samples = pipeline.fit_and_evaluate(dataset, config)
    save_models(out / "models.npz", fitted, config)
    pipeline.save_samples(out / "samples.npz", samples)
    write_json_atomic(out / "results.json", results)
    times["fit_and_evaluate_s"] = time.perf_counter() - t
    processes = picture_processes(usable_cores())
    t = time.perf_counter()
    make_pictures(out, videos=False, processes=processes)
    times["figures_s"] = time.perf_counter() - t
    times["reproduce_without_videos_s"] = time.perf_counter() - start
    t = time.perf_counter()        # the figures again, as reproduce draws them with the videos
    _, made = make_pictures(out, max_videos=8, processes=processes)
    times["figures_and_videos_s"] = time.perf_counter() - t
    times["n_videos"] = sum(p.suffix == ".mp4" for p in made)
    times["picture_processes"] = processes
    return times


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_reproduce.json")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)

    runs, cli_times = [], []
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory() as tmp:
            runs.append(_stages(Path(tmp), Config()))
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            assert cli_main(["reproduce", "--no-videos", "--out", str(Path(tmp) / "r")]) == 0
            cli_times.append(time.perf_counter() - t)
    median = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    result = {
        "reproduce_no_videos_cli_s": {"median": statistics.median(cli_times), "runs": cli_times,
                                      "target": 60.0},
        "stages_median_s": median,
        "figures_and_8_videos_s": {"median": median["figures_and_videos_s"], "target": 30.0,
                                   "n_videos": median["n_videos"]},
        "repeats": args.repeats,
    }
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"{'figure':34} {'median s':>10} {'target s':>9} ratio")
    for name, value, target in (
            ("reproduce --no-videos (CLI)", result["reproduce_no_videos_cli_s"]["median"], 60.0),
            ("figures + 8 videos", median["figures_and_videos_s"], 30.0)):
        print(f"{name:34} {value:10.2f} {target:9.1f} {value / target:.2f}")
    for k, v in median.items():
        print(f"  {k:32} {v:10.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
