"""The learners of 4.1 and 4.2 fitted on the training demonstrations, at every noise level."""

from __future__ import annotations

from ifc import DictionaryFromCoefficients, DictionaryLearner

from ..config import Config
from ..dataset import DemoDataset
from ..observation import response_of, train_stats

__all__ = ["fit_models", "fit_messages"]


def fit_messages(config: Config) -> int:
    """How many progress messages ``fit_models`` sends."""
    return 2 * len(config.noise_levels)


def fit_models(train: DemoDataset, config: Config, progress=None):
    """Fit the 4.1 and the full learner at every noise level.

    Returns a list, one dict per noise level, with ``from_coefficients`` and ``full``
    dictionaries (F, K), the full learner's ``loss``, ``relative_loss`` and ``n_iter``, and
    ``from_coefficients_first_order``: the 4.1 dictionary fitted with the paper's
    first-order model (no actuator response), for comparison.
    """
    say = progress or (lambda message: None)
    features = train.make_features()
    fitted = []
    for level_index, noise in enumerate(config.noise_levels):
        stats = train_stats(train, noise, level_index, config.seed, response_of(train))
        say(f"noise {noise:g}: dictionary from coefficients (4.1)")
        from_coef = DictionaryFromCoefficients(features, lam=train.lam).fit(
            stats, train.coefficients)
        first_order = DictionaryFromCoefficients(features, lam=train.lam).fit(
            train_stats(train, noise, level_index, config.seed, (1.0,)), train.coefficients)
        say(f"noise {noise:g}: full dictionary learner (4.2)")
        full = DictionaryLearner(features, config.n_components, lam=train.lam,
                                 ridge=stats.relative_ridge(config.coef_ridge),
                                 n_init=config.n_init, random_state=config.seed).fit(stats)
        fitted.append({"from_coefficients": from_coef.components_, "full": full.components_,
                       "from_coefficients_first_order": first_order.components_,
                       "loss": full.loss_, "relative_loss": full.loss_ / float(stats.yy.sum()),
                       "n_iter": full.n_iter_})
    return fitted
