"""Leave one shape out: shared primitives learned on 29 shapes imitate the 30th, seen once.

``held_out_shape`` is the whole protocol for one held-out shape, a function of that shape
alone (so a sweep engine can run the 30 anywhere). Every method's hyperparameters come from
the other 29 shapes (``selection``). Each of the held-out shape's 7 demonstrations is in
turn the one seen; each imitator then reproduces the other 6 on the MuJoCo body from their
own starts, for their own durations. Methods: the full dictionary learner (D on the 29
shapes, the coefficients of eq. 6 with its empirical-Bayes prior), the flat imitator (eq. 3)
with and without the roughness prior, behavior cloning, and standing still.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import BehaviorCloning

from ..blas import one_blas_thread
from ..body import Body
from ..paper.methods import cost_betas
from ..paper.tuning import validation_split
from ..sweep.engine import TaskFailed, run_tasks
from .scores import cloning_losses, cost_losses, trajectory_scores
from .selection import Validation, fit_full, k_ladder, refined, tune_full
from .shapes import starts_of

__all__ = ["COST", "METHODS", "STAND_STILL", "METRICS", "HeldOutShapeFailed", "choose",
           "held_out_shape", "leave_one_shape_out"]

COST = ("full", "flat", "flat_roughness")
"""The imitators that infer a cost β; behavior cloning infers a policy."""
STAND_STILL = "stand_still"
METHODS = (*COST, "behavior_cloning", STAND_STILL)
METRICS = ("velocity_rmse", "velocity_relative", "dtw", "swept_area", "displacement_l2")
"""Per (seen, reproduced) pair: velocity RMSE (m/s) and relative error at the demonstration's
states, DTW distance (m), swept error area (m²), ‖q − q̂‖/‖q − q_0‖ (the benchmark's)."""
TRAJECTORY = ("dtw", "swept_area", "displacement_l2")
"""The metrics measured on the body's reproductions."""


def _split(data, train, options):
    """Fit and validation shapes among ``train``, by their first demonstrations' starts."""
    starts = np.array([data.trajectories[i][0].positions[0] for i in train])
    fit, held = validation_split(starts, options.validation_fraction, options.seed)
    return [train[i] for i in fit], [train[i] for i in held]


def choose(data, train, options):
    """Every method's setting and the full learner's (D, prior), from the shapes ``train``."""
    fit, held = _split(data, train, options)
    validation = Validation(data, held, options)
    for method in ("flat", "flat_roughness"):
        validation.try_cost(method)
    validation.try_cloning()
    rows, k, model_at_k = k_ladder(data, fit, held, options)
    tune_full(validation, fit, k, model_at_k)
    chosen = {method: validation.best(method) for method in validation.table}
    stats, model = fit_full(data, train, k, chosen["full"]["roughness"], options,
                            model_at_k.components_)
    full = refined(data, stats, model, chosen["full"]["em_iter"],
                   chosen["full"]["em_roughness"])
    return {"fit_shapes": [data.names[i] for i in fit],
            "validation_shapes": [data.names[i] for i in held], "k": int(k),
            "k_rows": rows, "hyperparameters": chosen,
            "validation": {m: min(r["score"] for r in rows_)
                           for m, rows_ in validation.table.items()}}, full


def _pairs(n):
    """(seen s, reproduced j) for every j ≠ s, s-major: two int arrays of n·(n − 1)."""
    s, j = np.nonzero(~np.eye(n, dtype=bool))
    return s, j


def _replay(data, index, betas, cloner, seen, shown):
    """Every method's reproductions of each pair (s, j) on the body, from j's start for j's
    steps: method → list of (T_j + 1, 2)."""
    trajs = data.trajectories[index]
    starts = starts_of(trajs)[shown]
    lengths = np.array([len(t) for t in trajs])[shown]
    body = Body(data.features, lam=data.lam, n_steps=int(lengths.max()))
    runs = body.run_betas(np.concatenate([betas[m][seen] for m in COST]),
                          np.tile(starts, (len(COST), 1))).positions
    full = {method: runs[i * len(seen):(i + 1) * len(seen)] for i, method in enumerate(COST)}
    full["behavior_cloning"] = body.run_policy(cloner.policy(seen), starts).positions
    out = {method: [q[: t + 1] for q, t in zip(runs_, lengths)] for method, runs_ in full.items()}
    out[STAND_STILL] = [np.repeat(q[None], t + 1, axis=0) for q, t in zip(starts, lengths)]
    return out


def held_out_shape(data, index, options):
    """The protocol for held-out shape ``index`` of ``data`` (``shapes.ShapeData``).

    Returns (row, arrays): ``row`` JSON-able, with the choices made on the other shapes and
    per method and metric a (7, 6) list, seen s × its other demonstrations in order;
    ``arrays``: the reproductions when demonstration 0 is seen, and the coefficients.
    """
    if not 0 <= index < len(data):
        raise ValueError(f"index: expected a held-out shape in [0, {len(data)}), got {index}")
    train = [i for i in range(len(data)) if i != index]
    choice, (dictionary, prior) = choose(data, train, options)
    chosen = choice["hyperparameters"]
    stats, trajs = data.stats[index], data.trajectories[index]
    n = len(trajs)
    betas = {m: cost_betas(m, stats, data.features,
                           {"prior_scale": chosen["full"]["prior_scale"]} if m == "full"
                           else chosen[m], (dictionary, prior), options.coef_ridge)
             for m in COST}
    cloner = BehaviorCloning(data.features, ridge=chosen["behavior_cloning"]["ridge"]).fit(trajs)
    losses = {m: cost_losses(betas[m], stats) for m in COST}
    losses["behavior_cloning"] = cloning_losses(cloner, trajs)
    losses[STAND_STILL] = np.broadcast_to(stats.yy[None], (n, n))
    seen, shown = _pairs(n)
    transitions = stats.n_samples / data.features.n_states
    reps = _replay(data, index, betas, cloner, seen, shown)
    # the trajectory metrics, one batch per reproduced demonstration (every method, every s)
    traj_scores = {m: {k: np.empty(len(seen)) for k in TRAJECTORY} for m in METHODS}
    for j in range(n):
        pairs = np.flatnonzero(shown == j)
        batch = np.stack([reps[m][p] for m in METHODS for p in pairs])
        scores = trajectory_scores(trajs[j].positions, batch)
        for i, m in enumerate(METHODS):
            for k in TRAJECTORY:
                traj_scores[m][k][pairs] = scores[k][i * len(pairs):(i + 1) * len(pairs)]
    metrics = {}
    for method in METHODS:
        loss = losses[method][seen, shown]
        values = {"velocity_rmse": np.sqrt(loss / transitions[shown]),
                  "velocity_relative": np.sqrt(loss / stats.yy[shown]), **traj_scores[method]}
        metrics[method] = {name: values[name].reshape(n, n - 1).tolist() for name in METRICS}
    row = {"shape": data.names[index], **choice, "metrics": metrics}
    first = seen == 0
    arrays = {f"{method}/seen0": [q for q, keep in zip(reps[method], first) if keep]
              for method in METHODS}
    arrays.update({f"{method}/beta0": betas[method][0] for method in COST})
    arrays["full/coefficients"] = np.linalg.lstsq(dictionary, betas["full"].T, rcond=None)[0].T
    return row, arrays


class HeldOutShapeFailed(RuntimeError):
    """``held_out_shape`` raised for one shape: the message names it, in one line."""


def _one_line(shape, exc):
    return HeldOutShapeFailed(f"leave one shape out: held-out shape {shape} failed: "
                              f"{type(exc).__name__}: {' '.join(str(exc).split())}")


def _held_out_task(index, data, options):
    """``held_out_shape`` as a worker runs it: on one BLAS thread, whatever its environment."""
    with one_blas_thread():
        return held_out_shape(data, index, options)


def leave_one_shape_out(data, options, shapes=None, progress=None, client=None):
    """``held_out_shape`` for every shape (or the indices ``shapes``): (rows, arrays), in order.

    In-process, or with a dask ``client`` on its workers (``data`` and ``options`` sent to
    each worker once); the same bytes either way, each shape on one BLAS thread. A shape that raises stops the loop with
    ``HeldOutShapeFailed`` naming it.
    """
    say = progress or (lambda message: None)
    indices = list(range(len(data)) if shapes is None else shapes)
    outside = [i for i in indices if not 0 <= i < len(data)]
    if outside:
        raise ValueError(f"shapes: expected indices of held-out shapes in [0, {len(data)}), "
                         f"got {outside}")
    if client is None:
        results = []
        for index in indices:
            try:
                results.append(_held_out_task(index, data, options))
            except Exception as exc:
                raise _one_line(data.names[index], exc) from exc
            say(f"held out {data.names[index]}: K = {results[-1][0]['k']}")
    else:
        try:
            results = run_tasks(client, _held_out_task, indices,
                                [data.names[i] for i in indices], shared=(data, options),
                                progress=lambda name, result: say(
                                    f"held out {name}: K = {result[0]['k']}"))
        except TaskFailed as exc:
            raise _one_line(exc.name, exc.error) from exc
    rows = [row for row, _ in results]
    arrays = {data.names[i]: shape_arrays for i, (_, shape_arrays) in zip(indices, results)}
    return rows, arrays
