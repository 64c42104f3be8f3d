"""Linear solves the learners share: symmetric PSD systems and batches of small systems."""

from __future__ import annotations

import numpy as np

__all__ = ["solve_psd", "batched_solve"]


def solve_psd(matrix, rhs):
    """Solve a symmetric positive (semi)definite system; least squares if it is singular."""
    try:
        return np.linalg.solve(matrix, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(matrix, rhs, rcond=None)[0]


def batched_solve(system, rhs):
    """Solve N small K×K systems, (N, K, K) and (N, K) → (N, K); singular ones by least squares."""
    try:
        return np.linalg.solve(system, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.stack([solve_psd(s, r) for s, r in zip(system, rhs)])
