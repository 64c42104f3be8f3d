"""Gaussian radial-basis features on a box (paper, section 4).

φ_f(q) = 1/(2πσ) · exp(−‖q − μ_f‖² / (2σ²)), with the centres μ_f on a regular grid.
The Jacobian J(q) has one row per feature: J_f(q) = ∇_q φ_f(q) = −φ_f(q) (q − μ_f) / σ².
"""

from __future__ import annotations

import numpy as np

__all__ = ["RBFFeatures"]


class RBFFeatures:
    """A regular grid of Gaussian radial basis functions over a box.

    Parameters
    ----------
    grid : tuple of int, length S
        Number of centres along each state dimension. Default (5, 5): F = 25.
    sigma : float
        Width of every Gaussian, in state units. Must be > 0. Default 0.25, the grid spacing.
    low, high : array-like of shape (S,)
        Corners of the box the centres span. Default [0, 1]².

    Attributes
    ----------
    centers : ndarray of shape (F, S)
        The centres μ_f, the last state dimension varying fastest.
    n_features : int
        F, the product of ``grid``.
    n_states : int
        S, the state dimension.
    """

    def __init__(self, grid=(5, 5), sigma=0.25, low=(0.0, 0.0), high=(1.0, 1.0)):
        grid = tuple(int(g) for g in np.atleast_1d(grid))
        low = np.asarray(low, dtype=float).reshape(-1)
        high = np.asarray(high, dtype=float).reshape(-1)
        if not len(grid) or any(g < 1 for g in grid):
            raise ValueError(f"grid: expected a non-empty tuple of positive ints, got {grid}")
        if low.shape != (len(grid),) or high.shape != (len(grid),):
            raise ValueError(
                f"low, high: expected shape ({len(grid)},) to match grid, "
                f"got {low.shape} and {high.shape}"
            )
        if not np.all(high > low):
            raise ValueError(f"high: expected high > low elementwise, got low={low}, high={high}")
        sigma = float(sigma)
        if not np.isfinite(sigma) or sigma <= 0:
            raise ValueError(f"sigma: expected a finite value > 0, got {sigma}")
        self.grid = grid
        self.sigma = sigma
        self.low = low
        self.high = high
        axes = [np.linspace(lo, hi, g) if g > 1 else np.array([(lo + hi) / 2])
                for lo, hi, g in zip(low, high, grid)]
        mesh = np.meshgrid(*axes, indexing="ij")
        self.centers = np.stack([m.reshape(-1) for m in mesh], axis=-1)
        self.n_features, self.n_states = self.centers.shape
        self._scale = 1.0 / (2.0 * np.pi * sigma)

    def __repr__(self):
        low, high = (tuple(float(v) for v in corner) for corner in (self.low, self.high))
        return f"RBFFeatures(grid={self.grid}, sigma={self.sigma}, low={low}, high={high})"

    def roughness(self):
        """The grid's thin-plate roughness R, shape (F, F).

        βᵀRβ sums, over the grid, the squared second differences of the weights β along each
        axis and twice their squared mixed differences, in grid steps (a discrete
        ∫ f_xx² + 2 f_xy² + f_yy²). Its null space holds the affine functions of the centres.
        """
        eye = [np.eye(g) for g in self.grid]
        second = [np.diff(np.eye(g), 2, axis=0) for g in self.grid]    # (g − 2, g)
        first = [np.diff(np.eye(g), 1, axis=0) for g in self.grid]     # (g − 1, g)

        def along(ops):
            out = np.ones((1, 1))
            for op in ops:
                out = np.kron(out, op)
            return out

        terms = []
        for a in range(len(self.grid)):
            terms.append(along([second[i] if i == a else eye[i] for i in range(len(eye))]))
            for b in range(a + 1, len(self.grid)):
                terms.append(np.sqrt(2) * along(
                    [first[i] if i in (a, b) else eye[i] for i in range(len(eye))]))
        return sum(t.T @ t for t in terms)

    def _check(self, q):
        q = np.asarray(q, dtype=float)
        if q.ndim < 1 or q.shape[-1] != self.n_states:
            raise ValueError(
                f"q: expected shape (..., {self.n_states}), got {q.shape}")
        return q

    def phi(self, q):
        """Feature vector φ(q): shape (..., S) → (..., F)."""
        q = self._check(q)
        return self._phi_of(q[..., None, :] - self.centers)

    def _phi_of(self, diff):
        return self._scale * np.exp(-0.5 * np.einsum("...fs,...fs->...f", diff, diff)
                                    / self.sigma**2)

    def jacobian(self, q):
        """Jacobian J(q) of φ, rows are ∇φ_f: shape (..., S) → (..., F, S) (eq. 1)."""
        return self.phi_and_jacobian(q)[1]

    def phi_and_jacobian(self, q):
        """Both φ(q) (..., F) and J(q) (..., F, S), sharing one exponential."""
        q = self._check(q)
        diff = q[..., None, :] - self.centers
        phi = self._phi_of(diff)
        return phi, -phi[..., None] * diff / self.sigma**2
