"""The LASA report: report.md and report.html from results.json's sections, as blocks."""

from __future__ import annotations

import numpy as np

from ..report.document import Bold, html_of, markdown_of
from .figures import FIGURES, LABELS
from .loso import METHODS, METRICS

__all__ = ["report_blocks", "render_markdown", "render_html"]

UNITS = {"velocity_rmse": "m/s", "velocity_relative": "÷ demo speed", "dtw": "m",
         "swept_area": "m²", "displacement_l2": "÷ travel"}


def _f(x):
    return f"{x:.3g}"


def _representability(section):
    grids = {g: section["grids"][g] for g in sorted(section["grids"], key=int)}
    rows = []
    for g, entry in grids.items():
        grad = np.array([r["gradient"] for r in entry["shapes"].values()])
        pol = np.array([r["policy"] for r in entry["shapes"].values()])
        rows.append([f"{g}×{g}", str(entry["n_features"]), _f(np.median(grad)), _f(grad.max()),
                     _f(np.median(pol)), _f(pol.max()), f"{entry['gram_bytes_per_demo']:,}"])
    head = ["grid", "F", "gradient: median", "gradient: worst", "policy: median",
            "policy: worst", "ΦᵀΦ bytes per demo"]
    first = next(iter(grids))
    per_shape = [[name, _f(grids[first]["shapes"][name]["gradient"]),
                  _f(grids[first]["shapes"][name]["policy"]),
                  *(_f(grids[g]["shapes"][name]["gradient"]) for g in list(grids)[1:]),
                  str(sum(section["crossings"][name]))]
                 for name in grids[first]["shapes"]]
    head2 = ["shape", f"gradient {first}×{first}", f"policy {first}×{first}",
             *(f"gradient {g}×{g}" for g in list(grids)[1:]), "self-crossings (7 demos)"]
    return [("h2", "Can a gradient field of an RBF cost draw the shapes?"),
            ("p", "Relative velocity error of one field per shape fitted on its own 7 "
                  "demonstrations (1 = standing still)."),
            ("table", head, rows), ("table", head2, per_shape)]


def _per_shape(section):
    rows = [[name, *(_f(np.mean(entry["flat"][m])) for m in METRICS),
             _f(np.mean(entry["stand_still"]["dtw"]))] for name, entry in section.items()]
    return [("h2", "Per shape: one potential from 6 demonstrations imitating the 7th"),
            ("table", ["shape", *(f"flat: {m}" for m in METRICS), "stand still: dtw"], rows)]


def _loso(section):
    summary = section["summary"]
    blocks = [("h2", "Leave one shape out: a shape seen once, primitives from the other 29")]
    for metric in METRICS:
        dist = summary[metric]["distribution"]
        rows = [[LABELS[m], _f(dist[m]["mean"]), _f(dist[m]["median"]),
                 f"{_f(dist[m]['q25'])}–{_f(dist[m]['q75'])}",
                 f"{_f(dist[m]['min'])}–{_f(dist[m]['max'])}"] for m in METHODS]
        comp = [[pair, f"{c['first_better']} / {c['second_better']}", _f(c["median_ratio"]),
                 _f(c["ratio_of_means"]), _f(c["wilcoxon_p"])]
                for pair, c in summary[metric]["comparisons"].items()]
        blocks += [("h3", f"{metric.replace('_', ' ')} ({UNITS[metric]}), over "
                          f"{len(section['rows'])} held-out shapes"),
                   ("table", ["method", "mean", "median", "quartiles", "range"], rows),
                   ("table", ["first / second", "shapes won (first / second)", "median ratio",
                              "ratio of means", "Wilcoxon p"], comp)]
    rows = [[row["shape"], str(row["k"]),
             ", ".join(f"{k}={v:g}" for k, v in row["hyperparameters"]["full"].items()),
             *(_f(np.mean(row["metrics"][m]["velocity_relative"])) for m in METHODS[:-1])]
            for row in section["rows"]]
    blocks += [("h3", "Per held-out shape: K and the full learner's setting (chosen on the "
                      "other 29), and each method's relative velocity error"),
               ("table", ["shape", "K", "full learner", *(LABELS[m] for m in METHODS[:-1])],
                rows)]
    return blocks


def _usage(shared):
    """The shared primitives' table: per shape (row) each primitive's share (column), the
    row's largest share bold (each one tied with it at the printed precision)."""
    usage = shared["usage"]
    k = len(next(iter(usage.values())))
    rows = []
    for name, shares in usage.items():
        cells = [f"{share:.2f}" for share in shares]
        top = max(cells, key=float)
        rows.append([name, *(Bold(c) if c == top else c for c in cells)])
    most = [sum(isinstance(row[1 + j], Bold) for row in rows) for j in range(k)]
    ties = sum(sum(isinstance(c, Bold) for c in row[1:]) > 1 for row in rows)
    return [("h3", f"Which shared primitive each shape uses (K = {shared['k']}, fitted on "
                   f"all {len(usage)} shapes)"),
            ("p", "Each primitive's share of Σ_k |ā_k|·‖d_k‖, ā the mean coefficients of the "
                  "shape's 7 demonstrations; each shape's largest in bold. Most used: "
                  + ", ".join(f"primitive {j + 1} by {n} shapes" for j, n in enumerate(most))
                  + (f" ({ties} tied at two decimals, bold twice)." if ties else ".")),
            ("table", ["shape", *(f"primitive {j + 1}" for j in range(k))], rows)]


def report_blocks(results, figures=(), videos=()):
    """The report as blocks: ("h1"|"h2"|"h3"|"p", text), ("table", head, rows), ("figure",
    caption, path), ("video", caption, mp4, poster png)."""
    data = results["data"]
    m = data["affine_map"]
    blocks = [("h1", "ifc-bench: the LASA handwriting set"),
              ("p", f"{data['n_shapes']} shapes × 7 human demonstrations ({data['source']}). "
                    f"One map q = {m['scale']:.4g}·x + {m['offset']} puts the common target "
                    f"at the box's centre; resampled at {m['dt']} s."),
              *_representability(results["representability"]),
              *_per_shape(results["per_shape"]), *_loso(results["leave_one_shape_out"])]
    shared = results["shared_dictionary"]
    blocks.append(("p", f"Shared primitives on all shapes: K = {shared['k']}, full learner "
                        f"{shared['hyperparameters']['full']}."))
    blocks += _usage(shared)
    blocks += [("figure", FIGURES[name], name) for name in figures]
    blocks += [("video", f"{stem}: the human (black) and the imitators from a start they "
                         f"never saw", f"{stem}.mp4", f"{stem}.png") for stem in videos]
    return blocks


def render_markdown(results, figures=(), videos=()):
    """report.md."""
    return markdown_of(report_blocks(results, figures, videos))


def render_html(results, figures=(), videos=()):
    """report.html: one page, figures and videos by relative path."""
    return html_of(report_blocks(results, figures, videos), "ifc-bench LASA report")
