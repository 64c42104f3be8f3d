"""Online learning: the dictionary updated as demonstrations arrive, against the batch learner.

Demonstrations arrive in batches. After each, the three online solvers (``ifc.online``) and a
batch learner refitted on everything seen so far are scored by the loss of eq. 5 over
all demonstrations seen (coefficients re-inferred on each dictionary). The online learners'
state has a fixed size; the batch learner keeps every demonstration's statistics.

The batch learner's training loss partly fits the noise. A second run streams all but the
last ``held_out`` demonstrations and scores every dictionary on those it never saw.
Demonstrations with no usable transition (held at the box's wall throughout) are left out of
both, and counted (``n_unusable``).
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import DictionaryLearner, dictionary_loss, infer_coefficients
from ifc_bench.ifc.online import OnlineDictionaryLearner

from .. import streams
from ..observation import response_of, train_stats
from ..plotting import plt, save_figure
from ..stats import summarize

__all__ = ["FIGURE", "TITLE", "run_online", "run", "plot_online", "summary"]

FIGURE, TITLE = "fig8_online.png", "Online learning against the batch learner"

TARGET_RATIO = 1.05
NOISE_STREAM = streams.ONLINE_DRAWS
"""The noise draws' first index in ``train_stats`` (``streams``)."""
SOLVERS = ("recursive", "surrogate", "moments")
COLORS = {"recursive": "C3", "surrogate": "C1", "moments": "C2"}
PARAMS = {"recursive": ("damping", "flat_ridge"), "surrogate": ("forget", "inner_iter"),
          "moments": ("flat_ridge",)}


def _loss(stats, dictionary, ridge):
    return dictionary_loss(stats, dictionary, infer_coefficients(stats, dictionary, ridge))


def _stream(stats, features, k, ridge, seed, batch_size, n_init, curves=True):
    """Feed ``stats`` in batches to each solver. With ``curves``, one row per batch, the batch
    learner refitted on all seen; without, it is fitted once, at the end. Returns (rows, the
    online learners, the last batch learner)."""
    online = {s: OnlineDictionaryLearner(features, k, solver=s, ridge=ridge, random_state=seed)
              for s in SOLVERS}
    rows = []
    for start in range(0, len(stats), batch_size):
        stop = min(start + batch_size, len(stats))
        for model in online.values():
            model.partial_fit(stats[np.arange(start, stop)])
        if not (curves or stop == len(stats)):
            continue
        seen = stats[np.arange(stop)]
        batch = DictionaryLearner(features, min(k, stop), ridge=ridge, n_init=n_init,
                                  random_state=seed).fit(seen)
        row = {"n_seen": stop, "batch_loss": batch.loss_,
               "batch_stats_bytes": int(sum(getattr(seen, f).nbytes for f in
                                            ("gram", "moment", "yy", "n_samples")))}
        for solver, model in online.items():
            loss = _loss(seen, model.components_, ridge)
            row.update({f"{solver}_loss": loss, f"{solver}_ratio": loss / batch.loss_,
                        f"{solver}_state_bytes": model.state_nbytes_})
        rows.append(row)
    return rows, online, batch


def _draw(dataset, config, noise, index, batch_size, n_init, held_out):
    """One noise draw: the curves over the whole stream, and the held-out scores."""
    stats = train_stats(dataset, noise, NOISE_STREAM + index, config.seed, response_of(dataset))
    # a demonstration held at the box's wall throughout has no transition to learn from, and
    # partial_fit refuses it: streamed without them (their count goes into the section)
    usable = np.flatnonzero(stats.n_samples > 0)
    n_unusable = len(stats) - len(usable)
    stats = stats[usable]
    if not 0 < held_out < len(stats):
        raise ValueError(f"held_out: expected 0 < held_out < {len(stats)} demonstrations, "
                         f"got {held_out}")
    features, k = dataset.make_features(), config.n_components
    ridge = stats.relative_ridge(config.coef_ridge)
    rows, online, _ = _stream(stats, features, k, ridge, config.seed, batch_size, n_init)
    n_stream = len(stats) - held_out
    _, online_part, batch_part = _stream(stats[np.arange(n_stream)], features, k, ridge,
                                         config.seed, batch_size, n_init, curves=False)
    unseen = stats[np.arange(n_stream, len(stats))]
    batch_unseen = _loss(unseen, batch_part.components_, ridge)
    held = {"batch_loss": batch_unseen}
    for solver, model in online_part.items():
        held[f"{solver}_loss"] = _loss(unseen, model.components_, ridge)
        held[f"{solver}_ratio"] = held[f"{solver}_loss"] / batch_unseen
    return {"noise_stream": NOISE_STREAM + index, "n_unusable": n_unusable, "rows": rows,
            "held_out": held}, online


def run_online(dataset, config, batch_size=20, noise=0.0005, n_init=2, held_out=40, n_draws=5):
    """Loss curves of the online solvers and the batch learner over ``n_draws`` draws of the
    observation noise (a JSON-able dict)."""
    if isinstance(n_draws, bool) or not isinstance(n_draws, int) or n_draws < 1:
        raise ValueError(f"n_draws: expected an int >= 1, got {n_draws!r}")
    draws, online = [], None
    for index in range(n_draws):
        draw, models = _draw(dataset, config, noise, index, batch_size, n_init, held_out)
        draws.append(draw)
        online = online or models
    solvers = {}
    for solver, model in online.items():
        final = [d["rows"][-1][f"{solver}_ratio"] for d in draws]
        unseen = [d["held_out"][f"{solver}_ratio"] for d in draws]
        solvers[solver] = {
            "final_ratios": final,
            **summarize(final, "final_ratio", seed=config.seed),
            "within_target": bool(max(final) <= TARGET_RATIO),
            "held_out_ratios": unseen,
            **summarize(unseen, "held_out_ratio", seed=config.seed),
            "state_bytes": model.state_nbytes_,
            "params": {name: getattr(model, name) for name in PARAMS[solver]}}
    n = draws[0]["rows"][-1]["n_seen"]
    return {"noise": noise, "batch_size": batch_size, "n_init": n_init, "n_draws": n_draws,
            "default_solver": OnlineDictionaryLearner(dataset.make_features()).solver,
            "solvers": solvers, "target_ratio": TARGET_RATIO, "draws": draws,
            "held_out": {"n_stream": n - held_out, "n_held_out": held_out},
            "n_unusable": draws[0]["n_unusable"]}


def plot_online(section, path):
    """Online / batch loss over the demonstrations seen (mean over the noise draws, band from
    the lowest to the highest), and the memory each learner keeps."""
    draws, solvers = section["draws"], section["solvers"]
    rows = draws[0]["rows"]
    n = [r["n_seen"] for r in rows]
    label = {"recursive": "online, recursive Gauss–Newton (default)",
             "surrogate": "online, surrogate (Mairal et al.)", "moments": "online, moments"}
    fig, (ax, mem) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for marker, solver in zip("Ds^", SOLVERS):
        ratios = np.array([[r[f"{solver}_ratio"] for r in d["rows"]] for d in draws])
        v = solvers[solver]
        ax.plot(n, ratios.mean(0), marker + "-", color=COLORS[solver],
                label=f"{label[solver]}: final ×{v['final_ratio_mean']:.3f}, held out "
                      f"×{v['held_out_ratio_mean']:.3f}")
        ax.fill_between(n, ratios.min(0), ratios.max(0), color=COLORS[solver], alpha=0.2)
    ax.axhline(1.0, color="k", lw=0.8, label="batch, refitted on all seen")
    ax.axhline(section["target_ratio"], color="k", ls="--", lw=0.8, label="target")
    ax.set_xlabel("demonstrations seen")
    ax.set_ylabel("online loss / batch loss (eq. 5, over those seen)")
    ax.set_title(f"mean of {len(draws)} noise draws; band: lowest to highest")
    ax.legend(fontsize=7)
    mem.plot(n, [r["batch_stats_bytes"] / 1e6 for r in rows], "o-", color="k",
             label="batch statistics")
    for marker, solver in zip("Ds^", SOLVERS):
        mem.plot(n, [r[f"{solver}_state_bytes"] / 1e6 for r in rows], marker + "-",
                 color=COLORS[solver], label=f"{label[solver]} state")
    mem.set_xlabel("demonstrations seen")
    mem.set_ylabel("memory (MB)")
    mem.legend(fontsize=7)
    held = section["held_out"]
    fig.suptitle(f"Online learning (observation noise σ = {section['noise']:g}, batches of "
                 f"{section['batch_size']}; held out: {held['n_held_out']} demonstrations "
                 f"after streaming {held['n_stream']})")
    save_figure(fig, path)


def run(rep, quick=False, progress=None):
    """The section of results.json for the reproduction ``rep`` (``beyond.source``)."""
    return run_online(rep.dataset, rep.config, batch_size=10 if quick else 20,
                      n_init=1 if quick else 2, held_out=10 if quick else 40,
                      n_draws=2 if quick else 5)


def summary(section):
    """The report's sentence: each solver's final and held-out ratio, and its memory."""
    s = section
    last, held, default = s["draws"][0]["rows"][-1], s["held_out"], s["default_solver"]
    solvers = sorted(s["solvers"].items(), key=lambda item: item[0] != default)
    d = s["solvers"][default]
    lo, hi = d["final_ratio_ci95"]
    return (f"After all {last['n_seen']} demonstrations the default "
            f"{default} solver's loss over them is {d['final_ratio_mean']:.3f}× the "
            f"batch learner's (95% CI {lo:.3f}–{hi:.3f} over {s['n_draws']} noise "
            f"draws; target ≤ {s['target_ratio']} in every draw: "
            f"{'met' if d['within_target'] else 'not met'}), in "
            f"{d['state_bytes'] / 1e3:.0f} kB of state against "
            f"{last['batch_stats_bytes'] / 1e3:.0f} kB of batch statistics; "
            + ", ".join(f"{name} {v['final_ratio_mean']:.3f}× "
                        f"({v['state_bytes'] / 1e3:.0f} kB)"
                        for name, v in solvers[1:])
            + f". On the last {held['n_held_out']} demonstrations, held out after "
            f"streaming the first {held['n_stream']}: " + ", ".join(
                f"{name} {v['held_out_ratio_mean']:.3f}×" for name, v in solvers)
            + "." + (f" {s['n_unusable']} demonstrations held at the box's wall throughout, "
                     f"with no transition to learn from, were left out."
                     if s.get("n_unusable") else ""))
