"""The demonstrator's default dictionary, re-exported from ``ifc.primitives`` (its home since the
env draws its default tasks from it too; ``envs`` may not import ``eval``)."""

from __future__ import annotations

from ifc_bench.ifc.primitives import (MIXTURE_SIZES, MIXTURE_WEIGHTS, PRIMITIVES, default_dictionary,
                            sample_mixtures)

__all__ = ["PRIMITIVES", "MIXTURE_SIZES", "MIXTURE_WEIGHTS", "default_dictionary",
           "sample_mixtures"]
