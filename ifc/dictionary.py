"""Dictionaries of primitive tasks: learned from known coefficients (section 4.1) or with them
by alternating minimization of equation 5 (section 3.3, section 4.2).

Every step works on the demonstrations' sufficient statistics (``DemoStats``), so the cost per
iteration is independent of trajectory length:

    L(D, A) = Σ_i ‖Y_i − Φ_i D a_i‖² = Σ_i yy_i − 2 h_iᵀ D a_i + a_iᵀ Dᵀ G_i D a_i     (5)

- A-step (equation 6): a_i = (Dᵀ G_i D)⁻¹ Dᵀ h_i, optionally ridge or non-negative.
- D-step, ``"exact"``: L is quadratic in vec(D); one (F·K)×(F·K) linear system
  [Σ_i (a_i a_iᵀ) ⊗ G_i] vec(D) = Σ_i a_i ⊗ h_i.
- D-step, ``"gradient"``: equation 7, ∇_D L = −2 Σ_i (h_i − G_i D a_i) a_iᵀ, with step 1/L_D
  and Nesterov momentum.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls

from .features import RBFFeatures
from .flat import flat_betas
from .regression import DemoStats
from .validation import (as_demo_stats, check_coefficients, check_is_fitted, check_nonneg)

__all__ = ["dictionary_loss", "infer_coefficients", "DictionaryFromCoefficients", "DictionaryLearner"]


def dictionary_loss(stats: DemoStats, dictionary, coefficients):
    """L(D, A) of equation 5 from sufficient statistics: D (F, K), A (N, K) → float."""
    betas = np.asarray(coefficients) @ np.asarray(dictionary).T          # (N, F)
    g_beta = np.matmul(stats.gram, betas[..., None])[..., 0]
    return float(stats.yy.sum() - 2 * np.vdot(stats.moment, betas) + np.vdot(betas, g_beta))


class _Packed:
    """The Gram matrices' upper triangles, flattened once per fit for the exact D-step."""

    def __init__(self, stats: DemoStats):
        n, f = stats.gram.shape[:2]
        self.f = f
        self.iu = np.triu_indices(f)
        self.gram_upper = np.ascontiguousarray(stats.gram[:, self.iu[0], self.iu[1]])
        self.moment = stats.moment

    def normal_equations(self, coefficients, minus=None):
        """Q = Σ_i (a_i a_iᵀ) ⊗ G_i (FK×FK, vec column-major) and r = Σ_i a_i ⊗ h_i (FK).

        With ``minus`` (N, F, F), symmetric matrices P_i, Q is Σ_i (a_i a_iᵀ) ⊗ (G_i − P_i).
        """
        f = self.f
        k = coefficients.shape[1]
        ku = np.triu_indices(k)
        outer = coefficients[:, ku[0]] * coefficients[:, ku[1]]              # (N, K(K+1)/2)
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


def _solve_psd(matrix, rhs):
    """Solve a symmetric positive (semi)definite system; least squares if it is singular."""
    try:
        return np.linalg.solve(matrix, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(matrix, rhs, rcond=None)[0]


def _d_step_exact(packed: _Packed, coefficients, ridge=0.0):
    """argmin_D L(D, A) in one linear solve: A (N, K) → D (F, K)."""
    q, r = packed.normal_equations(coefficients)
    if ridge:
        q[np.diag_indices_from(q)] += ridge
    x = _solve_psd(q, r)
    return x.reshape(coefficients.shape[1], packed.f).T


def _projected_system(packed: _Packed, stats: DemoStats, a_step: "_AStep"):
    """The Gauss–Newton system of the variable-projection loss L(D, A*(D)).

    Eliminating each a_i from the joint Gauss–Newton system leaves, for δ = vec(δD),
    S δ = r with S = Σ_i (a_i a_iᵀ) ⊗ (G_i − P_i), P_i = G_i D (DᵀG_iD)⁻¹ DᵀG_i, and
    r = vec(Σ_i (h_i − G_i D a_i) a_iᵀ). Returns S (FK, FK) and r (FK).
    """
    a = a_step.coefficients
    g_d = a_step.g_d                                                           # (N, F, K)
    try:
        inverse = np.linalg.inv(a_step.system)                                 # (N, K, K)
    except np.linalg.LinAlgError:
        inverse = np.linalg.pinv(a_step.system, hermitian=True)
    proj = np.matmul(np.matmul(g_d, inverse), np.swapaxes(g_d, 1, 2))          # P_i
    s, _ = packed.normal_equations(a, minus=proj)
    residual = stats.moment - np.matmul(g_d, a[..., None])[..., 0]             # (N, F)
    return s, (residual.T @ a).T.reshape(-1)


def _damped_solve(s, r, mu):
    """(S + μ·mean(diag S)·I)⁻¹ r: a Levenberg–Marquardt step."""
    s = s.copy()
    diag = np.diag_indices_from(s)
    s[diag] += mu * max(s[diag].mean(), 1e-300)
    return _solve_psd(s, r)


def _lm_step(packed: _Packed, stats: DemoStats, dictionary, a_step: "_AStep", mu, *, ridge,
             positive, l1, moving=None):
    """One Levenberg–Marquardt step on L(D, A*(D)) (``_projected_system``), damped by μ
    relative to the mean diagonal, moving only the atoms ``moving`` (default all).

    It moves D along the directions the A-step cannot undo, which the alternating steps of
    equation 5 explore only slowly. A step is taken only if it lowers the objective; each
    refusal damps five times harder, up to μ = 1e6. Returns (D, its A-step, the next μ).
    """
    f, k = dictionary.shape
    moving = np.arange(k) if moving is None else np.asarray(moving)
    rows = (moving[:, None] * f + np.arange(f)).reshape(-1)     # their block of vec(D)
    system, rhs = _projected_system(packed, stats, a_step)
    system, rhs = system[np.ix_(rows, rows)], rhs[rows]
    while mu <= 1e6:
        trial_d = dictionary.copy()
        delta = _damped_solve(system, rhs, mu).reshape(len(moving), f).T
        trial_d[:, moving] = _unit_atoms(dictionary[:, moving] + delta)
        trial = _AStep(stats, trial_d, ridge, positive, l1)
        if trial.objective <= a_step.objective:
            return trial_d, trial, max(mu / 3.0, 1e-12)
        mu *= 5.0
    return dictionary, a_step, mu


def _gradient_d(stats, dictionary, coefficients):
    """∇_D L of equation 7: −2 Σ_i (h_i − G_i D a_i) a_iᵀ, shape (F, K)."""
    betas = coefficients @ dictionary.T
    residual = stats.moment - np.matmul(stats.gram, betas[..., None])[..., 0]
    return -2.0 * residual.T @ coefficients


def _lipschitz_d(stats, coefficients, n_iter=30, seed=0):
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


def _d_step_gradient(stats, coefficients, dictionary, n_steps, ridge=0.0):
    """``n_steps`` accelerated gradient steps of equation 7 on D from ``dictionary``."""
    step = 1.0 / (_lipschitz_d(stats, coefficients) + 2.0 * ridge)
    d = dictionary.copy()
    z, t = d.copy(), 1.0
    for _ in range(n_steps):
        grad = _gradient_d(stats, z, coefficients) + 2.0 * ridge * z
        d_next = z - step * grad
        t_next = 0.5 * (1.0 + np.sqrt(1.0 + 4.0 * t * t))
        z = d_next + ((t - 1.0) / t_next) * (d_next - d)
        d, t = d_next, t_next
    return d


class _AStep:
    """Equation 6 for every demonstration at a dictionary D, with its by-products."""

    def __init__(self, stats: DemoStats, dictionary, ridge=0.0, positive=False, l1=0.0):
        n, f = stats.gram.shape[:2]
        k = dictionary.shape[1]
        self.g_d = (stats.gram.reshape(n * f, f) @ dictionary).reshape(n, f, k)   # G_i D
        m = (np.swapaxes(self.g_d, 1, 2).reshape(n * k, f) @ dictionary).reshape(n, k, k)
        b = stats.moment @ dictionary                                             # Dᵀ h_i
        self.system = m + ridge * np.eye(k) if ridge else m
        if positive:
            # For a ≥ 0, l1·‖a‖₁ = l1·1ᵀa: the sparse problem is NNLS with b − l1/2.
            a = _nonneg_qp(self.system, b - l1 / 2)
        elif l1:
            # a = a⁺ − a⁻ with both ≥ 0: the lasso as a 2K-dimensional NNLS.
            split = np.block([[self.system, -self.system], [-self.system, self.system]])
            ab = _nonneg_qp(split, np.concatenate([b, -b], axis=1) - l1 / 2)
            a = ab[:, :k] - ab[:, k:]
        else:
            a = _batched_solve(self.system, b)
        self.coefficients = a
        self.loss = float(stats.yy.sum() - 2 * np.vdot(b, a)
                          + np.vdot(a, np.matmul(m, a[..., None])[..., 0]))
        self.objective = self.loss + ridge * float(np.vdot(a, a)) + l1 * float(np.abs(a).sum())


def _a_step(stats: DemoStats, dictionary, ridge=0.0, positive=False, l1=0.0):
    """Equation 6: D (F, K) → A (N, K) and the data loss L(D, A)."""
    step = _AStep(stats, dictionary, ridge, positive, l1)
    return step.coefficients, step.loss


def _batched_solve(system, rhs):
    """Solve N small K×K systems; singular ones by least squares."""
    try:
        return np.linalg.solve(system, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.stack([_solve_psd(s, r) for s, r in zip(system, rhs)])


def _nonneg_qp(m, b):
    """min_{a ≥ 0} aᵀ M a − 2bᵀa for each of N problems (M PSD), by NNLS on a square root.

    M gets a jitter of 1e-12 times its mean diagonal, so that a singular M (a demonstration
    that barely moved) still gives a bounded problem.
    """
    k = m.shape[1]
    out = np.empty_like(b)
    for i in range(m.shape[0]):
        jitter = 1e-12 * max(np.trace(m[i]) / k, 1e-300)
        chol = np.linalg.cholesky(m[i] + jitter * np.eye(k))        # M = L Lᵀ
        # ‖Lᵀ a − L⁻¹ b‖² = aᵀMa − 2bᵀa + const
        out[i] = nnls(chol.T, np.linalg.solve(chol, b[i]))[0]
    return out


def _check_n_components(n_components, n_features, n_demos):
    if isinstance(n_components, bool) or not isinstance(n_components, (int, np.integer)):
        raise ValueError(f"n_components: expected an int, got {n_components!r}")
    upper = min(n_features, n_demos)
    if not 1 <= n_components <= upper:
        raise ValueError(f"n_components: expected 1 <= K <= min(F, N) = min({n_features}, "
                         f"{n_demos}) = {upper}, got {n_components}")
    return int(n_components)


def _check_choice(value, name, choices):
    if value not in choices:
        raise ValueError(f"{name}: expected one of {list(choices)}, got {value!r}")
    return value


def _check_positive_int(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: expected an int >= 1, got {value!r}")
    return int(value)


def _check_dictionary(dictionary, n_features, name="dictionary"):
    dictionary = np.asarray(dictionary, dtype=float)
    if dictionary.ndim != 2 or dictionary.shape[0] != n_features:
        raise ValueError(f"{name}: expected shape ({n_features}, K), got {dictionary.shape}")
    if not np.all(np.isfinite(dictionary)):
        raise ValueError(f"{name}: expected finite values, got non-finite entries")
    return dictionary


def infer_coefficients(stats: DemoStats, dictionary, ridge=0.0, positive=False, l1=0.0):
    """A task's decomposition on a dictionary (equation 6), the imitation protocol's first step.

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
    dictionary = _check_dictionary(dictionary, stats.n_features)
    ridge = check_nonneg(ridge, "ridge")
    l1 = check_nonneg(l1, "l1")
    k = dictionary.shape[1]
    short = np.flatnonzero(stats.n_samples < k)
    if short.size and not ridge:
        i = short[0]
        raise ValueError(f"demonstrations: demonstration {i} has {stats.n_samples[i]} "
                         f"usable samples for {k} coefficients")
    return _a_step(stats, dictionary, ridge, positive, l1)[0]


def _with_roughness(stats: DemoStats, features: RBFFeatures, penalty):
    """Statistics whose losses carry penalty·βᵀRβ, R = ``features.roughness()``: G_i + penalty·R."""
    if not penalty:
        return stats
    return DemoStats(stats.gram + penalty * features.roughness(), stats.moment, stats.yy,
                     stats.n_samples)


def _infer_coefficients(estimator, demonstrations):
    """Equation 6 on a fitted estimator's dictionary for new demonstrations → (M, K)."""
    check_is_fitted(estimator, "components_")
    stats = as_demo_stats(demonstrations, estimator.features, estimator.lam)
    stats = _with_roughness(stats, estimator.features,
                            getattr(estimator, "roughness_penalty_", 0.0))
    return infer_coefficients(stats, estimator.components_, estimator.ridge,
                              getattr(estimator, "positive", False), getattr(estimator, "l1", 0.0))


class DictionaryFromCoefficients:
    """Learn the dictionary D from demonstrations and their known mixing coefficients (§4.1).

    Minimizes equation 5 over D alone, with A given.

    Parameters
    ----------
    features : RBFFeatures
    lam : float, default 1.0
        The policy gain λ of equation 1.
    solver : {"exact", "gradient"}, default "exact"
        ``"exact"``: one linear least-squares problem in vec(D). ``"gradient"``: accelerated
        gradient descent on equation 7, until the relative change of D is below ``tol``.
    ridge : float, default 0.0
        Ridge penalty on the coefficients when inferring new ones (``transform``).
    max_iter : int, default 20000
        Gradient steps at most (``solver="gradient"``).
    tol : float, default 1e-12
        Stopping tolerance on ‖ΔD‖/‖D‖ per step (``solver="gradient"``).

    Attributes
    ----------
    components_ : ndarray of shape (F, K)
        The learned dictionary D.
    loss_ : float
        L(D, A) at the solution.
    n_iter_ : int
        Gradient steps taken (1 for the exact solver).
    """

    def __init__(self, features: RBFFeatures, *, lam=1.0, solver="exact", ridge=0.0,
                 max_iter=20000, tol=1e-12):
        self.features = features
        self.lam = lam
        self.solver = solver
        self.ridge = ridge
        self.max_iter = max_iter
        self.tol = tol

    def fit(self, demonstrations, coefficients):
        """Fit D from demonstrations (Trajectory sequence or DemoStats) and A (N, K)."""
        _check_choice(self.solver, "solver", ("exact", "gradient"))
        check_nonneg(self.ridge, "ridge")
        max_iter = _check_positive_int(self.max_iter, "max_iter")
        tol = check_nonneg(self.tol, "tol")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        coefficients = check_coefficients(coefficients, len(stats))
        n_features, k = stats.n_features, coefficients.shape[1]
        _check_n_components(k, n_features, len(stats))
        if stats.n_samples.sum() < n_features * k:
            raise ValueError(f"demonstrations: {stats.n_samples.sum()} usable samples for "
                             f"{n_features * k} unknowns (F·K)")
        if self.solver == "exact":
            dictionary = _d_step_exact(_Packed(stats), coefficients)
            n_iter = 1
        else:
            dictionary = np.zeros((n_features, k))
            step = 1.0 / _lipschitz_d(stats, coefficients)
            z, t, n_iter = dictionary.copy(), 1.0, 0
            while n_iter < max_iter:
                n_iter += 1
                d_next = z - step * _gradient_d(stats, z, coefficients)
                change = np.linalg.norm(d_next - dictionary)
                t_next = 0.5 * (1.0 + np.sqrt(1.0 + 4.0 * t * t))
                z = d_next + ((t - 1.0) / t_next) * (d_next - dictionary)
                if np.vdot(d_next - dictionary, z - d_next) < 0:    # adaptive restart
                    z, t_next = d_next.copy(), 1.0
                dictionary, t = d_next, t_next
                if change <= tol * max(np.linalg.norm(dictionary), 1e-300):
                    break
        self.components_ = dictionary
        self.loss_ = dictionary_loss(stats, dictionary, coefficients)
        self.n_iter_ = n_iter
        return self

    def transform(self, demonstrations):
        """Coefficients of new demonstrations on the learned D (equation 6): (M, K)."""
        return _infer_coefficients(self, demonstrations)

    def betas(self, coefficients):
        """Task parameters β = D a for coefficients (N, K) → (N, F)."""
        check_is_fitted(self, "components_")
        return np.asarray(coefficients, dtype=float) @ self.components_.T


def _flat_subspace(stats, k, rel_ridge=1e-3):
    """The leading K-dimensional subspace of per-demonstration ridge flat estimates (F, K)."""
    ridge = rel_ridge * np.trace(stats.gram, axis1=1, axis2=2).mean() / stats.n_features
    betas = flat_betas(stats, max(ridge, 1e-300))
    _, _, vt = np.linalg.svd(betas, full_matrices=False)
    return vt[:k].T.copy()


def _unit_atoms(dictionary):
    """Unit-norm atoms. The A-step that follows absorbs the scale, so L is unchanged."""
    norms = np.linalg.norm(dictionary, axis=0)
    return dictionary / np.where(norms > 0, norms, 1.0)


def _dictionary_learning(stats: DemoStats, n_components, *, init, a_ridge, positive, l1,
                         d_step, gradient_steps, max_iter, tol, rng):
    """One alternating minimization of equation 5 from one initialization.

    Returns (D (F, K), A (N, K), loss_history list, n_iter).
    """
    n_features = stats.n_features
    if isinstance(init, np.ndarray):
        dictionary = init.copy()
    elif init == "random":
        dictionary = rng.standard_normal((n_features, n_components))
    else:
        dictionary = _flat_subspace(stats, n_components)
    dictionary = _unit_atoms(dictionary)
    packed = _Packed(stats) if d_step in ("exact", "projected") else None
    floor = 1e-15 * max(stats.yy.sum(), 1e-300)
    a_step = _AStep(stats, dictionary, a_ridge, positive, l1)
    history = [a_step.objective]
    mu, n_iter = 1e-3, 0
    while n_iter < max_iter and a_step.objective > floor:
        n_iter += 1
        if d_step == "projected":
            dictionary, a_step, mu = _lm_step(packed, stats, dictionary, a_step, mu,
                                              ridge=a_ridge, positive=positive, l1=l1)
        else:
            if d_step == "exact":
                dictionary = _d_step_exact(packed, a_step.coefficients)
            else:
                dictionary = _d_step_gradient(stats, a_step.coefficients, dictionary,
                                              gradient_steps)
            dictionary = _unit_atoms(dictionary)
            a_step = _AStep(stats, dictionary, a_ridge, positive, l1)
        history.append(a_step.objective)
        if history[-2] - history[-1] <= tol * abs(history[-2]):
            break
    return dictionary, a_step.coefficients, history, n_iter, a_step.loss


class DictionaryLearner:
    """Learn a dictionary D and the mixing coefficients A from trajectories alone (§3.3, §4.2).

    Alternating minimization of equation 5: A-steps by equation 6, D-steps exact, by
    gradient (equation 7), or projected (Gauss–Newton on the loss with A eliminated).

    Parameters
    ----------
    features : RBFFeatures
    n_components : int, default 6
        K, the number of primitive tasks; 1 <= K <= min(F, N).
    lam : float, default 1.0
        The policy gain λ of equation 1.
    init : {"flat", "random"} or array of shape (F, K), default "flat"
        ``"random"``: Gaussian atoms (the paper's). ``"flat"``: the leading K-dimensional
        subspace of the per-demonstration ridge flat estimates. An array: these atoms (e.g.
        an unconstrained fit, to start a constrained one inside its span).
    d_step : {"projected", "exact", "gradient"}, default "projected"
        ``"exact"``: the D-step solved exactly with A fixed (alternating least squares).
        ``"gradient"``: ``gradient_steps`` steps of equation 7 (the paper's way).
        ``"projected"``: a Levenberg–Marquardt step on L(D, A*(D)), which accounts for how
        the next A-step responds; it converges in a few iterations where the alternating
        steps crawl along the ill-conditioned valleys of equation 5.
    gradient_steps : int, default 50
        Accelerated gradient steps per D-step when ``d_step="gradient"``.
    ridge : float, default 0.0
        Ridge penalty ridge·‖a_i‖² on the coefficients in every A-step and in ``transform``.
    positive : bool, default False
        Constrain the coefficients to be non-negative (NNLS A-steps).
    l1 : float, default 0.0
        L1 penalty l1·‖a_i‖₁ on the coefficients (sparse coding; with ``positive``, the
        non-negative sparse learner). The atoms are kept at unit norm, so it is not
        undone by scaling.
    roughness : float, default 0.0
        A smoothness prior on every task's cost: the penalty ρ·Σ_i β_iᵀRβ_i, β_i = D a_i,
        with R the features' thin-plate roughness (``RBFFeatures.roughness``) and ρ this
        value times the Gram matrices' mean diagonal. It is G_i → G_i + ρR in equation 5,
        and it also applies in ``transform``. Under noise it fills the directions the
        demonstrations barely excite with smooth costs instead of noise.
    max_iter : int, default 500
        Alternations at most.
    tol : float, default 1e-6
        Stop when an alternation lowers the loss by less than ``tol`` times the loss.
    n_init : int, default 1
        Runs from different initializations (random atoms after the first for ``"flat"``);
        the lowest loss is kept.
    random_state : None, int or numpy.random.Generator, default None

    Attributes
    ----------
    components_ : ndarray of shape (F, K)
        The learned dictionary D, unit-norm atoms.
    coefficients_ : ndarray of shape (N, K)
        The training demonstrations' coefficients A.
    loss_history_ : list of float
        The objective, L(D, A) plus the coefficients' penalties and the roughness penalty,
        after the first A-step and after each alternation, of the kept run (the lowest final
        objective).
    loss_ : float
        L(D, A) (equation 5, no penalty) at the end of the kept run.
    n_iter_ : int
        Alternations of the kept run.
    roughness_penalty_ : float
        ρ, the absolute roughness weight (0 without the prior).
    """

    def __init__(self, features: RBFFeatures, n_components=6, *, lam=1.0, init="flat",
                 d_step="projected", gradient_steps=50, ridge=0.0, positive=False, l1=0.0,
                 roughness=0.0, max_iter=500, tol=1e-6, n_init=1, random_state=None):
        self.features = features
        self.n_components = n_components
        self.lam = lam
        self.init = init
        self.d_step = d_step
        self.gradient_steps = gradient_steps
        self.ridge = ridge
        self.positive = positive
        self.l1 = l1
        self.roughness = roughness
        self.max_iter = max_iter
        self.tol = tol
        self.n_init = n_init
        self.random_state = random_state

    def fit(self, demonstrations):
        """Learn D and A from demonstrations (a Trajectory sequence or DemoStats)."""
        if isinstance(self.init, str):
            _check_choice(self.init, "init", ("flat", "random"))
        _check_choice(self.d_step, "d_step", ("projected", "exact", "gradient"))
        gradient_steps = _check_positive_int(self.gradient_steps, "gradient_steps")
        max_iter = _check_positive_int(self.max_iter, "max_iter")
        n_init = _check_positive_int(self.n_init, "n_init")
        ridge = check_nonneg(self.ridge, "ridge")
        l1 = check_nonneg(self.l1, "l1")
        roughness = check_nonneg(self.roughness, "roughness")
        tol = check_nonneg(self.tol, "tol")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        n, f = len(stats), stats.n_features
        k = _check_n_components(self.n_components, f, n)
        if not isinstance(self.init, str):
            init = _check_dictionary(self.init, f, "init")
            if init.shape[1] != k:
                raise ValueError(f"init: expected {k} atoms (n_components), got {init.shape}")
        unknowns = f * k + n * k
        if stats.n_samples.sum() < unknowns:
            raise ValueError(f"demonstrations: {stats.n_samples.sum()} usable samples for "
                             f"{unknowns} unknowns (F·K + N·K)")
        short = np.flatnonzero(stats.n_samples < k)
        if short.size and not (ridge or l1):
            raise ValueError(f"demonstrations: demonstration {short[0]} has "
                             f"{stats.n_samples[short[0]]} usable samples for {k} "
                             f"coefficients; drop it or set ridge > 0")
        penalty = roughness * float(np.trace(stats.gram, axis1=1, axis2=2).mean()) / f
        penalized = _with_roughness(stats, self.features, penalty)
        rng = np.random.default_rng(self.random_state)
        best = None
        for run in range(n_init):
            if run:
                init = "random"
            elif isinstance(self.init, str):
                init = self.init
            result = _dictionary_learning(
                penalized, k, init=init, a_ridge=ridge, positive=bool(self.positive), l1=l1,
                d_step=self.d_step, gradient_steps=gradient_steps, max_iter=max_iter,
                tol=tol, rng=rng)
            if best is None or result[2][-1] < best[2][-1]:
                best = result
        (self.components_, self.coefficients_, self.loss_history_, self.n_iter_,
         self.loss_) = best
        if penalty:
            self.loss_ = dictionary_loss(stats, self.components_, self.coefficients_)
        self.roughness_penalty_ = penalty
        return self

    def transform(self, demonstrations):
        """Coefficients of new demonstrations on the learned D (equation 6): (M, K)."""
        return _infer_coefficients(self, demonstrations)

    def betas(self, coefficients):
        """Task parameters β = D a for coefficients (N, K) → (N, F)."""
        check_is_fitted(self, "components_")
        return np.asarray(coefficients, dtype=float) @ self.components_.T
