"""The count check every envs module shares (an int >= a minimum); λ's is ``ifc.validation``'s."""

from __future__ import annotations

__all__ = ["check_count"]


def check_count(value, name: str, minimum: int = 1, *, expected: str | None = None) -> int:
    """value as an int >= minimum (bools refused), else ValueError naming it.

    The message reads "{name}: expected {expected}, got {value!r}", ``expected`` being by
    default "an int >= {minimum}".
    """
    if isinstance(value, bool) or int(value) != value or value < minimum:
        expected = f"an int >= {minimum}" if expected is None else expected
        raise ValueError(f"{name}: expected {expected}, got {value!r}")
    return int(value)

