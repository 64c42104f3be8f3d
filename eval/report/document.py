"""report.md and report.html: the results' tables beside the paper's, the figures and the videos.

Both are rendered from one list of blocks, so they always say the same thing.
"""

from __future__ import annotations

import html
import math

from ..beyond import SECTIONS, summary_lines
from ..paper import METHODS, PAIRS, PAPER, STAND_STILL

__all__ = ["Bold", "report_blocks", "render_markdown", "render_html", "markdown_of", "html_of"]

_METHOD_NAMES = {"flat": "flat imitator", "flat_roughness": "flat imitator + roughness prior",
                 "from_coefficients": "dictionary from coefficients (4.1)",
                 "full": "full dictionary learner",
                 "oracle": "demonstrator's dictionary (oracle)",
                 "behavior_cloning": "behavior cloning", STAND_STILL: "stand still (reference)"}


def _chosen(exp42):
    """The hyperparameters table of one level: method, chosen setting, its validation score."""
    rows = []
    # the noise model is named only where validation had more than least squares to choose from
    models = {row["params"].get("position_noise", 0.0) for method in METHODS
              for row in exp42["validation"][method]}
    for method in METHODS:
        chosen = exp42["hyperparameters"][method]
        tried = exp42["validation"][method]
        score = min(row["score"] for row in tried)
        rows.append([_METHOD_NAMES[method],
                     ", ".join(f"{name.replace('_', ' ')} {value:g}"
                               for name, value in chosen.items()
                               if name != "position_noise" or models != {0.0}),
                     f"{_fmt(score)} (of {len(tried)} settings)"])
    return ("table", ["method", "chosen on the validation split", "validation field error"],
            rows)


_REFERENCES = ("oracle", STAND_STILL)
"""Rows shown for reference and never marked best: the demonstrator's own atoms, and stillness."""


class Bold(str):
    """A table cell shown bold in both renderings (a column's best, a row's largest)."""


def _fmt(value):
    """The reports' one number format: 3 significant digits, trailing zeros kept; scientific
    (1.23e-05) below 0.001 and from 10,000 up."""
    if value is None:
        return "n/a"
    if value == 0:
        return "0"
    value = float(f"{value:.3g}")
    if not 1e-3 <= abs(value) < 1e4:
        return f"{value:.2e}"
    return f"{value:.{max(0, 2 - math.floor(math.log10(abs(value))))}f}"


def _mark_best(rows, names):
    """Bold, in every column but the first, the lowest mean among the rows that are not
    references; rows tied at the printed precision are all marked."""
    for col in range(1, len(rows[0])):
        means = {i: float(rows[i][col].split()[0]) for i, name in enumerate(names)
                 if name not in _REFERENCES and rows[i][col].split()[0] != "n/a"}
        best = min(means.values(), default=None)
        for i, mean in means.items():
            if mean == best:
                rows[i][col] = Bold(rows[i][col])
    return rows


def _cell(summary, prefix):
    lo, hi = summary[f"{prefix}_ci95"]
    return (f"{_fmt(summary[f'{prefix}_mean'])} [{_fmt(lo)}, {_fmt(hi)}] "
            f"(median {_fmt(summary[f'{prefix}_median'])})")


def _ratio(r):
    """A paired ratio with its bootstrap 95% CI."""
    if r["ratio"] is None:
        return "n/a"
    return f"{_fmt(r['ratio'])} [{_fmt(r['ci95'][0])}, {_fmt(r['ci95'][1])}]"


def report_blocks(results, figures=(), videos=()):
    """The report as blocks: ("h1"|"h2"|"h3"|"p", text), ("table", header, rows),
    ("figure", title, path), ("video", title, mp4 path, poster png path)."""
    config = results["config"]
    levels = results["levels"]
    default = levels[0]
    blocks = [
        ("h1", "ifc-bench: Mangin & Oudeyer (2012) on a MuJoCo body"),
        ("p", f"{config['n_train']} training demonstrations of {config['n_steps']} control "
              f"steps (δt = {results['dataset']['dt']:g} s) recorded from the MuJoCo slider "
              f"({results['dataset']['env_id']}), λ = {config['lam']:g}, seed {config['seed']}; "
              f"{100 * results['dataset']['masked_fraction']:.1f}% of the transitions touched a "
              "wall and were masked. Errors are mean [95% bootstrap CI of the mean] (median) "
              "over tasks and starts, to 3 significant digits (scientific below 0.001; the "
              "paper's values as it prints them). rel L2 is the paper's ‖q − q̂‖/‖q‖; disp L2 is "
              "‖q − q̂‖/‖q − q₀‖, which staying still cannot make small."),
        ("h2", f"Experiment 4.1: the dictionary from known coefficients "
               f"(noise {default['noise']:g})"),
    ]
    rows = []
    for split in ("train", "test"):
        ours = default["experiment_4_1"][split]
        paper = PAPER["experiment_4_1"][split]["rel_l2_mean"]
        rows.append([split, f"{paper}", _cell(ours, "rel_l2"), _cell(ours, "disp_l2")])  # paper: verbatim
    for split in ("train", "test"):
        ours = default["experiment_4_1"]["first_order_model"][split]
        paper = PAPER["experiment_4_1"][split]["rel_l2_mean"]
        rows.append([f"{split}, first-order model", f"{paper}", _cell(ours, "rel_l2"),
                     _cell(ours, "disp_l2")])
    blocks.append(("table", ["set", "paper rel L2 (mean)", "ours rel L2", "ours disp L2"], rows))
    taps = results["dataset"].get("velocity_response") or [1.0]
    blocks.append(("p", "The learners model the body's actuator: the velocity realized over a "
                        "control step is Σ_k h_k u_(t−k), with taps h = "
                        f"({', '.join(_fmt(h) for h in taps[:4])}, …) measured from the "
                        "MuJoCo model's impulse response. The first-order rows fit the paper's "
                        "model, dq/dt = −λJᵀβ at once, on the same data."))
    exact = default["experiment_4_1"]["atom_relative_error"]
    first = default["experiment_4_1"]["first_order_model"]["atom_relative_error"]
    blocks.append(("p", "Why the servo model's errors are near zero: the body's servo is linear, "
                        "so eq. 2 with its taps holds exactly and 4.1 is one least-squares "
                        "solve; this is an exact-model result, not better learning. Each atom's "
                        "error ‖d̂ − d‖/‖d‖ is at most "
                        f"{_fmt(max(exact))} with the servo model, and "
                        f"{_fmt(min(first))}–{_fmt(max(first))} with the first-order model, "
                        "whose trajectory errors look small."))
    cos = default["experiment_4_1"]["dictionary"]["cosine"]
    blocks.append(("p", "Learned atoms against the demonstrator's, after matching: cosine "
                        f"similarity {', '.join(f'{c:.4f}' for c in cos)}."))
    blocks += [("h2", "Experiment 4.2: imitation of a task seen once"),
               ("p", "The paper reports no numbers here. Same start: from the demonstrator's "
                     f"start; new start: from {config['n_new_starts']} random starts per task. "
                     "Behavior cloning regresses the recorded commands, which carry no "
                     "observation noise; the other methods see only the (noisy) positions. "
                     "The policy-field error compares the commanded velocity field with the "
                     "demonstrator's over a grid of the whole state square, "
                     "√(mean ‖v̂ − v‖²) / √(mean ‖v‖²) per task: 0 is exact, standing "
                     "still scores 1. The stand-still row is what never moving scores. "
                     "Every method's hyperparameters are chosen by one rule at each noise "
                     f"level: {100 * config['validation_fraction']:g}% of the training "
                     "demonstrations are held out, each is imitated as a task seen once, and "
                     "the setting with the lowest mean policy-field error wins; the learners "
                     "are then refitted on all the training demonstrations. Test tasks never "
                     "touch the choice. The dictionary methods infer coefficients with an "
                     "empirical-Bayes Gaussian prior fitted on their training coefficients; "
                     "the oracle does so on the demonstrator's own dictionary.")]
    for level in levels:
        blocks.append(("h3", f"Observation noise σ = {level['noise']:g}"))
        rows = []
        exp42 = level["experiment_4_2"]
        for method in (*METHODS, STAND_STILL):
            r = exp42[method]
            rows.append([_METHOD_NAMES[method], _cell(r["policy_field"], "field_error"),
                         _cell(r["same_start"], "rel_l2"), _cell(r["same_start"], "disp_l2"),
                         _cell(r["new_start"], "rel_l2"), _cell(r["new_start"], "disp_l2")])
        blocks.append(("table", ["method", "policy-field error", "same start rel L2",
                                 "same start disp L2", "new start rel L2", "new start disp L2"],
                       _mark_best(rows, [*METHODS, STAND_STILL])))
        blocks.append(("p", "Bold: the lowest mean of each column (lower is better) among the "
                            "five learned methods; methods tied at the printed precision are "
                            "all bold. The oracle (the demonstrator's own dictionary) and "
                            "stand still are references, never marked."))
        blocks.append(("table", ["paired ratio of means", "policy-field error",
                                 "new start rel L2"],
                       [[f"{_METHOD_NAMES[a]} ÷ {_METHOD_NAMES[b]}",
                         _ratio(exp42["ratios"][f"{a}/{b}"]["policy_field"]),
                         _ratio(exp42["ratios"][f"{a}/{b}"]["new_start_rel_l2"])]
                        for a, b in PAIRS]))
        blocks.append(_chosen(exp42))
        fit = level["experiment_4_2"]["full"]["fit"]
        angles = fit["dictionary"]["principal_angles_deg"]
        policy = fit["dictionary"]["principal_angles_deg_policy_metric"]
        blocks.append(("p", f"Full learner: {fit['n_iter']} iterations, loss/‖Y‖² = "
                            f"{_fmt(fit['relative_loss'])}; principal angles to the "
                            f"demonstrator's span {', '.join(f'{a:.1f}°' for a in angles)} "
                            "(in the policy metric M = mean JJᵀ: "
                            f"{', '.join(f'{a:.1f}°' for a in policy)})."))
    beyond = summary_lines(results)
    if beyond:
        blocks.append(("h2", "Beyond the paper"))
        for name, line in beyond:
            blocks += [("h3", SECTIONS[name].title), ("p", line)]
    if figures:
        blocks.append(("h2", "Figures"))
        blocks += [("figure", title, path) for title, path in figures]
    if videos:
        blocks.append(("h2", "Videos"))
        blocks.append(("p", "Each video: the task's cost on the floor (blue low, red high), "
                            "each method's mass and trail in its colour, the demonstrator's "
                            "trail in black and its position as a black ring, on top; the "
                            "panel beside gives the time and the legend. The still is the "
                            "video's last frame."))
        blocks += [("video", title, mp4, poster) for title, mp4, poster in videos]
    blocks += [("h2", "Versions"),
               ("p", ", ".join(f"{k} {v}" for k, v in results["versions"].items()))]
    return blocks


def render_markdown(results, figures=(), videos=()):
    """report.md's text."""
    return markdown_of(report_blocks(results, figures, videos))


def markdown_of(blocks):
    """Markdown of report blocks (``report_blocks``'s kinds); a ``Bold`` cell is bold."""
    lines = []
    for block in blocks:
        kind = block[0]
        if kind in ("h1", "h2", "h3"):
            lines += ["#" * int(kind[1]) + " " + block[1], ""]
        elif kind == "p":
            lines += [block[1], ""]
        elif kind == "table":
            header, rows = block[1], block[2]
            lines.append("| " + " | ".join(header) + " |")
            lines.append("| " + " | ".join("---" for _ in header) + " |")
            lines += ["| " + " | ".join(f"**{c}**" if isinstance(c, Bold) else c for c in row)
                      + " |" for row in rows]
            lines.append("")
        elif kind == "figure":
            lines += [f"![{block[1]}]({block[2]})", ""]
        elif kind == "video":
            lines += [f"[![{block[1]} (still: its last frame)]({block[3]})]({block[2]})",
                      "", f"{block[1]}: [MP4]({block[2]})", ""]
    return "\n".join(lines)


_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.6em; text-align: left; }
th { background: #eee; }
figure { margin: 1.5em 0; }
img, video { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #555; }
"""


def render_html(results, figures=(), videos=()):
    """report.html: one page, no server needed; figures and videos by relative path."""
    return html_of(report_blocks(results, figures, videos), "ifc-bench report")


def html_of(blocks, title):
    """One HTML page of report blocks, titled ``title``; a ``Bold`` cell is bold."""
    e = html.escape
    body = []
    for block in blocks:
        kind = block[0]
        if kind in ("h1", "h2", "h3", "p"):
            body.append(f"<{kind}>{e(block[1])}</{kind}>")
        elif kind == "table":
            head = "".join(f"<th>{e(h)}</th>" for h in block[1])
            rows = "".join("<tr>" + "".join(f"<td><strong>{e(c)}</strong></td>"
                                            if isinstance(c, Bold) else f"<td>{e(c)}</td>"
                                            for c in row) + "</tr>" for row in block[2])
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        elif kind == "figure":
            body.append(f'<figure><img src="{e(block[2])}" alt="{e(block[1])}">'
                        f"<figcaption>{e(block[1])}</figcaption></figure>")
        elif kind == "video":
            body.append(f'<figure><video src="{e(block[2])}" controls loop muted '
                        f'preload="none" poster="{e(block[3])}"></video>'
                        f'<figcaption>{e(block[1])} (<a href="{e(block[3])}">still</a>)'
                        "</figcaption></figure>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{e(title)}</title>"
            f"<style>{_STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
