"""One ``ifc-bench`` command timed here and in another installation, alternated, as JSON.

    python -m benchmarks.bench_against /old/venv/bin/ifc-bench --repeats 4 \\
        --out bench_against.json -- reproduce --no-videos

A shared machine's speed moves by ±15% from one hour to the next, so a change is timed
against the version before it (installed apart, e.g. ``pip install`` of a worktree into
another virtualenv): the two commands run in turn, this installation's first, ``--repeats``
times each, each writing into a new folder (``--out`` is added). The figures are medians of
wall and CPU seconds (the command's and its processes', user + system) and their ratios,
this ÷ other; ``same_results`` says whether the last runs' results.json are the same bytes.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _run(command, out):
    """Wall and CPU seconds of ``command`` writing into ``out``; raises if it fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([*command, "--out", str(out)], check=False, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise SystemExit(f"{' '.join(command)}: exit code {done.returncode}\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu}


def _summary(runs):
    return {key: {"median": statistics.median(r[key] for r in runs),
                  "runs": [r[key] for r in runs]} for key in ("wall_s", "cpu_s")}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other", help="the other installation's ifc-bench executable")
    parser.add_argument("command", nargs="+", help="the ifc-bench arguments, after --")
    parser.add_argument("--repeats", type=int, default=4)
    parser.add_argument("--out", default="bench_against.json")
    args = parser.parse_args(argv)
    if not (os.path.isfile(args.other) and os.access(args.other, os.X_OK)):
        parser.error(f"other: {args.other!r} is not an executable file; expected the other "
                     f"installation's ifc-bench")
    if args.repeats < 1:
        parser.error(f"--repeats: expected at least 1, got {args.repeats}")
    commands = {"this": [sys.executable, "-m", "ifc_bench.eval", *args.command],
                "other": [args.other, *args.command]}
    runs = {name: [] for name in commands}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            for name, command in commands.items():
                runs[name].append(_run(command, Path(tmp) / f"{name}{i}"))
        last = args.repeats - 1
        results = [Path(tmp) / f"{name}{last}" / "results.json" for name in commands]
        same = (all(p.exists() for p in results)
                and results[0].read_bytes() == results[1].read_bytes())
    summary = {name: _summary(r) for name, r in runs.items()}
    ratios = {key: summary["this"][key]["median"] / summary["other"][key]["median"]
              for key in ("wall_s", "cpu_s")}
    report = {"command": args.command, "other": args.other, "repeats": args.repeats,
              **summary, "ratio_this_over_other": ratios, "same_results": same}
    Path(args.out).write_text(json.dumps(report, indent=2) + "\n")
    print(f"{'median':8} {'this':>9} {'other':>9} {'ratio':>6}")
    for key in ("wall_s", "cpu_s"):
        print(f"{key:8} {summary['this'][key]['median']:9.2f} "
              f"{summary['other'][key]['median']:9.2f} {ratios[key]:6.3f}")
    print(f"results.json the same bytes: {same}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
