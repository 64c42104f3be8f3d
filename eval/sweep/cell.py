"""One cell of a sweep, as a worker runs it: record → fit → evaluate, summarized, timed."""

from __future__ import annotations

import time
import traceback

from ifc_bench import envs  # noqa: F401 - first: it sets MUJOCO_GL before MuJoCo loads

from ..blas import one_blas_thread
from ..body import Body
from ..config import config_dict
from ..paper import METHODS, STAND_STILL, evaluate, fit_models
from ..pipeline import record, versions
from ..schema import ifc_bench_version
from .grid import Cell

__all__ = ["CELL_SCHEMA", "cell_body", "run_cell", "summarize_level", "compute_cell"]

CELL_SCHEMA = "ifc-bench sweep cell 1"


def summarize_level(level) -> dict:
    """What a sweep keeps of one level of ``paper.evaluate``: each 4.2 method's mean errors,
    the paired ratios and the chosen hyperparameters, and 4.1's test error."""
    exp42 = level["experiment_4_2"]
    methods = (*METHODS, STAND_STILL)
    return {"field_error": {m: exp42[m]["policy_field"]["field_error_mean"] for m in methods},
            "new_start_rel_l2": {m: exp42[m]["new_start"]["rel_l2_mean"] for m in methods},
            "same_start_rel_l2": {m: exp42[m]["same_start"]["rel_l2_mean"] for m in methods},
            "ratios": exp42["ratios"], "hyperparameters": exp42["hyperparameters"],
            "exp41_test_rel_l2": level["experiment_4_1"]["test"]["rel_l2_mean"]}


def cell_body(cell: Cell) -> Body:
    """The MuJoCo body of the cell's runs: ``cell.body`` with its joint-state features on the
    default RBF grid, for the cell's T steps."""
    return Body.named(cell.body, lam=cell.config().lam, n_steps=cell.n_steps)


def run_cell(cell: Cell, record_like=record) -> dict:
    """The cell's summary: its own training set recorded on the cell's MuJoCo body (stream
    RECORD of its seed; ``record_like(config, body)``), the learners fitted and the protocol
    of 4.1 and 4.2 run at its one noise level. Depends on the cell alone, not on where it
    runs."""
    config = cell.config()
    dataset = record_like(config, cell_body(cell))
    fitted = fit_models(dataset, config)
    levels, _ = evaluate(dataset, fitted, Body.for_dataset(dataset, config.n_steps), config)
    return summarize_level(levels[0])


def compute_cell(cell: Cell) -> dict:
    """A worker's task: the cell's record (``CELL_SCHEMA``), its wall and CPU seconds, or, if the
    cell raised, ``{"ok": False}`` with the traceback (the sweep goes on)."""
    start, cpu = time.perf_counter(), time.process_time()
    try:
        with one_blas_thread():  # the same bits in a worker or here
            result = run_cell(cell)
    except Exception as exc:  # reported in the sweep folder with the cell's config
        return {"ok": False, "key": cell.key, "cell": cell.as_dict(),
                "error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(),
                "compute_s": time.perf_counter() - start, "cpu_s": time.process_time() - cpu}
    record_ = {"schema": CELL_SCHEMA, "cell": cell.as_dict(), "seed": cell.seed,
               "config": config_dict(cell.config()), "ifc_bench_version": ifc_bench_version(),
               "versions": versions(), "result": result}
    return {"ok": True, "key": cell.key, "record": record_,
            "compute_s": time.perf_counter() - start, "cpu_s": time.process_time() - cpu}
