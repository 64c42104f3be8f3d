"""Regression data of a demonstration (section 3.2, eq. 2) and its sufficient statistics.

For a trajectory q_0..q_T sampled every δt, each transition t gives the finite-difference
velocity y_{t+1} = (q_{t+1} − q_t)/δt and the regressor block Φ_t = −λ J(q_t)ᵀ (S×F), so that
Y = Φ β (eq. 2). Transitions marked in the mask are dropped. Every learner works on the
sufficient statistics G = ΦᵀΦ (F×F), h = ΦᵀY (F), YᵀY and the sample count, so its cost per
iteration does not depend on the trajectories' length.

A real body does not move at the commanded velocity at once. With ``response`` = (h_0, ...,
h_m), the taps of a linear actuator's discrete response, the velocity realized over transition
t is y_t = Σ_k h_k u_{t−k} (commands before the first are 0: the body starts at rest), and Φ_t
becomes Σ_k h_k (−λ J(q_{t−k})ᵀ). A transition whose m predecessors include a masked one is
dropped as well. The default (1,) is the paper's first-order agent.

Observation noise on the recorded positions does not enter Y as white noise: with q̃_t =
q_t + n_t, n_t ~ N(0, σ_q²) white, the finite difference carries (n_{t+1} − n_t)/δt, of
variance 2σ_q²/δt² and covariance −σ_q²/δt² between consecutive transitions (lag-1
correlation −½), independent per state coordinate. ``position_noise`` = r models the velocity
errors of consecutive kept transitions as σ²(I + r·K), K tridiagonal with 2 on the diagonal and
−1 beside it (a dropped transition breaks the chain), r = (σ_q/δt)²/σ² the position noise
relative to white velocity noise σ² (the model's own error). The statistics then are the
generalized least-squares ones, G = ΦᵀC⁻¹Φ, h = ΦᵀC⁻¹Y, YᵀC⁻¹Y with C = I + rK, solved per
demonstration and coordinate with a banded Cholesky factorization (O(T)). r = 0, the default,
is ordinary least squares. ``regression_data`` returns the ordinary (unwhitened) Y and Φ.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
from scipy.linalg import solveh_banded

from .features import RBFFeatures
from .trajectory import Trajectory, as_trajectories
from .validation import check_lam, check_nonneg, check_response

__all__ = ["regression_data", "DemoStats", "demo_stats", "as_demo_stats"]


def _apply_response(jac, keep, response):
    """Σ_k h_k J(q_{t−k}) along time, and the transitions that still count: (N, T, ...)."""
    if response.size == 1 and response[0] == 1.0:
        return jac, keep
    out = response[0] * jac
    valid = keep.copy()
    for k in range(1, response.size):
        out[:, k:] += response[k] * jac[:, :-k]
        valid[:, k:] &= keep[:, :-k]
    return out, valid


def _transitions(positions, dt, mask, n_states, index=None):
    """Validated (q_t, y_t, keep_t) of one trajectory: (T, S), (T, S), (T,)."""
    where = "" if index is None else f" (demonstration {index})"
    positions = np.asarray(positions, dtype=float)
    if positions.ndim != 2 or positions.shape[1] != n_states or positions.shape[0] < 2:
        raise ValueError(f"positions{where}: expected shape (T + 1, {n_states}) with T >= 1, "
                         f"got {positions.shape}")
    n_steps = positions.shape[0] - 1
    if mask is None:
        mask = np.zeros(n_steps, dtype=bool)
    mask = np.asarray(mask)
    if mask.shape != (n_steps,) or mask.dtype != bool:
        raise ValueError(f"mask{where}: expected bool of shape ({n_steps},), one entry per "
                         f"transition, got {mask.dtype} {mask.shape}")
    dt = float(dt)
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"dt: expected a finite value > 0, got {dt}")
    finite = np.all(np.isfinite(positions), axis=1)
    bad = ~(finite[:-1] & finite[1:]) & ~mask
    if np.any(bad):
        raise ValueError(f"positions{where}: non-finite values in transitions "
                         f"{np.flatnonzero(bad)[:10].tolist()} that the mask does not mark")
    keep = ~mask
    q = np.where(finite[:, None], positions, 0.0)
    return q[:-1], (q[1:] - q[:-1]) / dt, keep


def regression_data(trajectory: Trajectory, features: RBFFeatures, lam=1.0, response=(1.0,)):
    """Y and Φ of eq. 2 for one trajectory, masked transitions dropped.

    Returns
    -------
    Y : array of shape (S·M,)
        Stacked finite-difference velocities of the M kept transitions.
    Phi : array of shape (S·M, F)
        Stacked blocks −λ J(q_t)ᵀ.
    """
    lam = check_lam(lam)
    q, y, keep = _transitions(trajectory.positions, trajectory.dt, trajectory.mask,
                              features.n_states)
    jac, keep = _apply_response(features.jacobian(q)[None], keep[None],
                                check_response(response))
    jac, keep = jac[0][keep[0]], keep[0]                    # (M, F, S)
    phi = -lam * np.swapaxes(jac, 1, 2).reshape(-1, features.n_features)
    return y[keep].reshape(-1), phi


@dataclasses.dataclass(frozen=True)
class DemoStats:
    """Sufficient statistics of N demonstrations for the least-squares losses (eq. 5).

    ‖Y_i − Φ_i β‖² = yy_i − 2 h_iᵀ β + βᵀ G_i β.
    """

    gram: np.ndarray
    """G_i = Φ_iᵀ Φ_i, shape (N, F, F)."""

    moment: np.ndarray
    """h_i = Φ_iᵀ Y_i, shape (N, F)."""

    yy: np.ndarray
    """Y_iᵀ Y_i, shape (N,)."""

    n_samples: np.ndarray
    """Scalar samples kept in Y_i (S per kept transition), int, shape (N,)."""

    def __post_init__(self):
        gram = np.asarray(self.gram, dtype=float)
        if gram.ndim != 3 or gram.shape[1] != gram.shape[2]:
            raise ValueError(f"gram: expected shape (N, F, F), got {gram.shape}")
        n, f = gram.shape[:2]
        for name, shape in (("moment", (n, f)), ("yy", (n,)), ("n_samples", (n,))):
            value = np.asarray(getattr(self, name))
            if value.shape != shape:
                raise ValueError(f"{name}: expected shape {shape} to match gram {gram.shape}, "
                                 f"got {value.shape}")
        for name in ("gram", "moment", "yy"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"{name}: expected finite values, got non-finite entries")
        object.__setattr__(self, "gram", gram)
        object.__setattr__(self, "moment", np.asarray(self.moment, dtype=float))
        object.__setattr__(self, "yy", np.asarray(self.yy, dtype=float))
        object.__setattr__(self, "n_samples", np.asarray(self.n_samples, dtype=np.int64))

    def __len__(self):
        return self.gram.shape[0]

    @property
    def n_features(self):
        """F."""
        return self.gram.shape[1]

    def __getitem__(self, index):
        """The statistics of a subset of demonstrations (an index array or slice)."""
        index = np.arange(len(self))[index]
        index = np.atleast_1d(index)
        return DemoStats(self.gram[index], self.moment[index], self.yy[index],
                         self.n_samples[index])

    @classmethod
    def concatenate(cls, parts: Sequence[DemoStats]) -> DemoStats:
        """Stack the demonstrations of several DemoStats."""
        return cls(*(np.concatenate([getattr(p, f.name) for p in parts])
                     for f in dataclasses.fields(cls)))

    def relative_ridge(self, rel):
        """An absolute ridge: ``rel`` times the Gram matrices' mean diagonal, mean tr G_i / F."""
        return rel * float(np.trace(self.gram, axis1=1, axis2=2).mean()) / self.n_features

    def with_roughness(self, features: RBFFeatures, penalty):
        """Statistics whose losses carry penalty·βᵀRβ: G_i + penalty·R, R the roughness."""
        if not penalty:
            return self
        return DemoStats(self.gram + penalty * features.roughness(), self.moment, self.yy,
                         self.n_samples)


def demo_stats(trajectories: Sequence[Trajectory], features: RBFFeatures, lam=1.0,
               positions=None, mask=None, dt=None, response=(1.0,),
               name="trajectories", position_noise=0.0) -> DemoStats:
    """Sufficient statistics of each demonstration (eq. 2, then ΦᵀΦ, ΦᵀY, YᵀY).

    Either ``trajectories`` (a sequence of Trajectory), or ``trajectories=None`` with the
    batched arrays ``positions`` (N, T + 1, S), ``mask`` (N, T) and ``dt``. ``response``: the
    actuator's velocity-response taps (module docstring); default the first-order agent.
    ``name`` is the argument that errors name. ``position_noise`` (r >= 0): the generalized
    least-squares statistics of differenced position noise (module docstring); 0 is ordinary
    least squares.
    """
    lam = check_lam(lam)
    response = check_response(response)
    position_noise = check_nonneg(position_noise, "position_noise")
    if trajectories is not None:
        trajectories = as_trajectories(trajectories, name)
        return DemoStats.concatenate([
            _batched_stats(t.positions[None], t.mask[None], t.dt, features, lam, response, i,
                           position_noise)
            for i, t in enumerate(trajectories)])
    if positions is None or mask is None or dt is None:
        raise ValueError("demo_stats: expected trajectories, or positions, mask and dt")
    positions = np.asarray(positions, dtype=float)
    mask = np.asarray(mask)
    if positions.ndim != 3 or mask.shape != positions.shape[:1] + (positions.shape[1] - 1,):
        raise ValueError(f"positions, mask: expected shapes (N, T + 1, S) and (N, T), "
                         f"got {positions.shape} and {mask.shape}")
    return _batched_stats(positions, mask, dt, features, lam, response,
                          position_noise=position_noise)


def as_demo_stats(demonstrations, features: RBFFeatures, lam) -> DemoStats:
    """DemoStats of ``demonstrations``: a DemoStats, a Trajectory, or a sequence of them."""
    if isinstance(demonstrations, DemoStats):
        if demonstrations.n_features != features.n_features:
            raise ValueError(f"demonstrations: expected statistics of {features.n_features} "
                             f"features, got {demonstrations.n_features}")
        return demonstrations
    lam = check_lam(lam)                    # before the demonstrations, as demo_stats does
    if demonstrations is None:
        raise ValueError("demonstrations: expected a Trajectory, a sequence of Trajectory or "
                         "a DemoStats, got None")
    return demo_stats(as_trajectories(demonstrations, expected="a Trajectory, a sequence of "
                                      "Trajectory or a DemoStats"), features, lam,
                      name="demonstrations")


def _differenced_noise_solve(keep, rhs, ratio):
    """C_i⁻¹ rhs_i per demonstration, C = I + ratio·K on its kept transitions (module
    docstring): keep (N, T) bool, rhs (N, T, R) zero on dropped rows → (N, T, R)."""
    n, t = keep.shape
    bands = np.zeros((n, 2, t))                              # upper form of solveh_banded
    bands[:, 1] = 1.0 + 2.0 * ratio * keep
    bands[:, 0, 1:] = -ratio * (keep[:, 1:] & keep[:, :-1])
    solved = np.empty_like(rhs)              # one array: a list of blocks and its stack were two
    for i in range(n):
        solved[i] = solveh_banded(bands[i], rhs[i])
    return solved


def _batched_stats(positions, mask, dt, features, lam, response, offset=0, position_noise=0.0):
    """DemoStats of equal-length trajectories: (N, T + 1, S), (N, T)."""
    n, s = positions.shape[0], features.n_states
    qs, ys, keeps = zip(*(_transitions(positions[i], dt, mask[i], s, index=offset + i)
                          for i in range(n)))
    q, y, keep = np.stack(qs), np.stack(ys), np.stack(keeps)
    jac, keep = _apply_response(features.jacobian(q), keep, response)
    w = keep[..., None].astype(float)
    jac = jac * w[..., None]                                # (N, T, F, S), dropped rows zero
    phi = -lam * np.swapaxes(jac, 2, 3).reshape(n, -1, features.n_features)   # (N, T·S, F)
    yv = (y * w).reshape(n, -1)                             # (N, T·S)
    if position_noise:
        # C⁻¹ acts along time, coordinate by coordinate: rows of phi and yv are (t, s).
        t_steps = keep.shape[1]
        columns = np.concatenate([phi.reshape(n, t_steps, s * features.n_features),
                                  yv.reshape(n, t_steps, s)], axis=2)
        solved = _differenced_noise_solve(keep, columns, position_noise)
        del columns                                          # freed before the Gram products
        wphi = solved[..., :-s].reshape(phi.shape)
        wy = solved[..., -s:].reshape(yv.shape)
    else:
        wphi, wy = phi, yv
    gram = np.matmul(np.swapaxes(phi, 1, 2), wphi)
    gram = (gram + np.swapaxes(gram, 1, 2)) / 2 if position_noise else gram
    moment = np.einsum("nmf,nm->nf", phi, wy)
    return DemoStats(gram, moment, np.einsum("nm,nm->n", yv, wy), s * keep.sum(axis=1))
