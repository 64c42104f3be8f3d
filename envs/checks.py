"""Argument checks every envs module shares: a count (an int >= 1) and the gain λ of eq. 1."""

from __future__ import annotations

import math

__all__ = ["check_count", "check_lam"]


def check_count(value, name: str, minimum: int = 1, *, expected: str | None = None) -> int:
    """value as an int >= minimum (bools refused), else ValueError naming it.

    The message reads "{name}: expected {expected}, got {value!r}", ``expected`` being by
    default "an int >= {minimum}".
    """
    if isinstance(value, bool) or int(value) != value or value < minimum:
        expected = f"an int >= {minimum}" if expected is None else expected
        raise ValueError(f"{name}: expected {expected}, got {value!r}")
    return int(value)


def check_lam(lam) -> float:
    """λ of eq. 1 as a finite float > 0, else ValueError."""
    lam = float(lam)
    if not math.isfinite(lam) or lam <= 0:
        raise ValueError(f"lam: expected a finite value > 0, got {lam}")
    return lam
