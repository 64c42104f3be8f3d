"""The online section on a training set with a demonstration that has no usable transition."""

import dataclasses

import numpy as np

from ifc_bench.eval.beyond.online import run_online, summary
from ifc_bench.eval.config import QUICK, Config
from ifc_bench.eval.pipeline import record


def test_online_leaves_out_a_demonstration_held_at_the_wall_and_says_so():
    # The default run's training set has 3 such demonstrations (a start against the box's
    # wall, pushed into it throughout); partial_fit refuses them, and `beyond` ended in a
    # traceback there.
    config = Config(seed=0, **QUICK)
    dataset = record(config)
    limit = dataset.limit.copy()
    limit[3] = True
    walled = dataclasses.replace(dataset, limit=limit)
    section = run_online(walled, config, batch_size=10, n_init=1, held_out=8, n_draws=1)
    assert section["n_unusable"] == 1 and section["draws"][0]["n_unusable"] == 1
    assert section["draws"][0]["rows"][-1]["n_seen"] == len(dataset) - 1
    assert section["held_out"] == {"n_stream": len(dataset) - 1 - 8, "n_held_out": 8}
    assert np.isfinite(section["solvers"]["moments"]["final_ratio_mean"])
    assert "1 demonstrations held at the box's wall throughout" in summary(section)
