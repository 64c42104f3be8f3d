"""Benchmark of the dictionary learners (issue targets of ifc/), written as JSON.

    python -m benchmarks.bench_learners --out bench_learners.json

Data: ideal first-order demonstrations (``ifc.first_order_rollout``) of the default
dictionary's mixed tasks, one start per task, T = 100, F = 25, K = 6. Every figure is a median
over repeats, with its anchor measured in the same run:

- one alternating iteration at N = 200 and N = 20,000 (targets 1 ms and 50 ms);
- a full fit to tolerance at N = 200 (target 0.5 s), against the naive way: the full Φ_i kept
  and multiplied every iteration, with D-steps by gradient (eq. 7);
- iterations and time to reach a loss within 1% of the best of several restarts of the K-atom
  fit (``overparam=0``, the fit before the continuation);
- the loss floor (issue 10, item 3): for 10 seeds, the final relative loss L/‖Y‖² of the
  default procedure (continuation K + 4 → K from the flat start; it draws nothing from its
  seed), of the continuation from random atoms, and of the old procedure (K atoms alone,
  ``overparam=0``, with eval/config.py's 4 restarts). A fit reached the floor when within 1%
  of the lowest loss of any fit in the run, plus ``ROUNDING``: these data's floor, ~6e-15, is
  the rounding of eq. 5 from sufficient statistics, where 1% means nothing. Target: >= 9 of
  10 seeds of the default;
- the default fit's time at N = 200 and N = 20,000 (targets 1 s and 20 s), beside the old
  K-atom alternating fit (``overparam=0``, one start) in the same run.

Everything runs with BLAS on one thread, as every ``ifc-bench`` command fits
(``eval.blas.one_blas_thread``): numpy's and scipy's own thread pools otherwise hand work to
each other at a cost of milliseconds per call on these small systems.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time

import numpy as np

from ifc_bench.ifc import RBFFeatures, demo_stats, first_order_rollout, mix
from ifc_bench.ifc.dictionary import DictionaryLearner
from ifc_bench.ifc.steps import AStep, PackedGram, a_step, d_step_exact, lm_step

from ifc_bench.eval.blas import one_blas_thread
from ifc_bench.eval.primitives import default_dictionary, sample_mixtures

from .timing import median_time

LAM, DT, T, K = 1.0, 0.02, 100, 6
ROUNDING = 1e-13
"""Relative losses this far apart are equal: the issue's floor, 100× the ~1e-15 rounding."""


def _data(n, seed=0):
    rng = np.random.default_rng(seed)
    features = RBFFeatures()
    coefficients = sample_mixtures(rng, n)
    positions, mask = first_order_rollout(features, mix(default_dictionary(features), coefficients),
                                          rng.uniform(0, 1, (n, 2)), T, dt=DT, lam=LAM)
    return features, positions, mask


def iteration_times(n, repeats):
    """Median seconds of one alternating iteration (D-step + A-step), projected and exact."""
    features, positions, mask = _data(n)
    stats = demo_stats(None, features, LAM, positions=positions, mask=mask, dt=DT)
    packed = PackedGram(stats)
    d0 = np.linalg.qr(np.random.default_rng(1).standard_normal((25, K)))[0]
    a0 = AStep(stats, d0, 1e-9)

    def projected():
        lm_step(packed, stats, d0, a0, 1e-3, ridge=1e-9, positive=False, l1=0.0)

    def exact():
        a_step(stats, d_step_exact(packed, a0.coefficients), 1e-9)
    projected(), exact()
    return {"n_demos": n, "projected_s": median_time(projected, repeats),
            "exact_s": median_time(exact, repeats)}


def _naive_fit(phis, ys, d, max_iter, time_budget, target):
    """The naive alternating fit: full Φ_i, per-demonstration least squares, eq. 7 steps."""
    start = time.perf_counter()
    history = []
    for it in range(max_iter):
        pd = phis @ d                                                     # (N, M, K)
        a = np.stack([np.linalg.lstsq(p, y, rcond=None)[0] for p, y in zip(pd, ys)])
        resid = ys - np.einsum("nmk,nk->nm", pd, a)
        history.append(float(np.sum(resid**2)))
        if history[-1] <= target or time.perf_counter() - start > time_budget:
            break
        # Eq. 7 with step 1/L, L bounded by 2 Σ ‖a_i‖² ‖Φ_i‖²_2.
        lip = 2 * np.sum(np.sum(a**2, axis=1) * np.linalg.norm(phis, ord=2, axis=(1, 2))**2)
        for _ in range(10):
            resid = ys - np.einsum("nmf,fk,nk->nm", phis, d, a)
            grad = -2 * np.einsum("nmf,nm,nk->fk", phis, resid, a)
            d = d - grad / lip
    return {"iterations": it + 1, "seconds": time.perf_counter() - start,
            "final_loss": history[-1], "reached_target": history[-1] <= target}


def fits(n, restarts, repeats, naive_budget):
    """Fit to tolerance, restarts, and the naive fit at paper scale."""
    features, positions, mask = _data(n)
    stats = demo_stats(None, features, LAM, positions=positions, mask=mask, dt=DT)

    def fit(**kw):
        return DictionaryLearner(features, K, lam=LAM, ridge=1e-9, **kw).fit(stats)
    runs = []
    for seed in range(restarts):
        start = time.perf_counter()
        model = fit(init="flat" if seed == 0 else "random", random_state=seed, overparam=0)
        runs.append({"init": "flat" if seed == 0 else "random", "seed": seed,
                     "seconds": time.perf_counter() - start, "n_iter": model.n_iter_,
                     "loss": model.loss_, "history": model.loss_history_})
    best = min(r["loss"] for r in runs)
    for r in runs:
        hist = np.array(r.pop("history"))
        within = np.flatnonzero(hist <= 1.01 * best + 1e-12 * stats.yy.sum())
        r["iterations_to_1pct_of_best"] = int(within[0]) if within.size else None
    default_fit_s = median_time(lambda: fit(), repeats)
    exact = fit(d_step="exact", max_iter=5000)
    # The naive way: Φ_i (N, T·S, F) kept in full and multiplied every iteration.
    keep = ~mask
    jac = features.jacobian(positions[:, :-1]) * keep[..., None, None]
    phis = -LAM * np.swapaxes(jac, 2, 3).reshape(n, -1, 25)
    ys = ((positions[:, 1:] - positions[:, :-1]) / DT * keep[..., None]).reshape(n, -1)
    naive = _naive_fit(phis, ys, np.linalg.qr(np.random.default_rng(1).standard_normal((25, K)))[0],
                       max_iter=100000, time_budget=naive_budget, target=1.01 * best)
    return {"n_demos": n, "yy": float(stats.yy.sum()), "best_loss": best, "restarts": runs,
            "default_fit_median_s": default_fit_s,
            "exact_als": {"n_iter": exact.n_iter_, "loss": exact.loss_},
            "naive": naive}


def floor_seeds(n, seeds):
    """Per seed, the relative loss of the default, random-start and old procedures."""
    features, positions, mask = _data(n)
    stats = demo_stats(None, features, LAM, positions=positions, mask=mask, dt=DT)
    yy = float(stats.yy.sum())
    procedures = {"default": {}, "continuation_random_start": {"init": "random"},
                  "old_n_init_4": {"overparam": 0, "n_init": 4}}
    rows = []
    for seed in range(seeds):
        row = {"seed": seed}
        for name, params in procedures.items():
            start = time.perf_counter()
            model = DictionaryLearner(features, K, lam=LAM, ridge=1e-9, random_state=seed,
                                      **params).fit(stats)
            row[name] = {"relative_loss": model.loss_ / yy, "n_iter": model.n_iter_,
                         "seconds": time.perf_counter() - start}
        rows.append(row)
    best = min(r[name]["relative_loss"] for r in rows for name in procedures)
    summary = {}
    for name in procedures:
        for r in rows:
            r[name]["reached_floor"] = r[name]["relative_loss"] <= 1.01 * best + ROUNDING
        summary[name] = {"reached_floor": sum(r[name]["reached_floor"] for r in rows),
                         "of": seeds,
                         "median_s": float(np.median([r[name]["seconds"] for r in rows]))}
    return {"best_relative_loss": best, "summary": summary, "seeds": rows,
            "target": ">= 9 of 10 seeds of the default reach the floor"}


def fit_times(n, repeats):
    """Median seconds of the default fit and of the old K-atom fit (one start), same data."""
    features, positions, mask = _data(n)
    stats = demo_stats(None, features, LAM, positions=positions, mask=mask, dt=DT)
    yy = float(stats.yy.sum())
    out = {"n_demos": n, "repeats": repeats}
    for name, params in (("default", {}), ("old", {"overparam": 0})):
        models = []

        def fit():
            models.append(DictionaryLearner(features, K, lam=LAM, ridge=1e-9,
                                            **params).fit(stats))
        out[f"{name}_median_s"] = median_time(fit, repeats)
        out[f"{name}_relative_loss"] = models[-1].loss_ / yy
        out[f"{name}_n_iter"] = models[-1].n_iter_
    out["ratio_old_over_default"] = out["old_median_s"] / out["default_median_s"]
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench_learners.json")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--naive-budget", type=float, default=60.0,
                        help="seconds the naive fit may run (default 60)")
    parser.add_argument("--large-repeats", type=int, default=3,
                        help="repeats of the N = 20,000 fits (default 3)")
    args = parser.parse_args(argv)
    with one_blas_thread():
        floor = floor_seeds(200, 10)
        time_small = {**fit_times(200, args.repeats), "target_s": 1.0}
        time_large = {**fit_times(20_000, args.large_repeats), "target_s": 20.0}
        small = iteration_times(200, args.repeats * 5)
        large = iteration_times(20_000, args.repeats)
        fit = fits(200, restarts=6, repeats=args.repeats, naive_budget=args.naive_budget)
    naive = fit["naive"]
    result = {
        "machine": {"python": platform.python_version(), "numpy": np.__version__,
                    "processor": platform.processor() or platform.machine(),
                    "blas_threads": 1},
        "iteration_n200": {**small, "target_s": 1e-3},
        "iteration_n20000": {**large, "target_s": 50e-3},
        "fit_n200": {"ours_median_s": fit["default_fit_median_s"], "target_s": 0.5,
                     "naive_s": naive["seconds"], "naive_reached_target": naive["reached_target"],
                     "naive_final_loss": naive["final_loss"], "best_loss": fit["best_loss"],
                     "ratio_naive_over_ours": naive["seconds"] / fit["default_fit_median_s"]},
        "restarts_n200": fit["restarts"],
        "exact_als_n200": fit["exact_als"],
        "floor_n200": floor,
        "fit_time_n200": time_small,
        "fit_time_n20000": time_large,
    }
    with open(args.out, "w") as f:
        json.dump(result, f, indent=2)
    print(f"{'figure':34} {'ours':>12} {'anchor/target':>14} ratio")
    rows = [("iteration N=200, projected (s)", small["projected_s"], 1e-3),
            ("iteration N=200, exact ALS (s)", small["exact_s"], 1e-3),
            ("iteration N=20000, projected (s)", large["projected_s"], 50e-3),
            ("iteration N=20000, exact ALS (s)", large["exact_s"], 50e-3),
            ("fit N=200 to tolerance (s)", fit["default_fit_median_s"], 0.5),
            ("naive fit N=200 (s)" + ("" if naive["reached_target"] else ", not converged"),
             naive["seconds"], fit["default_fit_median_s"])]
    for name, ours, anchor in rows:
        print(f"{name:34} {ours:12.4g} {anchor:14.4g} {ours / anchor:.3g}")
    for t in (time_small, time_large):
        print(f"fit N={t['n_demos']}: default {t['default_median_s']:.3g} s "
              f"(target {t['target_s']:g} s, loss {t['default_relative_loss']:.2e}), old "
              f"{t['old_median_s']:.3g} s (loss {t['old_relative_loss']:.2e}), "
              f"old/default {t['ratio_old_over_default']:.3g}")
    for name, s in floor["summary"].items():
        print(f"floor N=200 {name}: {s['reached_floor']}/{s['of']} seeds, "
              f"median {s['median_s']:.3g} s")
    for r in fit["restarts"]:
        print(f"  restart {r['init']:6} seed {r['seed']}: loss {r['loss']:.3e}, "
              f"{r['n_iter']} iterations, {r['seconds']:.3f} s, "
              f"within 1% of best after {r['iterations_to_1pct_of_best']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
