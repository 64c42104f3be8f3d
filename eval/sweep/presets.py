"""The sweep's presets: named grids, the experiments beyond the paper that are sweeps."""

from __future__ import annotations

from ..beyond.robustness import robustness_grid

__all__ = ["PRESETS"]

PRESETS = {"robustness": robustness_grid}
"""Preset name → ``grid(config, quick, bodies)``: its cells around a base Config, on each
body. The headline comparison needs no preset: it is the plain sweep's defaults
(``ifc-bench sweep --seeds 0-9``)."""
