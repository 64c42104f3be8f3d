"""Issue 10's targets: the bounds on the full learner's paired ratios of 4.2, seed by seed.

A target holds on a seed when the upper end of its paired bootstrap 95% interval (4.2's
``ratios``) is at most the bound, and holds when it does on every seed. ``ifc-bench seeds``
(``beyond.seeds``) and ``ifc-bench sweep`` (``sweep.aggregate``) report them per level, so
the README's counts of seeds met come out of the command that ran them.
"""

from __future__ import annotations

from .protocol import STAND_STILL

__all__ = ["TARGETS", "targets"]

TARGETS = {
    0.0: {"full/oracle": ("policy_field", 1.25)},
    0.0005: {"full/flat_roughness": ("policy_field", 0.40),
             "full/behavior_cloning": ("policy_field", 0.30),
             "full/oracle": ("policy_field", 1.25),
             f"full/{STAND_STILL}": ("new_start_rel_l2", 0.30)},
    0.002: {"full/flat_roughness": ("policy_field", 0.65),
            "full/behavior_cloning": ("policy_field", 0.50),
            "full/oracle": ("policy_field", 1.25),
            f"full/{STAND_STILL}": ("new_start_rel_l2", 0.40)},
}
"""Noise level → paired ratio → (metric, the bound its interval's upper end must stay under)."""


def targets(noise, ratios):
    """Each target at noise level ``noise`` over seeds, from ``ratios``: one 4.2 ``ratios``
    dict per seed (pair → metric → {"ratio", "ci95"}, as results.json keeps them).

    Returns pair → {"metric", "bound", "ratio_per_seed", "upper_per_seed", "n_met",
    "met_on_every_seed"}, the per-seed lists in the order of ``ratios``; {} at a level without
    targets. A seed whose upper end is null (a non-finite error) does not meet its target.
    """
    out = {}
    for pair, (metric, bound) in TARGETS.get(noise, {}).items():
        uppers = [r[pair][metric]["ci95"][1] for r in ratios]
        met = [u is not None and u <= bound for u in uppers]
        out[pair] = {"metric": metric, "bound": bound,
                     "ratio_per_seed": [r[pair][metric]["ratio"] for r in ratios],
                     "upper_per_seed": uppers, "n_met": sum(met),
                     "met_on_every_seed": all(met)}
    return out
