"""Online learning: the dictionary updated as demonstrations arrive, against the batch learner.

Demonstrations arrive in batches. After each, the online learner (``ifc.online``) and a batch
learner refitted on everything seen so far are both scored by the loss of equation 5 over
all demonstrations seen (coefficients re-inferred on each dictionary). The online learner's
state has a fixed size; the batch learner keeps every demonstration's statistics.
"""

from __future__ import annotations

import numpy as np

from ifc import DictionaryLearner, dictionary_loss, infer_coefficients
from ifc.online import OnlineDictionaryLearner

from .experiments import _relative_ridge, _train_stats, response_of

__all__ = ["run_online", "plot_online"]

TARGET_RATIO = 1.05


def run_online(dataset, config, batch_size=20, noise=0.0005, n_init=2):
    """Loss curves of the online and batch learners (a JSON-able dict)."""
    stats = _train_stats(dataset, noise, 30, config.seed, response_of(dataset))
    features, k = dataset.make_features(), config.n_components
    ridge = _relative_ridge(stats, config.coef_ridge)
    online = OnlineDictionaryLearner(features, k, ridge=ridge, random_state=config.seed)
    rows = []
    for stop in range(batch_size, len(stats) + batch_size, batch_size):
        stop = min(stop, len(stats))
        online.partial_fit(stats[np.arange(stop - batch_size, stop)])
        seen = stats[np.arange(stop)]
        batch = DictionaryLearner(features, min(k, stop), ridge=ridge, n_init=n_init,
                                  random_state=config.seed).fit(seen)
        online_loss = dictionary_loss(seen, online.components_,
                                      infer_coefficients(seen, online.components_, ridge))
        rows.append({"n_seen": stop, "online_loss": online_loss, "batch_loss": batch.loss_,
                     "ratio": online_loss / batch.loss_,
                     "online_state_bytes": int(online.quadratic_.nbytes + online.linear_.nbytes
                                               + online.components_.nbytes),
                     "batch_stats_bytes": int(sum(getattr(seen, f).nbytes for f in
                                                  ("gram", "moment", "yy", "n_samples")))})
        if stop == len(stats):
            break
    last = rows[-1]
    return {"noise": noise, "batch_size": batch_size, "rows": rows,
            "final_ratio": last["ratio"], "target_ratio": TARGET_RATIO,
            "within_target": last["ratio"] <= TARGET_RATIO,
            "forget": online.forget, "inner_iter": online.inner_iter}


def plot_online(section, path):
    """Loss over the demonstrations seen, online against batch, and the memory each keeps."""
    import matplotlib.pyplot as plt
    rows = section["rows"]
    n = [r["n_seen"] for r in rows]
    fig, (ax, mem) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    ax.plot(n, [r["batch_loss"] for r in rows], "o-", label="batch, refitted on all seen")
    ax.plot(n, [r["online_loss"] for r in rows], "s-", label="online, partial_fit per batch")
    ax.set_xlabel("demonstrations seen")
    ax.set_ylabel("loss (eq. 5) over the demonstrations seen")
    ax.set_title(f"final online / batch = {section['final_ratio']:.3f} "
                 f"(target ≤ {section['target_ratio']})")
    ax.legend(fontsize=8)
    mem.plot(n, [r["batch_stats_bytes"] / 1e6 for r in rows], "o-", label="batch statistics")
    mem.plot(n, [r["online_state_bytes"] / 1e6 for r in rows], "s-", label="online state")
    mem.set_xlabel("demonstrations seen")
    mem.set_ylabel("memory (MB)")
    mem.legend(fontsize=8)
    fig.suptitle(f"Online learning (observation noise σ = {section['noise']:g}, batches of "
                 f"{section['batch_size']})")
    fig.savefig(path, dpi=110)
    plt.close(fig)
