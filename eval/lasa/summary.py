"""The leave-one-shape-out results across shapes: per-shape distributions and paired comparisons.

A shape's score on a metric is the mean over its 42 (seen, reproduced) pairs; each method's
distribution is over the held-out shapes, and two methods are compared shape by shape (how
many shapes each wins, the median ratio, Wilcoxon's signed-rank test).
"""

from __future__ import annotations

import numpy as np
from scipy.stats import wilcoxon

from .loso import METHODS, METRICS

__all__ = ["PAIRS", "per_shape", "distribution", "compare", "summarize"]

PAIRS = (("full", "flat"), ("full", "flat_roughness"), ("full", "behavior_cloning"),
         ("flat", "behavior_cloning"), ("full", "stand_still"))
"""The comparisons reported (first ÷ second)."""


def per_shape(rows, method, metric):
    """Each held-out shape's mean over its pairs: (n_shapes,)."""
    return np.array([np.mean(row["metrics"][method][metric]) for row in rows])


def distribution(values):
    """Mean, quartiles and extremes of per-shape values (a JSON-able dict)."""
    values = np.asarray(values, dtype=float)
    q = np.percentile(values, [0, 25, 50, 75, 100])
    return {"mean": float(values.mean()), "min": float(q[0]), "q25": float(q[1]),
            "median": float(q[2]), "q75": float(q[3]), "max": float(q[4])}


def compare(a, b):
    """Shape-by-shape comparison of per-shape values a and b (lower is better)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    diff = a - b
    p = float(wilcoxon(a, b).pvalue) if len(a) > 1 and np.any(diff != 0) else 1.0
    return {"first_better": int(np.sum(a < b)), "second_better": int(np.sum(a > b)),
            "n_shapes": len(a), "median_ratio": float(np.median(a / b)),
            "ratio_of_means": float(a.mean() / b.mean()), "wilcoxon_p": p}


def summarize(rows):
    """Per metric: each method's distribution over shapes and the ``PAIRS`` comparisons."""
    out = {}
    for metric in METRICS:
        values = {m: per_shape(rows, m, metric) for m in METHODS}
        out[metric] = {"per_shape": {m: v.tolist() for m, v in values.items()},
                       "distribution": {m: distribution(v) for m, v in values.items()},
                       "comparisons": {f"{a}/{b}": compare(values[a], values[b])
                                       for a, b in PAIRS}}
    return out
