"""Inverse feedback control with a dictionary of primitive tasks (Mangin & Oudeyer, 2012).

Pure numpy/scipy: this package never imports MuJoCo.
"""

from .cloning import BehaviorCloning
from .dictionary import DictionaryFromCoefficients, DictionaryLearner
from .estimator import DictionaryEstimator, Estimator
from .features import RBFFeatures
from .fields import descent_field, field_error, policy_metric, state_grid
from .flat import FlatImitator, flat_betas
from .incremental import IncrementalDictionaryLearner
from .kinematic import KinematicFeatures
from .metrics import displacement_l2, match_atoms, principal_angles, relative_l2
from .online import OnlineDictionaryLearner
from .prior import CoefficientPrior, infer_with_prior
from .regression import DemoStats, demo_stats, regression_data
from .regularizers import huber_fit, lasso_from_stats
from .rotation import sparsest_rotation
from .simulate import first_order_rollout
from .steps import dictionary_loss, infer_coefficients
from .tasks import CostFunction, GradientPolicy, descent_velocity, mix
from .trajectory import Trajectory, unexplained
from .validation import NotFittedError

__all__ = [
    "RBFFeatures", "KinematicFeatures", "CostFunction", "GradientPolicy", "descent_velocity", "mix", "Trajectory",
    "unexplained", "regression_data", "DemoStats", "demo_stats", "first_order_rollout",
    "FlatImitator", "flat_betas", "DictionaryFromCoefficients", "DictionaryLearner",
    "dictionary_loss", "infer_coefficients", "NotFittedError",
    "relative_l2", "displacement_l2", "match_atoms", "principal_angles",
    "Estimator", "DictionaryEstimator", "OnlineDictionaryLearner",
    "IncrementalDictionaryLearner", "BehaviorCloning", "huber_fit", "lasso_from_stats",
    "sparsest_rotation", "state_grid", "descent_field", "field_error", "policy_metric",
    "CoefficientPrior", "infer_with_prior",
]
