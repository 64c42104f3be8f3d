"""The paper's experiments 4.1 and 4.2: the protocol, the fits, the two experiments.

``experiments`` is imported when one of its names is first asked for (PEP 562), not with
the package: the processes that validate the fits import ``fitting`` alone, and
``experiments`` would add its libraries' import time to each process's start: importing
``fitting`` took 2.5 s with it and 1.2–1.4 s without, measured on the README's second
machine.
"""

from .fitting import FINAL_STARTS, fit_messages, fit_models, fit_tasks
from .protocol import (FIELD_GRID, METHODS, N_EXAMPLES, PAIRS, PAPER, STAND_STILL, Protocol,
                       example_tasks, protocol)
from .results_fields import check_results_fields, load_report_results
from .samples import (SAMPLES_SCHEMA_VERSION, Samples, error_key, example_key, load_samples,
                      samples_header)

__all__ = ["PAPER", "METHODS", "STAND_STILL", "PAIRS", "FIELD_GRID", "N_EXAMPLES", "Protocol",
           "protocol", "example_tasks", "FINAL_STARTS", "fit_models", "fit_messages", "fit_tasks",
           "experiment_4_1", "experiment_4_2", "Evaluation", "evaluate", "evaluate_messages",
           "Samples", "error_key", "example_key", "SAMPLES_SCHEMA_VERSION", "load_samples",
           "samples_header", "check_results_fields", "load_report_results"]

_EXPERIMENTS = ("Evaluation", "evaluate", "evaluate_messages", "experiment_4_1", "experiment_4_2")


def __getattr__(name):
    if name in _EXPERIMENTS:
        from . import experiments
        return getattr(experiments, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
