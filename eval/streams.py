"""Named random streams: which seed sequence feeds which draw, all in one place.

Every generator of the command is ``np.random.default_rng([seed, STREAM, *index])``: one
stream per purpose, so that adding a draw to one never shifts another. The observation-noise
streams take a level index; the experiments beyond the paper use their own offsets into
``TRAIN_NOISE``, apart from the main levels 0, 1, 2, ...
"""

from __future__ import annotations

import numpy as np

__all__ = ["RECORD", "PROTOCOL", "TRAIN_NOISE", "DEMO_NOISE", "VALIDATION", "MODEL_SELECTION",
           "REGRESSIONS", "IDENTIFIABILITY_LEVELS", "ONLINE_DRAWS", "INCREMENTAL_LEVELS",
           "generator"]

RECORD = 0
"""The training tasks' mixing coefficients and starts (``pipeline.record``)."""
PROTOCOL = 1
"""The evaluation tasks and starts of 4.1 and 4.2 (``paper.protocol``)."""
TRAIN_NOISE = 2
"""Observation noise on the training positions, per noise level (``observation.train_stats``)."""
DEMO_NOISE = 3
"""Observation noise on 4.2's one demonstration per task, per noise level."""
VALIDATION = 4
"""The training demonstrations held out to choose every method's hyperparameters."""
MODEL_SELECTION = 20
"""Model selection's noise and held-out split."""
REGRESSIONS = 50
"""The regressions experiment's noise and glitches, per condition."""

IDENTIFIABILITY_LEVELS = 10
"""Offset of the identifiability experiment's levels in ``TRAIN_NOISE``."""
ONLINE_DRAWS = 30
"""Offset of the online experiment's noise draws in ``TRAIN_NOISE``."""
INCREMENTAL_LEVELS = 40
"""Offset of the incremental-discovery experiment's levels in ``TRAIN_NOISE``."""


def generator(seed, stream, *index) -> np.random.Generator:
    """The generator of ``stream`` (one of the constants above) for ``seed`` and ``index``."""
    return np.random.default_rng([seed, stream, *index])
