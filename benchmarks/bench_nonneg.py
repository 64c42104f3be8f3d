"""Benchmark: the batched non-negative A-step against NNLS on each demonstration. As JSON.

    python -m benchmarks.bench_nonneg --out bench_nonneg.json [--seeds 0,1] [--repeats 5]

Data: 4.2's validation split (seed s, σ = 0.0005, r = 100, as
``benchmarks/bench_sparse_identification.py`` plays it), fitted as ``ifc.sparse.
identify_sparse`` fits it. Every problem its non-negative L1 stage hands the A-step is kept,
and each solver is timed on those same problems in one run:

- ``batched``: ``ifc.regularizers.nonneg_qp`` as it now is (block principal pivoting, the
  previous support as the first guess);
- ``nnls_each``: scipy's NNLS on each demonstration, as ``nonneg_qp`` was (the anchor).

Per seed: the median time per call of each, their ratio, the worst gap of the batched
objective over the anchor's relative to the anchor's |objective|, and ``identify_sparse``'s
whole time with each solver (alternated, median of ``--repeats``).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time

import numpy as np
from scipy.optimize import nnls

from ifc_bench.eval.blas import one_blas_thread
from ifc_bench.ifc import regularizers, sparse, steps

from .bench_sparse_identification import split_data


def anchor(m, b, support=None):
    """``nonneg_qp`` as it was: NNLS on a square root of each jittered M, one at a time."""
    k = m.shape[1]
    out = np.empty_like(b)
    for i in range(m.shape[0]):
        jitter = 1e-12 * max(np.trace(m[i]) / k, 1e-300)
        chol = np.linalg.cholesky(m[i] + jitter * np.eye(k))
        out[i] = nnls(chol.T, np.linalg.solve(chol, b[i]))[0]
    return out


def _objective(m, b, a):
    return np.einsum("ni,nij,nj->n", a, m, a) - 2 * np.einsum("ni,ni->n", b, a)


def _per_call(solver, calls, repeats):
    """Median over ``repeats`` of the mean time of one call over every kept call."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for m, b, support in calls:
            solver(m, b, support)
        times.append((time.perf_counter() - start) / len(calls))
    return statistics.median(times)


def run_seed(seed, repeats):
    part, features, gaussian, ridge = split_data(seed)
    calls = []
    batched = regularizers.nonneg_qp

    def keep(m, b, support=None):
        calls.append((m, b, support))
        return batched(m, b, support)

    steps.nonneg_qp = keep
    try:
        sparse.identify_sparse(part, features, gaussian, 3, ridge=ridge, random_state=seed)
    finally:
        steps.nonneg_qp = batched

    gap = max(float(np.max((_objective(m, b, batched(m, b, s)) - _objective(m, b, anchor(m, b)))
                           / np.maximum(np.abs(_objective(m, b, anchor(m, b))), 1e-300)))
              for m, b, s in calls)
    per_call = {"batched": _per_call(batched, calls, repeats),
                "nnls_each": _per_call(anchor, calls, repeats)}
    whole = {"batched": [], "nnls_each": []}
    for _ in range(repeats):
        for name, solver in (("batched", batched), ("nnls_each", anchor)):
            steps.nonneg_qp = solver
            try:
                start = time.perf_counter()
                sparse.identify_sparse(part, features, gaussian, 3, ridge=ridge,
                                       random_state=seed)
                whole[name].append(time.perf_counter() - start)
            finally:
                steps.nonneg_qp = batched
    whole = {name: statistics.median(times) for name, times in whole.items()}
    return {"seed": seed, "calls": len(calls), "problems_per_call": int(len(calls[0][1])),
            "seconds_per_call": per_call,
            "per_call_ratio": per_call["batched"] / per_call["nnls_each"],
            "worst_relative_objective_gap": gap,
            "identify_sparse_seconds": whole,
            "identify_sparse_ratio": whole["batched"] / whole["nnls_each"]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_nonneg.json")
    parser.add_argument("--seeds", default="0,1")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    out = {"python": sys.version.split()[0], "machine": platform.machine(), "seeds": []}
    with one_blas_thread():
        for seed in (int(s) for s in args.seeds.split(",")):
            row = run_seed(seed, args.repeats)
            out["seeds"].append(row)
            print(f"seed {seed}: {row['calls']} calls of {row['problems_per_call']} problems; "
                  f"per call {row['seconds_per_call']['batched'] * 1e3:.2f} ms against "
                  f"{row['seconds_per_call']['nnls_each'] * 1e3:.2f} ms "
                  f"({row['per_call_ratio']:.3f}); identify_sparse "
                  f"{row['identify_sparse_seconds']['batched']:.2f} s against "
                  f"{row['identify_sparse_seconds']['nnls_each']:.2f} s "
                  f"({row['identify_sparse_ratio']:.3f}); worst objective gap "
                  f"{row['worst_relative_objective_gap']:.1e}", flush=True)
    with open(args.out, "w") as handle:
        json.dump(out, handle, indent=1)


if __name__ == "__main__":
    main()
