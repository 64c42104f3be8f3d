"""Online dictionary learning: demonstrations arrive in batches (section 5; Mairal et al. 2010).

Three solvers keep a state whose size does not depend on the number of demonstrations seen,
and never revisit an old demonstration:

- ``"recursive"``: recursive Gauss–Newton on the loss with A eliminated, L(D, A*(D)), the
  batch learner's ``"projected"`` objective (after Ljung's recursive prediction-error
  methods). L depends on span(D) only, so D is written in a chart of the subspaces,
  D(X) = D₀ + N₀X, with D₀ (F, K) the first batch's flat subspace and N₀ (F, F−K) an
  orthonormal basis of its complement: X (F−K, K) has no gauge freedom left. Each batch
  b, once its update has moved X to X_b, is remembered as its Gauss–Newton quadratic there,
  L_b(X) ≈ L_b(X_b) − 2 r_bᵀ(x − x_b) + (x − x_b)ᵀ S_b (x − x_b), x = vec X, whose sums
  ΣS_b and Σ(r_b + S_b x_b) are the state, ((F−K)K)² + (F−K)K numbers. A new batch moves
  X by one Levenberg–Marquardt step on that sum plus its own exact L, its damping starting
  at ``damping`` and raised fivefold until the step lowers the objective (0.1 was chosen on
  two streams of 1,000 demonstrations recorded with seeds 7 and 11, not the benchmark's).
- ``"moments"`` keeps M = Σ_i β̂_i β̂_iᵀ (F×F), the second moment of each demonstration's
  ridge flat estimate β̂_i = (G_i + εI)⁻¹ h_i, and takes D to span M's K leading
  eigenvectors. On all the demonstrations this is the batch learner's flat initialization;
  it has no coefficients to go stale, but it is biased: a ridge estimate shrinks the
  features a demonstration does not excite.
- ``"surrogate"`` keeps Σ_i (a_i a_iᵀ) ⊗ G_i and Σ_i a_i ⊗ h_i, of sizes (F·K)² and F·K,
  the statistics of the exact D-step of eq. 5, and adds each batch's terms with the
  coefficients it infers for it, as online dictionary learning does. Coefficients inferred
  with an early dictionary stay in the sums, but before a batch is added the sums are
  scaled by (n_seen / (n_seen + n_batch))^forget (Mairal et al.'s β_t): 0 keeps every past
  term at full weight; larger values let the early demonstrations, coded with a poor
  dictionary, fade.
"""

from __future__ import annotations

import numpy as np

from .estimator import DictionaryEstimator
from .features import RBFFeatures
from .flat import flat_betas, flat_subspace
from .linalg import solve_psd
from .optimize import levenberg_marquardt
from .regression import as_demo_stats
from .steps import AStep, PackedGram, projected_system, unit_atoms
from .validation import (check_choice, check_is_fitted, check_n_components, check_nonneg,
                         check_positive, check_positive_int)

__all__ = ["OnlineDictionaryLearner"]

_STATE = {"recursive": ("gn_matrix_", "gn_vector_", "chart_", "coordinates_"),
          "moments": ("moments_", "gram_trace_"),
          "surrogate": ("quadratic_", "linear_")}


def _leading_eigenvectors(matrix, k):
    """The K leading eigenvectors of a symmetric matrix, as columns: (F, K)."""
    return np.linalg.eigh(matrix)[1][:, ::-1][:, :k]


class OnlineDictionaryLearner(DictionaryEstimator):
    """Learn D from demonstrations that arrive over time, in constant memory.

    Parameters
    ----------
    features : RBFFeatures
    n_components : int, default 6
        K, the number of primitive tasks.
    lam : float, default 1.0
        The policy gain λ of eq. 1.
    solver : {"recursive", "moments", "surrogate"}, default "recursive"
        See the module docstring. ``"recursive"`` and ``"moments"`` learn a subspace, so they
        take neither ``positive`` nor ``l1``; ``"surrogate"`` takes both.
    ridge, positive, l1 :
        The coefficients' penalties and constraint, as in ``DictionaryLearner``.
    flat_ridge : float > 0, default 1e-3
        ``"moments"``, and ``"recursive"``'s first chart: ε relative to the mean diagonal of
        the Gram matrices seen so far (the batch learner's flat initialization uses 1e-3).
    damping : float > 0, default 0.1
        ``"recursive"``: the first Levenberg–Marquardt damping, relative to the mean diagonal.
    inner_iter : int, default 10
        ``"surrogate"``: A-step / D-step alternations on each new batch.
    forget : float, default 2.0
        ``"surrogate"``: the past sums are scaled by (n_seen / (n_seen + n_batch))^forget.
    random_state : None, int or numpy.random.Generator
        ``"surrogate"``: used only when the first batch has fewer than K demonstrations
        (random atoms).

    Attributes
    ----------
    components_ : ndarray of shape (F, K)
        Unit atoms: with ``"recursive"``, the columns of D(X) scaled; with ``"moments"``, the
        new subspace's projection of the previous atoms, so that coefficients keep their
        meaning from batch to batch.
    chart_ : ndarray of shape (F, F)
        ``"recursive"``: [D₀ N₀], an orthonormal basis whose first K columns span D₀.
    coordinates_ : ndarray of shape (F−K, K)
        ``"recursive"``: X, with D = D₀ + N₀X.
    gn_matrix_ : ndarray of shape ((F−K)·K, (F−K)·K)
        ``"recursive"``: Σ_b S_b, the batches' Gauss–Newton matrices in the chart.
    gn_vector_ : ndarray of shape ((F−K)·K,)
        ``"recursive"``: Σ_b (r_b + S_b x_b).
    moments_ : ndarray of shape (F, F)
        ``"moments"``: Σ_i β̂_i β̂_iᵀ over the demonstrations seen.
    gram_trace_ : float
        ``"moments"``: Σ_i tr G_i, for the relative ``flat_ridge``.
    quadratic_ : ndarray of shape (F·K, F·K)
        ``"surrogate"``: the weighted Σ of (a_i a_iᵀ) ⊗ G_i over the demonstrations seen.
    linear_ : ndarray of shape (F·K,)
        ``"surrogate"``: the weighted Σ of a_i ⊗ h_i.
    n_seen_ : int
        Demonstrations seen so far.
    """

    def __init__(self, features: RBFFeatures, n_components=6, *, lam=1.0, solver="recursive",
                 ridge=0.0, positive=False, l1=0.0, flat_ridge=1e-3, damping=0.1,
                 inner_iter=10, forget=2.0, random_state=None):
        self.features = features
        self.n_components = n_components
        self.lam = lam
        self.solver = solver
        self.ridge = ridge
        self.positive = positive
        self.l1 = l1
        self.flat_ridge = flat_ridge
        self.damping = damping
        self.inner_iter = inner_iter
        self.forget = forget
        self.random_state = random_state

    def partial_fit(self, demonstrations):
        """Update D with a batch of demonstrations (Trajectory sequence or DemoStats).

        Every hyperparameter is checked, whichever solver uses it, so a bad value never waits
        silently for a change of solver. A demonstration with no usable sample (every
        transition masked) is refused, not counted as seen.
        """
        solver = check_choice(self.solver, "solver", tuple(_STATE))
        ridge = check_nonneg(self.ridge, "ridge")
        l1 = check_nonneg(self.l1, "l1")
        if solver != "surrogate" and (self.positive or l1):
            raise ValueError(f"solver: {solver!r} learns a subspace and takes neither positive "
                             f"nor l1 (got positive={self.positive!r}, l1={l1}); use "
                             f"solver='surrogate'")
        self._flat_ridge()
        check_positive(self.damping, "damping")
        check_positive_int(self.inner_iter, "inner_iter")
        check_nonneg(self.forget, "forget")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        empty = np.flatnonzero(stats.n_samples == 0)
        if empty.size:
            raise ValueError(f"demonstrations: demonstration {empty[0]} of the batch has no "
                             f"usable sample (every transition masked; {empty.size} of "
                             f"{len(stats)} such), expected at least one; drop it")
        f = stats.n_features
        k = check_n_components(self.n_components, f, f)
        if hasattr(self, "components_"):
            if not hasattr(self, _STATE[solver][0]):
                raise ValueError(f"solver: expected the solver of the earlier partial_fit "
                                 f"calls (call fit to start over), got {solver!r}")
            if self.components_.shape != (f, k):
                raise ValueError(f"n_components: expected the fitted "
                                 f"{self.components_.shape[1]} (call fit to start over), got {k}")
        if solver == "recursive":
            self._recursive_update(stats, k, ridge)
        elif solver == "moments":
            self._moments_update(stats, k)
        else:
            self._surrogate_update(stats, k, ridge, l1)
        return self

    def _flat_ridge(self):
        return check_positive(self.flat_ridge, "flat_ridge", " (a single demonstration's "
                               "Gram matrix is often singular)")

    def _recursive_update(self, stats, k, ridge):
        damping = check_positive(self.damping, "damping")
        f = stats.n_features
        if hasattr(self, "chart_"):
            chart, x = self.chart_, self.coordinates_
            past_s, past_c = self.gn_matrix_, self.gn_vector_
        else:
            flat_ridge = self._flat_ridge()
            betas = flat_betas(stats, max(stats.relative_ridge(flat_ridge), 1e-300))
            chart = np.linalg.qr(_leading_eigenvectors(betas.T @ betas, k), mode="complete")[0]
            m = (f - k) * k
            x, past_s, past_c = np.zeros((f - k, k)), np.zeros((m, m)), np.zeros(m)
        base, complement = chart[:, :k], chart[:, k:]
        packed = PackedGram(stats)

        def in_chart(a_step):
            # vec D = vec D₀ + (I_K ⊗ N₀) vec X: S and r seen from X.
            s, r = projected_system(packed, stats, a_step)
            s = np.einsum("ip,aibj,jq->apbq", complement, s.reshape(k, f, k, f), complement)
            return s.reshape(len(past_c), -1), (r.reshape(k, f) @ complement).reshape(-1)

        def objective(a_step, x):
            v = x.T.reshape(-1)
            return a_step.objective + v @ past_s @ v - 2 * past_c @ v

        a_step = AStep(stats, base + complement @ x, ridge)
        if past_c.size:
            s, r = in_chart(a_step)
            v = x.T.reshape(-1)
            system, rhs = past_s + s, r + past_c - past_s @ v

            def attempt(delta):
                trial_x = x + delta.reshape(k, f - k).T
                trial = AStep(stats, base + complement @ trial_x, ridge)
                return objective(trial, trial_x), (trial_x, trial)

            taken, _ = levenberg_marquardt(system, rhs, damping, attempt, objective(a_step, x))
            if taken is not None:
                x, a_step = taken
            s, r = in_chart(a_step)                          # the batch's quadratic at X_b
            past_s, past_c = past_s + s, past_c + r + s @ x.T.reshape(-1)
        self.chart_, self.coordinates_ = chart, x
        self.gn_matrix_, self.gn_vector_ = past_s, past_c
        self.components_ = unit_atoms(base + complement @ x)
        self.n_seen_ = getattr(self, "n_seen_", 0) + len(stats)

    def _moments_update(self, stats, k):
        flat_ridge = self._flat_ridge()
        f = stats.n_features
        fitted = hasattr(self, "moments_")
        moments = self.moments_ if fitted else np.zeros((f, f))
        gram_trace = (self.gram_trace_ if fitted else 0.0) + float(
            np.trace(stats.gram, axis1=1, axis2=2).sum())
        n = (self.n_seen_ if fitted else 0) + len(stats)
        eps = max(flat_ridge * gram_trace / (n * f), 1e-300)
        betas = flat_betas(stats, eps)
        moments = moments + betas.T @ betas
        basis = _leading_eigenvectors(moments, k)
        if fitted:
            overlap = basis.T @ self.components_
            # Keep the previous atoms' order and sign unless the subspace turned away.
            singular = np.linalg.svd(overlap, compute_uv=False)
            if singular[-1] > 1e-6 * singular[0]:
                basis = basis @ overlap
        self.moments_, self.gram_trace_ = moments, gram_trace
        self.components_ = unit_atoms(basis)
        self.n_seen_ = n

    def _surrogate_update(self, stats, k, ridge, l1):
        forget = check_nonneg(self.forget, "forget")
        inner_iter = check_positive_int(self.inner_iter, "inner_iter")
        f = stats.n_features
        if hasattr(self, "quadratic_"):
            dictionary, n_seen = self.components_, self.n_seen_
            quadratic, linear = self.quadratic_, self.linear_
        else:
            if len(stats) >= k:
                dictionary = flat_subspace(stats, k)
            else:
                dictionary = np.random.default_rng(self.random_state).standard_normal((f, k))
            dictionary, n_seen = unit_atoms(dictionary), 0
            quadratic, linear = np.zeros((f * k, f * k)), np.zeros(f * k)
        decay = (n_seen / (n_seen + len(stats))) ** forget
        quadratic, linear = decay * quadratic, decay * linear
        packed = PackedGram(stats)
        for _ in range(inner_iter):
            a = AStep(stats, dictionary, ridge, bool(self.positive), l1).coefficients
            q, r = packed.normal_equations(a)
            system = quadratic + q
            # A tiny jitter keeps the first, possibly rank-deficient, solves bounded.
            system[np.diag_indices_from(system)] += 1e-12 * max(np.trace(system) / len(system),
                                                                1e-300)
            dictionary = solve_psd(system, linear + r).reshape(k, f).T
        self.quadratic_, self.linear_ = quadratic + q, linear + r
        self.components_ = dictionary
        self.n_seen_ = n_seen + len(stats)

    @property
    def state_nbytes_(self):
        """Bytes of the state carried between batches: the solver's sums and D."""
        check_is_fitted(self, "components_")
        names = next(names for names in _STATE.values() if hasattr(self, names[0]))
        return int(sum(np.asarray(getattr(self, name)).nbytes
                       for name in names + ("components_",)))

    def fit(self, demonstrations):
        """Forget what was learned, then learn from one batch."""
        for name in ("components_", "n_seen_") + sum(_STATE.values(), ()):
            if hasattr(self, name):
                delattr(self, name)
        return self.partial_fit(demonstrations)
