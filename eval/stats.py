"""Summaries of error samples: mean, median, bootstrap 95% intervals, and paired ratios."""

from __future__ import annotations

import numpy as np
from scipy import stats as scipy_stats

__all__ = ["summarize", "paired_ratio", "t_interval"]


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


def paired_ratio(numerator, denominator, seed=0, n_boot=2000):
    """mean(numerator) / mean(denominator) of paired samples, with a paired bootstrap 95% CI.

    The two arrays hold one error per task (or trajectory) for two methods; each bootstrap
    draw resamples the pairs together. A non-finite sample makes the ratio None (JSON null).
    """
    numerator = np.asarray(numerator, dtype=float).reshape(-1)
    denominator = np.asarray(denominator, dtype=float).reshape(-1)
    if numerator.shape != denominator.shape or numerator.size == 0:
        raise ValueError(f"denominator: expected {numerator.shape} paired samples, got "
                         f"{denominator.shape}")
    if not (np.all(np.isfinite(numerator)) and np.all(np.isfinite(denominator))):
        return {"ratio": None, "ci95": [None, None], "n": int(numerator.size)}
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, numerator.size, (n_boot, numerator.size))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = numerator[rows].mean(axis=1) / denominator[rows].mean(axis=1)
        ratio = numerator.mean() / denominator.mean()
    return {"ratio": float(ratio), "ci95": [float(np.percentile(ratios, 2.5)),
                                            float(np.percentile(ratios, 97.5))],
            "n": int(numerator.size)}


def t_interval(values):
    """Mean and 95% t-interval of a few per-seed values: (mean, low, high); one value gives
    a zero-width interval."""
    values = np.asarray(values, dtype=float)
    mean = float(values.mean())
    if len(values) < 2:
        return mean, mean, mean
    half = float(scipy_stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1)
                 / np.sqrt(len(values)))
    return mean, mean - half, mean + half
