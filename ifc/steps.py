"""The steps of the alternating minimization of eq. 5: its loss, the A-step and the D-steps.

Every step works on the demonstrations' sufficient statistics (``DemoStats``: G_i = Φ_iᵀΦ_i,
h_i = Φ_iᵀY_i, yy_i = Y_iᵀY_i), so the cost per iteration is independent of trajectory length.
With eq. 4, Y_i = Φ_i D a_i, the loss of eq. 5 is

    L(D, A) = Σ_i ‖Y_i − Φ_i D a_i‖² = Σ_i yy_i − 2 h_iᵀ D a_i + a_iᵀ Dᵀ G_i D a_i.

- A-step (eq. 6): a_i = (Dᵀ G_i D)⁻¹ Dᵀ h_i, optionally ridge, non-negative or lasso.
- D-step, exact: L is quadratic in vec(D); one (F·K)×(F·K) linear system
  [Σ_i (a_i a_iᵀ) ⊗ G_i] vec(D) = Σ_i a_i ⊗ h_i (``PackedGram.normal_equations``).
- D-step, gradient (eq. 7): ∇_D L = −2 Σ_i (h_i − G_i D a_i) a_iᵀ, with step 1/L_D and
  Nesterov momentum.
- D-step, projected: Levenberg–Marquardt on the variable-projection loss L(D, A*(D)), A
  eliminated (``projected_system``). It moves D along the directions the A-step cannot undo,
  which the alternating steps explore only slowly.
"""

from __future__ import annotations

import numpy as np

from .linalg import batched_solve, solve_psd
from .optimize import levenberg_marquardt, nesterov
from .regression import DemoStats
from .regularizers import lasso_qp, nonneg_qp
from .validation import check_dictionary, check_nonneg

__all__ = ["dictionary_loss", "reduced_grams", "reduced_loss", "AStep", "a_step",
           "infer_coefficients", "PackedGram", "d_step_exact", "gradient_d", "lipschitz_d",
           "d_step_gradient", "projected_system", "projected_system_of", "lm_step", "unit_atoms"]


def dictionary_loss(stats: DemoStats, dictionary, coefficients):
    """L(D, A) of eq. 5 from sufficient statistics: D (F, K), A (N, K) → float."""
    betas = np.asarray(coefficients) @ np.asarray(dictionary).T          # (N, F)
    g_beta = np.matmul(stats.gram, betas[..., None])[..., 0]
    return float(stats.yy.sum() - 2 * np.vdot(stats.moment, betas) + np.vdot(betas, g_beta))


def reduced_grams(stats: DemoStats, dictionary):
    """G_i D (N, F, K) and Dᵀ G_i D (N, K, K) for every demonstration: eq. 6's regressor
    Φ_i D, seen through the sufficient statistics."""
    n, f = stats.gram.shape[:2]
    k = dictionary.shape[1]
    g_d = (stats.gram.reshape(n * f, f) @ dictionary).reshape(n, f, k)
    return g_d, (np.swapaxes(g_d, 1, 2).reshape(n * k, f) @ dictionary).reshape(n, k, k)


def reduced_loss(stats: DemoStats, b, m, coefficients):
    """L(D, A) of eq. 5 from the A-step's Dᵀh_i (N, K) and DᵀG_iD (N, K, K): yy − 2bᵀa +
    aᵀMa summed over the demonstrations, A (N, K) → float."""
    a = coefficients
    return float(stats.yy.sum() - 2 * np.vdot(b, a)
                 + np.vdot(a, np.matmul(m, a[..., None])[..., 0]))


class AStep:
    """The A-step, eq. 6, for every demonstration at a dictionary D (F, K), with by-products.

    Attributes: ``g_d`` G_i D (N, F, K); ``system`` Dᵀ G_i D (+ ridge·I) (N, K, K);
    ``coefficients`` A (N, K); ``loss`` L(D, A) of eq. 5; ``objective`` the loss plus the
    coefficients' penalties. ``near``, the A-step at a nearby D, gives a non-negative A-step
    its supports as the first guess (``regularizers.nonneg_qp``); the answer is the same.
    """

    def __init__(self, stats: DemoStats, dictionary, ridge=0.0, positive=False, l1=0.0,
                 near=None):
        k = dictionary.shape[1]
        # The normal equations of eq. 4's regressor Φ_i D: (Φ_iD)ᵀ(Φ_iD) and (Φ_iD)ᵀY_i.
        self.g_d, m = reduced_grams(stats, dictionary)
        b = stats.moment @ dictionary                                             # Dᵀ h_i
        self.system = m + ridge * np.eye(k) if ridge else m
        if positive:
            # For a ≥ 0, l1·‖a‖₁ = l1·1ᵀa: the sparse problem is NNLS with b − l1/2.
            a = nonneg_qp(self.system, b - l1 / 2,
                          None if near is None else near.coefficients > 0)
        elif l1:
            a = lasso_qp(self.system, b, l1)
        else:
            a = batched_solve(self.system, b)
        self.coefficients = a
        self.loss = reduced_loss(stats, b, m, a)
        self.objective = self.loss + ridge * float(np.vdot(a, a)) + l1 * float(np.abs(a).sum())


def a_step(stats: DemoStats, dictionary, ridge=0.0, positive=False, l1=0.0):
    """The A-step, eq. 6: D (F, K) → A (N, K) and the data loss L(D, A)."""
    step = AStep(stats, dictionary, ridge, positive, l1)
    return step.coefficients, step.loss


def infer_coefficients(stats: DemoStats, dictionary, ridge=0.0, positive=False, l1=0.0):
    """A task's decomposition on a dictionary (eq. 6), the imitation protocol's first step.

    Parameters
    ----------
    stats : DemoStats of M demonstrations
    dictionary : array of shape (F, K)
    ridge : float, default 0.0
    positive : bool, default False
    l1 : float, default 0.0
        L1 penalty on the coefficients (sparse coding).

    Returns
    -------
    coefficients : array of shape (M, K)
    """
    dictionary = check_dictionary(dictionary, stats.n_features)
    ridge = check_nonneg(ridge, "ridge")
    l1 = check_nonneg(l1, "l1")
    k = dictionary.shape[1]
    short = np.flatnonzero(stats.n_samples < k)
    if short.size and not ridge:
        i = short[0]
        raise ValueError(f"demonstrations: demonstration {i} has {stats.n_samples[i]} "
                         f"usable samples for {k} coefficients")
    return a_step(stats, dictionary, ridge, positive, l1)[0]


class PackedGram:
    """The Gram matrices' upper triangles, flattened once per fit for the exact D-step."""

    def __init__(self, stats: DemoStats):
        n, f = stats.gram.shape[:2]
        self.f = f
        self.iu = np.triu_indices(f)
        self.gram_upper = np.ascontiguousarray(stats.gram[:, self.iu[0], self.iu[1]])
        self.moment = stats.moment

    def normal_equations(self, coefficients, minus=None, second=None):
        """Q = Σ_i (a_i a_iᵀ) ⊗ G_i (FK×FK, vec column-major) and r = Σ_i a_i ⊗ h_i (FK).

        With ``minus`` (N, F, F), symmetric matrices P_i, Q is Σ_i (a_i a_iᵀ) ⊗ (G_i − P_i).
        With ``second`` (N, K, K), symmetric, it stands for a_i a_iᵀ in Q (E[a_i a_iᵀ] of EM).
        """
        f = self.f
        k = coefficients.shape[1]
        ku = np.triu_indices(k)
        if second is None:
            outer = coefficients[:, ku[0]] * coefficients[:, ku[1]]          # (N, K(K+1)/2)
        else:
            outer = second[:, ku[0], ku[1]]
        upper = np.zeros((len(ku[0]), f, f))
        upper[:, self.iu[0], self.iu[1]] = outer.T @ self.gram_upper
        full = upper + np.swapaxes(upper, 1, 2)
        full[:, np.arange(f), np.arange(f)] *= 0.5
        if minus is not None:
            full -= (outer.T @ minus.reshape(len(minus), f * f)).reshape(-1, f, f)
        blocks = np.zeros((k, k, f, f))
        blocks[ku[0], ku[1]] = full
        blocks[ku[1], ku[0]] = full
        q = blocks.transpose(0, 2, 1, 3).reshape(k * f, k * f)
        r = (coefficients.T @ self.moment).reshape(k * f)
        return q, r


def d_step_exact(packed: PackedGram, coefficients, ridge=0.0):
    """argmin_D L(D, A) of eq. 5 in one linear solve: A (N, K) → D (F, K)."""
    q, r = packed.normal_equations(coefficients)
    if ridge:
        q[np.diag_indices_from(q)] += ridge
    x = solve_psd(q, r)
    return x.reshape(coefficients.shape[1], packed.f).T


def gradient_d(stats: DemoStats, dictionary, coefficients):
    """∇_D L of eq. 7: −2 Σ_i (h_i − G_i D a_i) a_iᵀ, shape (F, K)."""
    betas = coefficients @ dictionary.T
    residual = stats.moment - np.matmul(stats.gram, betas[..., None])[..., 0]
    return -2.0 * residual.T @ coefficients


def lipschitz_d(stats: DemoStats, coefficients, n_iter=30, seed=0):
    """Largest eigenvalue of the D-step Hessian 2 Σ_i (a_i a_iᵀ) ⊗ G_i, by power iteration."""
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((stats.n_features, coefficients.shape[1]))
    value = 0.0
    for _ in range(n_iter):
        v /= np.linalg.norm(v)
        hv = 2.0 * np.matmul(stats.gram, (coefficients @ v.T)[..., None])[..., 0].T @ coefficients
        value = float(np.vdot(v, hv))
        v = hv
    return value * 1.01 + 1e-300


def d_step_gradient(stats: DemoStats, coefficients, dictionary, n_steps, ridge=0.0):
    """``n_steps`` accelerated gradient steps of eq. 7 on D (F, K) from ``dictionary``."""
    step = 1.0 / (lipschitz_d(stats, coefficients) + 2.0 * ridge)

    def gradient(z):
        return gradient_d(stats, z, coefficients) + 2.0 * ridge * z
    return nesterov(gradient, dictionary, step, n_steps)[0]


def projected_system(packed: PackedGram, stats: DemoStats, a_step: AStep):
    """The Gauss–Newton system of the variable-projection loss L(D, A*(D)).

    Eliminating each a_i from the joint Gauss–Newton system leaves, for δ = vec(δD),
    S δ = r with S = Σ_i (a_i a_iᵀ) ⊗ (G_i − P_i), P_i = G_i D (DᵀG_iD)⁻¹ DᵀG_i, and
    r = vec(Σ_i (h_i − G_i D a_i) a_iᵀ). Returns S (FK, FK) and r (FK).
    """
    return projected_system_of(packed, stats, a_step.g_d, a_step.system, a_step.coefficients)


def projected_system_of(packed: PackedGram, stats: DemoStats, g_d, system, coefficients):
    """``projected_system`` from its parts: G_i D (N, F, K), the A-step's system DᵀG_iD
    (+ ridge) (N, K, K) and A (N, K). ``sparse`` passes them restricted to each a_i's
    support."""
    a = coefficients
    try:
        inverse = np.linalg.inv(system)                                        # (N, K, K)
    except np.linalg.LinAlgError:
        inverse = np.linalg.pinv(system, hermitian=True)
    proj = np.matmul(np.matmul(g_d, inverse), np.swapaxes(g_d, 1, 2))          # P_i
    s, _ = packed.normal_equations(a, minus=proj)
    residual = stats.moment - np.matmul(g_d, a[..., None])[..., 0]             # (N, F)
    return s, (residual.T @ a).T.reshape(-1)


def lm_step(packed: PackedGram, stats: DemoStats, dictionary, a_step: AStep, mu, *, ridge,
            positive, l1, moving=None):
    """One Levenberg–Marquardt step on L(D, A*(D)) (``projected_system``), damped by μ
    relative to the mean diagonal, moving only the atoms ``moving`` (default all).

    A step is taken only if it lowers the objective; each refusal damps five times harder,
    up to μ = 1e6. Returns (D (F, K), its AStep, the next μ).
    """
    f, k = dictionary.shape
    moving = np.arange(k) if moving is None else np.asarray(moving)
    rows = (moving[:, None] * f + np.arange(f)).reshape(-1)     # their block of vec(D)
    system, rhs = projected_system(packed, stats, a_step)
    system, rhs = system[np.ix_(rows, rows)], rhs[rows]

    def attempt(delta):
        trial_d = dictionary.copy()
        trial_d[:, moving] = unit_atoms(dictionary[:, moving] + delta.reshape(len(moving), f).T)
        trial = AStep(stats, trial_d, ridge, positive, l1, near=a_step)
        return trial.objective, (trial_d, trial)

    taken, mu = levenberg_marquardt(system, rhs, mu, attempt, a_step.objective)
    if taken is None:
        return dictionary, a_step, mu
    return taken[0], taken[1], max(mu / 3.0, 1e-12)


def unit_atoms(dictionary):
    """Unit-norm atoms (F, K). The A-step that follows absorbs the scale, so L is unchanged."""
    norms = np.linalg.norm(dictionary, axis=0)
    return dictionary / np.where(norms > 0, norms, 1.0)
