"""Online learning: the dictionary updated as demonstrations arrive, against the batch learner.

Demonstrations arrive in batches. After each, both online solvers (``ifc.online``) and a
batch learner refitted on everything seen so far are scored by the loss of equation 5 over
all demonstrations seen (coefficients re-inferred on each dictionary). The online learners'
state has a fixed size; the batch learner keeps every demonstration's statistics.

The batch learner's training loss partly fits the noise. A second run streams all but the
last ``held_out`` demonstrations and scores every dictionary on those it never saw.
"""

from __future__ import annotations

import numpy as np

from ifc import DictionaryLearner, dictionary_loss, infer_coefficients
from ifc.online import OnlineDictionaryLearner

from .experiments import _relative_ridge, _train_stats, response_of

__all__ = ["run_online", "plot_online"]

TARGET_RATIO = 1.05
SOLVERS = ("surrogate", "moments")
COLORS = {"surrogate": "C1", "moments": "C2"}


def _loss(stats, dictionary, ridge):
    return dictionary_loss(stats, dictionary, infer_coefficients(stats, dictionary, ridge))


def _stream(stats, features, k, ridge, seed, batch_size, n_init, score=None):
    """Feed ``stats`` in batches to each solver; one row per batch (the batch learner refitted
    on all seen). Returns (rows, the online learners)."""
    online = {s: OnlineDictionaryLearner(features, k, solver=s, ridge=ridge, random_state=seed)
              for s in SOLVERS}
    rows = []
    for start in range(0, len(stats), batch_size):
        stop = min(start + batch_size, len(stats))
        seen = stats[np.arange(stop)]
        batch = DictionaryLearner(features, min(k, stop), ridge=ridge, n_init=n_init,
                                  random_state=seed).fit(seen)
        row = {"n_seen": stop, "batch_loss": batch.loss_,
               "batch_stats_bytes": int(sum(getattr(seen, f).nbytes for f in
                                            ("gram", "moment", "yy", "n_samples")))}
        for solver, model in online.items():
            model.partial_fit(stats[np.arange(start, stop)])
            loss = _loss(seen, model.components_, ridge)
            row.update({f"{solver}_loss": loss, f"{solver}_ratio": loss / batch.loss_,
                        f"{solver}_state_bytes": model.state_nbytes_})
        rows.append(row)
    return rows, online, batch


def run_online(dataset, config, batch_size=20, noise=0.0005, n_init=2, held_out=40):
    """Loss curves of the online solvers and the batch learner (a JSON-able dict)."""
    stats = _train_stats(dataset, noise, 30, config.seed, response_of(dataset))
    if not 0 < held_out < len(stats):
        raise ValueError(f"held_out: expected 0 < held_out < {len(stats)} demonstrations, "
                         f"got {held_out}")
    features, k = dataset.make_features(), config.n_components
    ridge = _relative_ridge(stats, config.coef_ridge)
    rows, online, _ = _stream(stats, features, k, ridge, config.seed, batch_size, n_init)
    # Held out: stream the first N − held_out, score on the rest.
    n_stream = len(stats) - held_out
    _, online_part, batch_part = _stream(stats[np.arange(n_stream)], features, k, ridge,
                                         config.seed, batch_size, n_init)
    unseen = stats[np.arange(n_stream, len(stats))]
    batch_unseen = _loss(unseen, batch_part.components_, ridge)
    solvers = {}
    for solver, model in online.items():
        unseen_loss = _loss(unseen, online_part[solver].components_, ridge)
        solvers[solver] = {
            "final_ratio": rows[-1][f"{solver}_ratio"],
            "within_target": rows[-1][f"{solver}_ratio"] <= TARGET_RATIO,
            "held_out_loss": unseen_loss, "held_out_ratio": unseen_loss / batch_unseen,
            "state_bytes": model.state_nbytes_,
            "params": {name: getattr(model, name) for name in
                       (("forget", "inner_iter") if solver == "surrogate" else ("flat_ridge",))}}
    return {"noise": noise, "batch_size": batch_size, "n_init": n_init, "rows": rows,
            "solvers": solvers, "target_ratio": TARGET_RATIO,
            "held_out": {"n_stream": n_stream, "n_held_out": held_out,
                         "batch_loss": batch_unseen}}


def plot_online(section, path):
    """Loss over the demonstrations seen, online against batch, and the memory each keeps."""
    import matplotlib.pyplot as plt
    rows, solvers = section["rows"], section["solvers"]
    n = [r["n_seen"] for r in rows]
    label = {"surrogate": "online, surrogate (Mairal et al.)", "moments": "online, moments"}
    fig, (ax, mem) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for marker, solver in zip("s^", SOLVERS):
        ax.plot(n, [r[f"{solver}_ratio"] for r in rows], marker + "-", color=COLORS[solver],
                label=f"{label[solver]}; held out ×{solvers[solver]['held_out_ratio']:.3f}")
    ax.axhline(1.0, color="k", lw=0.8, label="batch, refitted on all seen")
    ax.axhline(section["target_ratio"], color="k", ls="--", lw=0.8, label="target")
    ax.set_xlabel("demonstrations seen")
    ax.set_ylabel("online loss / batch loss (eq. 5, over those seen)")
    ax.legend(fontsize=8)
    mem.plot(n, [r["batch_stats_bytes"] / 1e6 for r in rows], "o-", color="k",
             label="batch statistics")
    for marker, solver in zip("s^", SOLVERS):
        mem.plot(n, [r[f"{solver}_state_bytes"] / 1e6 for r in rows], marker + "-",
                 color=COLORS[solver],
                 label=f"{label[solver]} state")
    mem.set_xlabel("demonstrations seen")
    mem.set_ylabel("memory (MB)")
    mem.legend(fontsize=8)
    held = section["held_out"]
    fig.suptitle(f"Online learning (observation noise σ = {section['noise']:g}, batches of "
                 f"{section['batch_size']}; held out: {held['n_held_out']} demonstrations "
                 f"after streaming {held['n_stream']})")
    fig.savefig(path, dpi=110)
    plt.close(fig)
