"""A sweep's figure (each method's error against each axis, with bands) and its report section."""

from __future__ import annotations

import numpy as np

from ..files import atomic_write
from ..plotting import METHOD_LABELS, panel_grid, plt
from .aggregate import METRICS, along

__all__ = ["FIGURE", "plot_sweep", "report_section", "write_report"]

FIGURE = "fig_sweep.png"
_AXIS_LABELS = {"noise": "observation noise σ (state units)", "n_train": "training demonstrations N",
                "n_steps": "control steps per trajectory T", "n_components": "primitives K"}
_METRIC_LABELS = {"field_error": "policy-field error", "new_start_rel_l2": "new-start rel L2"}


def _swept(sweep):
    return [a for a in _AXIS_LABELS if len(sweep["axes"][a]) > 1]


def plot_sweep(sweep, path, metric="field_error"):
    """One panel per swept axis, the others at the base: each method's mean over seeds with
    its 95% band; one panel of the methods at the base point if no axis is swept. One row of
    panels per body (a categorical axis: the bodies are not on one curve)."""
    axes = list(sweep.get("curves") or {}) or _swept(sweep) or ["noise"]
    bodies = sweep["axes"]["body"]
    fig, grid = panel_grid(len(bodies), len(axes), 5.2)
    for body, panels in zip(bodies, grid):
        for ax, axis in zip(panels, axes):
            _plot_curve(ax, sweep, along(sweep, axis, body), axis, metric)
            others = ", ".join(f"{k} = {v:g}" for k, v in sweep["base"].items()
                               if k not in (axis, "body"))
            ax.set_title(f"{body}: {others}", fontsize=9)
    grid[0][0].legend(fontsize=8)
    n_seeds = max((len(g["seeds"]) for g in sweep["groups"]), default=0)
    # two lines: one panel is narrower than the title
    fig.suptitle(f"Sweep: 4.2's {_METRIC_LABELS[metric]}\nbands: 95% t-interval over "
                 f"{n_seeds} seed(s)")
    atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)


def _plot_curve(ax, sweep, curve, axis, metric):
    """Each method's mean along ``curve`` (groups), with its band."""
    x = np.array([g[axis] for g in curve], dtype=float)
    for method in sweep["methods"]:
        bands = [g[metric][method] for g in curve]
        if not bands or any(b["mean"] is None for b in bands):
            continue
        line, = ax.plot(x, [b["mean"] for b in bands], "o-",
                        label=METHOD_LABELS.get(method, method.replace("_", " ")))
        ax.fill_between(x, [b["ci95"][0] for b in bands], [b["ci95"][1] for b in bands],
                        color=line.get_color(), alpha=0.2)
    if axis == "noise":
        ax.set_xscale("symlog", linthresh=1e-4)
    elif len(x) and x.min() > 0 and x.max() / x.min() > 5:
        ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(_AXIS_LABELS[axis])
    ax.set_ylabel(f"{_METRIC_LABELS[metric]} (mean over test tasks)")
    ax.grid(alpha=0.3)


def _fmt(band):
    if band["mean"] is None:
        return "n/a"
    return f"{band['mean']:.3g} [{band['ci95'][0]:.3g}, {band['ci95'][1]:.3g}]"


def _noise_models(sweep):
    ratios = sweep.get("position_noise", [0.0])          # absent before --position-noise
    if list(ratios) == [0.0]:
        return ""
    return (" Each cost method chose its noise model on validation among r = "
            + ", ".join(f"{r:g}" for r in ratios) + " (`ifc.demo_stats`).")


def _span(values):
    """The range of per-seed values, "min–max" to 2 decimals; nulls are counted, not dropped."""
    finite = [v for v in values if v is not None]
    if not finite:
        return "n/a"
    text = f"{min(finite):.2f}–{max(finite):.2f}" if len(finite) > 1 else f"{finite[0]:.2f}"
    return text + (f" ({len(values) - len(finite)} n/a)" if len(finite) < len(values) else "")


def _targets_table(sweep):
    """Issue 10's targets, per group at its noise levels: the seeds that meet each bound at
    the upper end of the paired interval, the ratios and those upper ends."""
    rows = [(g, pair, t) for g in sweep["groups"] for pair, t in g["targets"].items()]
    if not rows:
        return []
    lines = ["### issue 10's targets", "",
             "A target holds on a seed when the upper end of the paired bootstrap 95% interval "
             "of its ratio (over the cell's test tasks) is at most the bound.", "",
             "| body | σ | N | T | K | ratio | metric | bound | seeds met | ratios | upper ends |",
             "| --- " * 11 + "|"]
    for g, pair, t in rows:
        lines.append(f"| {g['body']} | {g['noise']:g} | {g['n_train']} | {g['n_steps']} | "
                     f"{g['n_components']} | {pair.replace('/', ' ÷ ')} | {t['metric']} | "
                     f"{t['bound']:g} | {t['n_met']} of {len(t['upper_per_seed'])} | "
                     f"{_span(t['ratio_per_seed'])} | {_span(t['upper_per_seed'])} |")
    return lines + [""]


def report_section(sweep) -> str:
    """The report's sweep section, markdown: per group, each method's mean over seeds and its
    95% t-interval, for both metrics; then issue 10's targets where a group has them."""
    lines = ["## Sweep", "",
             f"{sweep['n_completed']} of {sweep['n_cells']} cells completed"
             + (f"; failed: {', '.join(sweep['failed'])} (tracebacks in failed/)"
                if sweep["failed"] else "") + f". Preset: {sweep['preset'] or 'none'}. Each "
             "value is the mean over seeds of a cell's mean over its test tasks, with the 95% "
             "t-interval across seeds." + _noise_models(sweep), "", f"![sweep]({FIGURE})", ""]
    for metric in METRICS:
        lines += [f"### {_METRIC_LABELS[metric]}", "",
                  "| body | σ | N | T | K | seeds | " + " | ".join(sweep["methods"]) + " |",
                  "| --- " * (6 + len(sweep["methods"])) + "|"]
        for g in sweep["groups"]:
            lines.append(f"| {g['body']} | {g['noise']:g} | {g['n_train']} | {g['n_steps']} | "
                         f"{g['n_components']} | {len(g['seeds'])} | "
                         + " | ".join(_fmt(g[metric][m]) for m in sweep["methods"]) + " |")
        lines.append("")
    return "\n".join(lines + _targets_table(sweep))


def write_report(folder, sweep):
    """The folder's report.md with its sweep section, and the figure beside it."""
    plot_sweep(sweep, folder / FIGURE)
    text = "# ifc-bench sweep\n\n" + report_section(sweep) + "\n"
    atomic_write(folder / "report.md", lambda f: f.write(text.encode()))
