"""Summaries and paired ratios of error samples (eval.stats)."""

import numpy as np
import pytest

from ifc_bench.eval.stats import paired_ratio, summarize


def test_paired_ratio_of_a_method_with_itself_is_exactly_one():
    errors = np.random.default_rng(0).exponential(size=50)
    r = paired_ratio(errors, errors)
    assert r["ratio"] == 1.0 and r["ci95"] == [1.0, 1.0] and r["n"] == 50


def test_paired_ratio_pairs_the_samples():
    rng = np.random.default_rng(1)
    hard = rng.exponential(size=200) * 10            # tasks differ far more than methods do
    paired = paired_ratio(0.5 * hard, hard)
    assert paired["ratio"] == pytest.approx(0.5)
    assert paired["ci95"][1] - paired["ci95"][0] < 1e-9
    unpaired = paired_ratio(0.5 * hard, rng.permutation(hard))
    assert unpaired["ci95"][1] - unpaired["ci95"][0] > 0.1
    assert summarize(hard, "x")["x_mean"] == pytest.approx(hard.mean())


def test_paired_ratio_refuses_unpaired_shapes_and_marks_non_finite():
    with pytest.raises(ValueError, match="denominator: expected"):
        paired_ratio(np.ones(3), np.ones(4))
    assert paired_ratio(np.array([1.0, np.inf]), np.ones(2))["ratio"] is None
