"""Issue 10's targets, counted seed by seed where ``ifc-bench seeds`` and ``sweep`` report them."""

from ifc_bench.eval.paper import METHODS, PAIRS, STAND_STILL
from ifc_bench.eval.paper.targets import TARGETS, targets
from ifc_bench.eval.sweep import aggregate, product_grid
from ifc_bench.eval.sweep.report import report_section


def _ratios(upper, ratio=1.1):
    """4.2's ratios of one seed: every pair at ``ratio``, its interval's upper end ``upper``."""
    return {f"{a}/{b}": {metric: {"ratio": ratio, "ci95": [0.9 * ratio, upper]}
                         for metric in ("policy_field", "new_start_rel_l2")}
            for a, b in PAIRS}


def test_a_target_holds_on_a_seed_by_the_upper_end_and_a_null_one_misses():
    out = targets(0.0005, [_ratios(1.2), _ratios(1.25), _ratios(1.3), _ratios(None)])
    assert set(out) == set(TARGETS[0.0005])
    oracle = out["full/oracle"]
    assert oracle["bound"] == 1.25 and oracle["metric"] == "policy_field"
    assert oracle["upper_per_seed"] == [1.2, 1.25, 1.3, None]
    assert oracle["n_met"] == 2 and not oracle["met_on_every_seed"]
    assert targets(0.0005, [_ratios(0.2), _ratios(0.25)])["full/behavior_cloning"][
        "met_on_every_seed"]
    assert out[f"full/{STAND_STILL}"]["metric"] == "new_start_rel_l2"
    assert set(targets(0.0, [_ratios(1.0)])) == {"full/oracle"}
    assert targets(0.001, [_ratios(1.0)]) == {}             # no target at other levels


def test_a_sweep_counts_the_seeds_that_meet_each_target_and_reports_them():
    grid = product_grid((0, 1), (0.0005, 0.001), (20,), (30,), (6,), n_test=4,
                        n_new_starts=1, n_init=1)
    upper = {0: 1.2, 1: 1.4}
    records = {cell.key: {"result": {
        "field_error": dict.fromkeys((*METHODS, STAND_STILL), 0.5),
        "new_start_rel_l2": dict.fromkeys((*METHODS, STAND_STILL), 0.1),
        "ratios": _ratios(upper[cell.seed], 1.1 + 0.2 * cell.seed)}} for cell in grid.cells}
    sweep = aggregate(grid, records)
    at = {g["noise"]: g for g in sweep["groups"]}
    oracle = at[0.0005]["targets"]["full/oracle"]
    assert oracle["n_met"] == 1 and oracle["upper_per_seed"] == [1.2, 1.4]
    assert at[0.001]["targets"] == {}
    text = report_section(sweep)
    assert ("| slider | 0.0005 | 20 | 30 | 6 | full ÷ oracle | policy_field | 1.25 | 1 of 2 | "
            "1.10–1.30 | 1.20–1.40 |") in text
    assert "| slider | 0.001 |" not in text.split("### issue 10's targets")[1]
