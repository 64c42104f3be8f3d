"""results.json's inner fields, every one the report and the figures read, checked at load.

``schema.load_results`` checks the top level and the config; ``check_results_fields`` walks
``FIELDS`` below it, so a file with a missing or mistyped leaf is refused with one
``DatasetError`` line ("FILE: FIELD: expected WHAT, got SEEN") before any figure or report
is written, not met as a KeyError halfway through. A new field the report reads needs its
row here.
"""

from __future__ import annotations

import math

from ..files import DatasetError
from ..schema import load_results
from .protocol import METHODS, PAIRS, STAND_STILL

__all__ = ["FIELDS", "check_results_fields", "load_report_results"]

NUMBER, MAYBE, INT, NUMBERS = "a finite number", "a finite number or null", "an int", "numbers"
"""Leaves: a JSON number; a number or null (a summary of non-finite errors); an int (not
bool); a non-empty list of numbers."""
PAIR = ("pair", MAYBE)
"""A 95% interval: a list of two numbers or nulls."""


def _summary(prefix):
    return {f"{prefix}_mean": MAYBE, f"{prefix}_median": MAYBE, f"{prefix}_ci95": PAIR}


_TRAJECTORIES = _summary("rel_l2") | _summary("disp_l2")
_RATIO = {"ratio": MAYBE, "ci95": PAIR}
_EXPERIMENT_4_1 = {"train": _TRAJECTORIES, "test": _TRAJECTORIES,
                   "atom_relative_error": NUMBERS, "dictionary": {"cosine": NUMBERS},
                   "first_order_model": {"train": _TRAJECTORIES, "test": _TRAJECTORIES,
                                         "atom_relative_error": NUMBERS}}
_EXPERIMENT_4_2 = {
    **{method: {"policy_field": _summary("field_error"), "same_start": _TRAJECTORIES,
                "new_start": _TRAJECTORIES} for method in (*METHODS, STAND_STILL)},
    "ratios": {f"{a}/{b}": {"policy_field": _RATIO, "new_start_rel_l2": _RATIO}
               for a, b in PAIRS},
    "hyperparameters": {method: ("values", NUMBER) for method in METHODS},
    "validation": {method: ("rows", {"params": ("values", NUMBER), "score": NUMBER})
                   for method in METHODS},
}
_EXPERIMENT_4_2["full"] = _EXPERIMENT_4_2["full"] | {"fit": {
    "n_iter": INT, "relative_loss": NUMBER,
    "dictionary": {"principal_angles_deg": NUMBERS,
                   "principal_angles_deg_policy_metric": NUMBERS}}}

FIELDS = {"levels": ("each", {"noise": NUMBER, "experiment_4_1": _EXPERIMENT_4_1,
                              "experiment_4_2": _EXPERIMENT_4_2})}
"""What each results.json field must hold, below the top level: a dict of keys (all
required), ``("each", spec)`` for every item of a list, ``("rows", spec)`` for a non-empty
list of items, ``("values", leaf)`` for an object of any keys, ``("pair", leaf)``, or a leaf."""

OPTIONAL = {"dataset": {"velocity_response": NUMBERS}}
"""Fields the report reads when present."""


def _show(value, limit=60):
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _fail(path, field, expected, value):
    return DatasetError(f"{path}: {field}: expected {expected}, got {_show(value)}")


def _leaf(path, field, spec, value):
    if spec == NUMBERS:
        if not isinstance(value, list) or not value:
            raise _fail(path, field, "a non-empty list of numbers", value)
        for i, item in enumerate(value):
            _leaf(path, f"{field}[{i}]", NUMBER, item)
        return
    if spec == MAYBE and value is None:
        return
    kinds = int if spec == INT else (int, float)
    if (isinstance(value, bool) or not isinstance(value, kinds)
            or (isinstance(value, float) and not math.isfinite(value))):
        raise _fail(path, field, spec, value)


def _check(path, field, spec, value):
    if isinstance(spec, dict):
        if not isinstance(value, dict):
            raise _fail(path, field, "a JSON object", value)
        for key, inner in spec.items():
            if key not in value:
                raise DatasetError(f"{path}: {field}.{key}: expected a value, got none "
                                   f"(the key is missing)")
            _check(path, f"{field}.{key}", inner, value[key])
    elif isinstance(spec, tuple):
        how, inner = spec
        if how in ("each", "rows", "pair"):
            if not isinstance(value, list) or (how == "rows" and not value) or (
                    how == "pair" and len(value) != 2):
                expected = {"each": "a list", "rows": "a non-empty list",
                            "pair": "a list of two"}[how]
                raise _fail(path, field, expected, value)
            for i, item in enumerate(value):
                _check(path, f"{field}[{i}]", inner, item)
        else:  # values
            if not isinstance(value, dict):
                raise _fail(path, field, "a JSON object", value)
            for key, item in value.items():
                _check(path, f"{field}.{key}", inner, item)
    else:
        _leaf(path, field, spec, value)


def check_results_fields(path, results):
    """Every field of ``FIELDS`` (and of ``OPTIONAL`` that is present) in ``results``."""
    for key, spec in FIELDS.items():
        _check(path, f"results.{key}", spec, results[key])
    for key, inner in OPTIONAL.items():
        for name, spec in inner.items():
            if name in results[key]:
                _check(path, f"results.{key}.{name}", spec, results[key][name])
    return results


def load_report_results(path):
    """``schema.load_results`` and then ``check_results_fields``: ``(results, config)``."""
    results, config = load_results(path)
    return check_results_fields(path, results), config
