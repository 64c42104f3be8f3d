"""The noise model every cost method chooses on validation (``--position-noise``, issue 10)."""

import dataclasses
import json

import numpy as np
import pytest

from ifc_bench.eval.body import Body
from ifc_bench.eval.config import Config, config_dict
from ifc_bench.eval.paper import evaluate, fit_models
from ifc_bench.eval.paper.methods import COST_METHODS
from ifc_bench.eval.pipeline import record
from ifc_bench.eval.schema import check_config


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_each_cost_method_is_fitted_and_evaluated_under_the_noise_model_it_chose():
    config = dataclasses.replace(Config(), n_train=24, n_test=4, n_steps=40, n_new_starts=1,
                                 n_init=1, noise_levels=(0.002,), position_noise=(0.0, 100.0))
    dataset = record(config)
    level, = fit_models(dataset, config)
    alone = {r: fit_models(dataset, dataclasses.replace(config, position_noise=(r,)))[0]
             for r in config.position_noise}
    for method in COST_METHODS:
        rows = level["validation"][method]
        assert [row["params"]["position_noise"] for row in rows].count(100.0) == len(rows) / 2
        chosen = level["hyperparameters"][method]
        assert chosen == min(rows, key=lambda row: row["score"])["params"]
        # the same setting and score as when that model is the only one offered
        assert chosen == alone[chosen["position_noise"]]["hyperparameters"][method]
    assert "position_noise" not in level["hyperparameters"]["behavior_cloning"]
    np.testing.assert_array_equal(
        level["full"], alone[level["hyperparameters"]["full"]["position_noise"]]["full"])
    # Evaluated, each method infers from its own model's statistics of the demonstrations.
    body = Body.for_dataset(dataset, config.n_steps)
    both = evaluate(dataset, [level], body, config)[0][0]["experiment_4_2"]
    for method in COST_METHODS:
        r = level["hyperparameters"][method]["position_noise"]
        single = evaluate(dataset, [alone[r]], body,
                          dataclasses.replace(config, position_noise=(r,)))[0][0]
        assert (both[method]["policy_field"]
                == single["experiment_4_2"][method]["policy_field"]), method


def test_the_noise_models_are_stored_and_old_configurations_still_load():
    config = dataclasses.replace(Config(), position_noise=(0.0, 10.0))
    stored = json.loads(json.dumps(config_dict(config)))
    assert stored["position_noise"] == [0.0, 10.0]
    assert check_config("results.json", "config", stored) == config
    del stored["position_noise"]                     # written before the option existed
    assert check_config("results.json", "config", stored).position_noise == (0.0,)
    for bad, needle in (([], "at least one noise model"), ([-1.0], "position_noise[0]"),
                        ([10.0, 10.0], "distinct ratios")):
        with pytest.raises(Exception, match=needle.replace("[", r"\[")):
            check_config("results.json", "config", {**stored, "position_noise": bad})


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_fit_then_evaluate_take_the_same_noise_models(tmp_path, capsys):
    from ifc_bench.eval import cli
    demos, models, out = tmp_path / "demos.npz", tmp_path / "models.npz", tmp_path / "results"
    common = ["--quick", "--noise", "0.002"]
    assert cli.main(["record", *common, "--out", str(demos)]) == 0
    assert cli.main(["fit", *common, "--dataset", str(demos), "--out", str(models),
                     "--position-noise", "0,100"]) == 0
    evaluate = ["evaluate", *common, "--dataset", str(demos), "--models", str(models),
                "--out", str(out)]
    capsys.readouterr()
    assert cli.main(evaluate) == 2                   # the models were fitted with two models
    err = capsys.readouterr().err
    assert "fitted with another configuration" in err and err.count("\n") == 1
    assert "position_noise [0.0, 100.0] (this run: [0.0, 10.0, 100.0])" in err
    assert not out.exists()
    assert cli.main([*evaluate, "--position-noise", "0,100"]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["config"]["position_noise"] == [0.0, 100.0]
    chosen = results["levels"][0]["experiment_4_2"]["hyperparameters"]
    assert {chosen[m]["position_noise"] for m in COST_METHODS} <= {0.0, 100.0}
    # the report names each cost method's choice, as it does where there is none to make
    report = (out / "report.md").read_text()
    assert report.count("position noise ") == len(COST_METHODS)
    # With least squares alone there is no choice, and the hyperparameter table does not
    # repeat "position noise 0" in every row.
    least_squares = ["--position-noise", "0"]
    assert cli.main(["fit", *common, "--dataset", str(demos), "--out", str(models),
                     *least_squares]) == 0
    assert cli.main([*evaluate, *least_squares]) == 0
    report = (out / "report.md").read_text()
    assert "chosen on the validation split" in report and "position noise" not in report


@pytest.mark.slow  # the shared --quick reproduction
def test_by_default_every_cost_method_chooses_among_three_noise_models(quick_results):
    """The default protocol offers r = 0, 10, 100 to every cost method at every level, and
    the report names each one's choice."""
    results = json.loads((quick_results / "results.json").read_text())
    assert results["config"]["position_noise"] == [0.0, 10.0, 100.0]
    for level in results["levels"]:
        exp42 = level["experiment_4_2"]
        for method in COST_METHODS:
            offered = {row["params"]["position_noise"] for row in exp42["validation"][method]}
            assert offered == {0.0, 10.0, 100.0}, method
    report = (quick_results / "report.md").read_text()
    assert report.count("position noise ") == len(COST_METHODS) * len(results["levels"])
