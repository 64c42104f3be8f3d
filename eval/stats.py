"""Summaries of error samples: mean, median and a bootstrap 95% confidence interval."""

from __future__ import annotations

import numpy as np

__all__ = ["summarize"]


def summarize(errors, prefix, seed=0, n_boot=2000):
    """``{prefix}_mean``, ``_median``, ``_ci95`` (of the mean, percentile bootstrap), ``n``.

    Non-finite errors are counted in ``{prefix}_n_nonfinite`` and make the mean inf; they are
    never dropped silently.
    """
    errors = np.asarray(errors, dtype=float).reshape(-1)
    if errors.size == 0:
        raise ValueError(f"errors: expected at least one sample for {prefix}, got none")
    finite = np.isfinite(errors)
    out = {f"{prefix}_n_nonfinite": int((~finite).sum())}
    if not finite.all():
        out.update({f"{prefix}_mean": float("inf"),
                    f"{prefix}_median": float(np.median(np.where(finite, errors, np.inf))),
                    f"{prefix}_ci95": [float("nan"), float("nan")]})
        return out
    rng = np.random.default_rng(seed)
    means = errors[rng.integers(0, errors.size, (n_boot, errors.size))].mean(axis=1)
    out.update({f"{prefix}_mean": float(errors.mean()),
                f"{prefix}_median": float(np.median(errors)),
                f"{prefix}_ci95": [float(np.percentile(means, 2.5)),
                                   float(np.percentile(means, 97.5))]})
    return out
