"""The dictionary learners: D from known coefficients (§4.1), or D and A together (§3.3, §4.2).

``DictionaryFromCoefficients`` minimizes eq. 5 over D alone, A given: one linear
least-squares problem in vec(D) (``"exact"``), or accelerated gradient descent on eq. 7 until
the relative change of D falls below ``tol`` (``"gradient"``).

``DictionaryLearner`` learns D and A from trajectories alone, by alternating minimization of
eq. 5 (the steps are in ``steps.py``): an A-step by eq. 6, then a D-step, until an alternation
lowers the objective by less than ``tol`` times itself.

- D-steps. ``"exact"`` solves the D-step with A fixed (alternating least squares);
  ``"gradient"`` takes ``gradient_steps`` steps of eq. 7 (the paper's way); ``"projected"``
  takes a Levenberg–Marquardt step on L(D, A*(D)), which accounts for how the next A-step
  responds: it converges in a few iterations where the alternating steps crawl along the
  ill-conditioned valleys of eq. 5.
- Initialization. ``"random"``: Gaussian atoms (the paper's). ``"flat"``: the leading
  subspace of the per-demonstration ridge flat estimates (``flat_subspace``). An array: these
  atoms, e.g. an unconstrained fit, to start a constrained one inside its span. With
  ``n_init`` > 1 the later runs start from random atoms; the lowest final objective is kept.
- Continuation (``overparam`` = p, default 4; ``continuation.py``). A string ``init`` starts
  K + p atoms, then each fit's leading β directions start the next with one atom fewer, down
  to K. At K atoms alone eq. 5 has spurious minima that the D-steps do not leave.
  It does not apply to an ``init`` array (already K atoms), with ``positive`` or ``l1`` (the
  SVD that steps down ignores their constraints), or with the ``"exact"`` and ``"gradient"``
  D-steps (each fit would crawl to ``max_iter``): those run at K atoms only, as do
  ``overparam=0`` and data too small for K + 1 atoms (``extra_atoms``).
- Escapes (``escapes``, default p = 1 then 4; ``continuation.escape``). Wherever the
  continuation could run (an ``init`` array included), the kept run then tries to leave its
  minimum at K: it adds the p directions in which the loss's gradients still point outside
  the span, fits K + p atoms and continues down to K, and keeps that fit if its objective is
  lower. A fit started from an array needs them too: noise-free, continued at a ridge of
  1e-12 from a fit at 1e-8, it stopped with a direction of its span 22–81° off on 3 of 20
  ``--quick`` validation splits (docs/results.md, *The fit's ridge*).
- Coefficient penalties. ``ridge``·‖a_i‖² and ``l1``·‖a_i‖₁ apply in every A-step and in
  ``transform``; ``positive`` makes the A-steps non-negative (with ``l1``, the non-negative
  sparse learner). The atoms are kept at unit norm, so the L1 penalty is not undone by scaling.
- Roughness prior. ``roughness`` adds ρ·Σ_i β_iᵀRβ_i, β_i = D a_i, with R the features'
  thin-plate roughness (``RBFFeatures.roughness``) and ρ = ``roughness`` times the Gram
  matrices' mean diagonal: it is G_i → G_i + ρR in eq. 5, and it applies in ``transform`` as
  well. Under noise it fills the directions the demonstrations barely excite with smooth costs
  instead of noise. ``loss_history_`` holds the penalized objective; ``loss_`` is eq. 5's L.
"""

from __future__ import annotations

import numpy as np

from .continuation import (ESCAPES, check_escapes, check_overparam, continuation, escape,
                           extra_atoms, stage_demos)
from .estimator import DictionaryEstimator
from .features import RBFFeatures
from .flat import flat_subspace
from .optimize import best_of, nesterov
from .regression import DemoStats, as_demo_stats
from .steps import (AStep, PackedGram, d_step_exact, d_step_gradient, dictionary_loss,
                    gradient_d, lipschitz_d, lm_step, unit_atoms)
from .validation import (check_choice, check_coefficients, check_dictionary, check_n_components,
                         check_nonneg, check_positive_int)

__all__ = ["DictionaryFromCoefficients", "DictionaryLearner"]


class DictionaryFromCoefficients(DictionaryEstimator):
    """Learn the dictionary D from demonstrations and their known coefficients A (§4.1, eq. 5).

    Parameters
    ----------
    features : RBFFeatures
    lam : float, default 1.0
        The policy gain λ of eq. 1.
    solver : {"exact", "gradient"}, default "exact"
        One linear least-squares problem in vec(D), or accelerated gradient descent (eq. 7).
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
    coefficients_ : ndarray of shape (N, K)
        The known coefficients A it was fitted with (``betas()`` gives D A).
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
        check_choice(self.solver, "solver", ("exact", "gradient"))
        check_nonneg(self.ridge, "ridge")
        max_iter = check_positive_int(self.max_iter, "max_iter")
        tol = check_nonneg(self.tol, "tol")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        coefficients = check_coefficients(coefficients, len(stats))
        n_features, k = stats.n_features, coefficients.shape[1]
        check_n_components(k, n_features, len(stats))
        if stats.n_samples.sum() < n_features * k:
            raise ValueError(f"demonstrations: {stats.n_samples.sum()} usable samples for "
                             f"{n_features * k} unknowns (F·K)")
        if self.solver == "exact":
            dictionary = d_step_exact(PackedGram(stats), coefficients)
            n_iter = 1
        else:
            dictionary, n_iter = nesterov(lambda z: gradient_d(stats, z, coefficients),
                                          np.zeros((n_features, k)),
                                          1.0 / lipschitz_d(stats, coefficients), max_iter,
                                          restart=True, tol=tol)
        self.components_ = dictionary
        self.coefficients_ = coefficients
        self.loss_ = dictionary_loss(stats, dictionary, coefficients)
        self.n_iter_ = n_iter
        return self


def _dictionary_learning(stats: DemoStats, n_components, *, init, a_ridge, positive, l1,
                         d_step, gradient_steps, max_iter, tol, rng, packed):
    """One alternating minimization of eq. 5 from one initialization, at K = ``n_components``.

    ``packed`` is ``PackedGram(stats)`` for the exact and projected D-steps (else unused).

    Returns (D (F, K), A (N, K), loss_history list, n_iter, final L(D, A)).
    """
    n_features = stats.n_features
    if isinstance(init, np.ndarray):
        dictionary = init.copy()
    elif init == "random":
        dictionary = rng.standard_normal((n_features, n_components))
    else:
        dictionary = flat_subspace(stats, n_components)
    dictionary = unit_atoms(dictionary)
    floor = 1e-15 * max(stats.yy.sum(), 1e-300)
    a_step = AStep(stats, dictionary, a_ridge, positive, l1)
    history = [a_step.objective]
    mu, n_iter = 1e-3, 0
    while n_iter < max_iter and a_step.objective > floor:
        n_iter += 1
        if d_step == "projected":
            dictionary, a_step, mu = lm_step(packed, stats, dictionary, a_step, mu,
                                             ridge=a_ridge, positive=positive, l1=l1)
        else:
            if d_step == "exact":
                dictionary = d_step_exact(packed, a_step.coefficients)
            else:
                dictionary = d_step_gradient(stats, a_step.coefficients, dictionary,
                                             gradient_steps)
            dictionary = unit_atoms(dictionary)
            a_step = AStep(stats, dictionary, a_ridge, positive, l1, near=a_step)
        history.append(a_step.objective)
        if history[-2] - history[-1] <= tol * abs(history[-2]):
            break
    return dictionary, a_step.coefficients, history, n_iter, a_step.loss


class DictionaryLearner(DictionaryEstimator):
    """Learn a dictionary D and the coefficients A from trajectories alone (§3.3, §4.2, eq. 5).

    The module docstring explains the D-steps, initializations, penalties and roughness prior.

    Parameters
    ----------
    features : RBFFeatures
    n_components : int, default 6
        K, the number of primitive tasks; 1 <= K <= min(F, N).
    lam : float, default 1.0
        The policy gain λ of eq. 1.
    init : {"flat", "random"} or array of shape (F, K), default "flat"
        The starting atoms (of K + ``overparam`` atoms for a string).
    d_step : {"projected", "exact", "gradient"}, default "projected"
        Levenberg–Marquardt on L(D, A*(D)), exact least squares in D, or eq. 7 steps.
    gradient_steps : int, default 50
        Accelerated gradient steps per D-step when ``d_step="gradient"``.
    ridge : float, default 0.0
        Ridge penalty ridge·‖a_i‖² on the coefficients, in every A-step and in ``transform``.
    positive : bool, default False
        Non-negative coefficients (NNLS A-steps).
    l1 : float, default 0.0
        L1 penalty l1·‖a_i‖₁ on the coefficients (sparse coding).
    roughness : float, default 0.0
        Smoothness prior ρ·Σ_i β_iᵀRβ_i, ρ this value times the Grams' mean diagonal.
    max_iter : int, default 500
        Alternations at most, per number of atoms.
    tol : float, default 1e-6
        Stop when an alternation lowers the objective by less than ``tol`` times itself (at K;
        above K, ``max(tol, continuation.STAGE_TOL)``).
    n_init : int, default 1
        Runs (random atoms after the first); the lowest final objective is kept.
    overparam : int, default 4
        p, the extra atoms the continuation starts with (K + p → K); 0 fits K atoms only.
    escapes : sequence of int, default (1, 4)
        The extra atoms of each escape tried after the fit at K (``continuation.escape``),
        from a string ``init`` or an array, each capped by what the data can carry
        (``extra_atoms``); () tries none, nor does ``overparam=0``.
    random_state : None, int or numpy.random.Generator, default None

    Attributes
    ----------
    components_ : ndarray of shape (F, K)
        The learned dictionary D, unit-norm atoms.
    coefficients_ : ndarray of shape (N, K)
        The training demonstrations' coefficients A.
    loss_history_ : list of float
        The kept run's objective (L plus all penalties) after each A-step, at K atoms.
    loss_ : float
        L(D, A) of eq. 5, no penalty, at the end of the kept run.
    n_iter_ : int
        Alternations of the kept run, summed over its numbers of atoms, and of its escapes.
    roughness_penalty_ : float
        ρ, the absolute roughness weight (0 without the prior).
    """

    def __init__(self, features: RBFFeatures, n_components=6, *, lam=1.0, init="flat",
                 d_step="projected", gradient_steps=50, ridge=0.0, positive=False, l1=0.0,
                 roughness=0.0, max_iter=500, tol=1e-6, n_init=1, overparam=4,
                 escapes=ESCAPES, random_state=None):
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
        self.overparam = overparam
        self.escapes = escapes
        self.random_state = random_state

    def fit(self, demonstrations):
        """Learn D and A from demonstrations (a Trajectory sequence or DemoStats)."""
        if isinstance(self.init, str):
            check_choice(self.init, "init", ("flat", "random"))
        check_choice(self.d_step, "d_step", ("projected", "exact", "gradient"))
        gradient_steps = check_positive_int(self.gradient_steps, "gradient_steps")
        max_iter = check_positive_int(self.max_iter, "max_iter")
        n_init = check_positive_int(self.n_init, "n_init")
        overparam = check_overparam(self.overparam)
        escapes = check_escapes(self.escapes)
        ridge = check_nonneg(self.ridge, "ridge")
        l1 = check_nonneg(self.l1, "l1")
        roughness = check_nonneg(self.roughness, "roughness")
        tol = check_nonneg(self.tol, "tol")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        n, f = len(stats), stats.n_features
        k = check_n_components(self.n_components, f, n)
        init = self.init
        if not isinstance(self.init, str):
            init = check_dictionary(self.init, f, "init")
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
        penalty = stats.relative_ridge(roughness)
        penalized = stats.with_roughness(self.features, penalty)
        rng = np.random.default_rng(self.random_state)
        positive = bool(self.positive)
        extra, subset, room = 0, penalized, 0
        if self.d_step == "projected" and not (positive or l1):
            subset = stage_demos(penalized)
            extra = extra_atoms(subset, k, overparam, ridge)
            room = extra_atoms(subset, k, max(escapes, default=0), ridge) if extra else 0
        escapes = tuple(p for p in escapes if p <= room)
        packed = PackedGram(penalized) if self.d_step in ("exact", "projected") else None
        packs = {True: (penalized, packed), False: (subset, packed)}
        if extra and subset is not penalized:
            packs[False] = (subset, PackedGram(subset))

        def learn(n_atoms, start, stop_tol, last=True):
            data, data_packed = packs[last]
            return _dictionary_learning(
                data, n_atoms, init=start, a_ridge=ridge, positive=positive, l1=l1,
                d_step=self.d_step, gradient_steps=gradient_steps, max_iter=max_iter,
                tol=stop_tol, rng=rng, packed=data_packed)

        def run(index):
            start = "random" if index else init
            if extra and isinstance(start, str):
                return continuation(learn, k, extra, start, tol)
            return learn(k, start, tol)

        best = best_of(n_init, run, lambda result: result[2][-1])
        if escapes:
            best = escape(learn, penalized, best, k, escapes, tol)
        (self.components_, self.coefficients_, self.loss_history_, self.n_iter_,
         self.loss_) = best
        if penalty:
            self.loss_ = dictionary_loss(stats, self.components_, self.coefficients_)
        self.roughness_penalty_ = penalty
        return self
