"""Inverse feedback control with a dictionary of primitive tasks (Mangin & Oudeyer, 2012).

Pure numpy/scipy: this package never imports MuJoCo.
"""

from .dictionary import (DictionaryFromCoefficients, DictionaryLearner, dictionary_loss,
                         infer_coefficients)
from .features import RBFFeatures
from .flat import FlatImitator, flat_betas
from .metrics import displacement_l2, match_atoms, principal_angles, relative_l2
from .regression import DemoStats, demo_stats, regression_data
from .simulate import first_order_rollout
from .tasks import CostFunction, GradientPolicy, descent_velocity, mix
from .trajectory import Trajectory
from .validation import NotFittedError

__all__ = [
    "RBFFeatures", "CostFunction", "GradientPolicy", "descent_velocity", "mix", "Trajectory",
    "regression_data", "DemoStats", "demo_stats", "first_order_rollout",
    "FlatImitator", "flat_betas", "DictionaryFromCoefficients", "DictionaryLearner",
    "dictionary_loss", "infer_coefficients", "NotFittedError",
    "relative_l2", "displacement_l2", "match_atoms", "principal_angles",
]
