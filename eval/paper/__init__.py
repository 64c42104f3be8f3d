"""The paper's experiments 4.1 and 4.2: the protocol, the fits, the two experiments."""

from .experiments import Evaluation, evaluate, evaluate_messages, experiment_4_1, experiment_4_2
from .fitting import FINAL_STARTS, fit_messages, fit_models, fit_tasks
from .protocol import (FIELD_GRID, METHODS, N_EXAMPLES, PAIRS, PAPER, STAND_STILL, Protocol,
                       example_tasks, protocol)
from .results_fields import check_results_fields, load_report_results
from .samples import (SAMPLES_SCHEMA_VERSION, Samples, error_key, example_key, load_samples,
                      samples_header)

__all__ = ["PAPER", "METHODS", "STAND_STILL", "PAIRS", "FIELD_GRID", "N_EXAMPLES", "Protocol",
           "protocol", "example_tasks", "FINAL_STARTS", "fit_models", "fit_messages", "fit_tasks",
           "experiment_4_1", "experiment_4_2", "Evaluation", "evaluate", "evaluate_messages", "Samples",
           "error_key", "example_key", "SAMPLES_SCHEMA_VERSION", "load_samples", "samples_header",
           "check_results_fields", "load_report_results"]
