"""The ifc-bench command as a user runs it: installed console script, files on disk."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import run

from ifc_bench.eval import cli
from ifc_bench.eval.paper import METHODS

@pytest.mark.parametrize("args, needle", [
    (["--bogus"], "unrecognized arguments: --bogus"),
    (["reproduce", "--bogus"], "unrecognized arguments: --bogus"),
    ([], "expected a command"),
    (["reproduce", "--n-components", "0"], "--n-components: expected in [1, 25], got 0"),
    (["reproduce", "--n-components", "30"], "--n-components: expected in [1, 25], got 30"),
    (["reproduce", "--n-train", "0"], "--n-train: expected in [1, 100000], got 0"),
    (["reproduce", "--n-steps", "1"], "--n-steps: expected in [2, 100000], got 1"),
    (["reproduce", "--n-steps", "ten"], "--n-steps: expected an integer, got 'ten'"),
    (["reproduce", "--noise", "-0.1"], "--noise: expected levels in [0, 0.1]"),
    (["reproduce", "--noise", "nan"], "--noise: expected levels in [0, 0.1]"),
    (["reproduce", "--noise", "a,b"], "--noise: expected comma-separated numbers"),
    (["reproduce", "--position-noise", "-1"], "--position-noise: expected ratios in [0, 1e+06]"),
    (["fit", "--position-noise", "0,10,1e1"], "--position-noise: expected distinct ratios"),
    (["reproduce", "--position-noise", "ten"], "--position-noise: expected comma-separated"),
    (["reproduce", "--n-train", "3", "--n-components", "6"], "expected K < N = 3"),
    (["reproduce", "--n-train", "6", "--n-components", "6"], "expected K < N = 6"),
])
def test_user_errors_are_one_line_and_exit_2(args, needle, capsys):
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_corrupt_and_foreign_datasets(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"\x00garbage")
    broken = tmp_path / "broken.npz"
    broken.write_bytes(b"PK\x03\x04garbage")
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, x=np.arange(3))
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, x=np.array([{}], dtype=object))
    for path, needle in ((bad, "not an .npz archive (starts with b'\\x00garbage')"),
                         (broken, "not a readable .npz dataset"),
                         (foreign, "not an ifc-bench dataset"),
                         (pickled, "holds pickled (object) arrays, which ifc-bench never"),
                         (tmp_path / "missing.npz", "no such dataset file"),
                         (tmp_path, "a folder; expected the dataset file 'ifc-bench record'")):
        result = run("fit", "--dataset", str(path), "--out", str(tmp_path / "m.npz"))
        assert result.returncode == 2, result.stderr
        assert needle in result.stderr and "Traceback" not in result.stderr
        assert "allow_pickle" not in result.stderr
        assert result.stderr.startswith(f"ifc-bench: error: --dataset: {path}:")
        assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "m.npz").exists()


def test_figures_from_an_incomplete_results_directory(tmp_path):
    (tmp_path / "results.json").write_text("{}")
    result = run("figures", "--results", str(tmp_path))
    assert result.returncode == 2
    assert "missing demos.npz (made by 'ifc-bench record')" in result.stderr
    assert "ifc-bench reproduce --out" in result.stderr


@pytest.mark.parametrize("command", ["figures", "identifiability"])
def test_a_file_given_as_the_results_folder_is_called_one(tmp_path, command):
    notes = tmp_path / "notes.txt"
    notes.write_text("mine")
    result = run(command, "--results", str(notes))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr == (f"ifc-bench: error: {notes}: a file, not a results folder; "
                             f"expected one 'ifc-bench reproduce' made\n")
    assert notes.read_text() == "mine"


def test_reproduce_writes_the_schema(quick_results):
    results = json.loads((quick_results / "results.json").read_text())
    for split in ("train", "test"):
        summary = results["experiment_4_1"][split]
        assert 0 <= summary["rel_l2_mean"] < 1
        lo, hi = summary["rel_l2_ci95"]
        assert lo <= summary["rel_l2_mean"] <= hi
    for method in METHODS:
        for start in ("same_start", "new_start"):
            summary = results["experiment_4_2"][method][start]
            assert {"rel_l2_mean", "rel_l2_median", "disp_l2_mean", "disp_l2_median"} <= set(summary)
    assert results["paper"]["experiment_4_1"]["train"]["rel_l2_mean"] == 0.001127
    assert results["config"]["n_train"] == cli.QUICK["n_train"]
    assert {"mujoco", "gymnasium", "numpy", "scipy"} <= set(results["versions"])
    assert [level["noise"] for level in results["levels"]] == results["config"]["noise_levels"]
    report = (quick_results / "report.md").read_text()
    assert "0.001127" in report and "Experiment 4.2" in report


def test_reproduce_reports_the_policy_field_and_a_stand_still_row(quick_results):
    results = json.loads((quick_results / "results.json").read_text())
    for level in results["levels"]:
        exp42 = level["experiment_4_2"]
        for method in METHODS:
            assert exp42[method]["policy_field"]["field_error_mean"] >= 0
        still = exp42["stand_still"]
        assert still["policy_field"]["field_error_mean"] == 1.0
        assert still["new_start"]["disp_l2_mean"] == pytest.approx(1.0)
        assert 0 < still["new_start"]["rel_l2_mean"] < 1
        ratio = exp42["ratios"]["full/stand_still"]["new_start_rel_l2"]
        assert ratio["ratio"] == pytest.approx(exp42["full"]["new_start"]["rel_l2_mean"]
                                               / still["new_start"]["rel_l2_mean"])
        assert ratio["ci95"][0] <= ratio["ratio"] <= ratio["ci95"][1]
        angles = exp42["full"]["fit"]["dictionary"]["principal_angles_deg_policy_metric"]
        assert len(angles) == results["config"]["n_components"]
    report = (quick_results / "report.md").read_text()
    assert "stand still (reference)" in report and "policy-field error" in report


def test_reproduce_is_deterministic(quick_results, tmp_path):
    again = tmp_path / "again"
    result = run("reproduce", "--quick", "--no-videos", "--out", str(again))
    assert result.returncode == 0, result.stderr
    assert (again / "results.json").read_bytes() == (quick_results / "results.json").read_bytes()
    assert (again / "demos.npz").read_bytes() == (quick_results / "demos.npz").read_bytes()


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_reproduce_bytes_do_not_depend_on_blas_threads(tmp_path):
    # Before BLAS was pinned, --quick's results.json differed between one and two threads.
    outs = []
    for threads in ("1", "2"):
        out = tmp_path / f"threads{threads}"
        result = run("reproduce", "--quick", "--no-videos", "--out", str(out),
                     env={"OPENBLAS_NUM_THREADS": threads, "OMP_NUM_THREADS": threads})
        assert result.returncode == 0, result.stderr
        outs.append(out)
    for name in ("results.json", "models.npz"):
        assert (outs[0] / name).read_bytes() == (outs[1] / name).read_bytes(), name


def test_steps_as_subcommands_match_reproduce(quick_results, tmp_path):
    data, models = tmp_path / "demos.npz", tmp_path / "models.npz"
    assert run("record", "--quick", "--out", str(data)).returncode == 0
    assert data.read_bytes() == (quick_results / "demos.npz").read_bytes()
    assert run("fit", "--quick", "--dataset", str(data), "--out", str(models)).returncode == 0
    result = run("evaluate", "--quick", "--dataset", str(data), "--models", str(models),
                 "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    # reproduce evaluates the levels between the fits, evaluate after them
    for name in ("results.json", "samples.npz"):
        assert (tmp_path / name).read_bytes() == (quick_results / name).read_bytes(), name
    mismatch = run("fit", "--dataset", str(data), "--out", str(tmp_path / "x.npz"))
    assert mismatch.returncode == 2 and "pass the same options" in mismatch.stderr
    assert mismatch.stderr.rstrip().endswith("(--quick's sizes: add --quick)"), mismatch.stderr
    reseeded = run("fit", "--quick", "--seed", "1", "--dataset", str(data), "--out",
                   str(tmp_path / "x.npz"))
    assert reseeded.returncode == 2 and "seed 1;" in reseeded.stderr
    assert "--quick's sizes" not in reseeded.stderr, reseeded.stderr


def test_a_failed_reproduce_leaves_the_old_results(quick_results, tmp_path, monkeypatch):
    out = tmp_path / "results"
    shutil.copytree(quick_results, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    from ifc_bench.eval import pipeline

    def boom(*args, **kwargs):
        raise RuntimeError("interrupted")
    monkeypatch.setattr(pipeline, "fit", boom)
    with pytest.raises(RuntimeError, match="interrupted"):
        cli.main(["reproduce", "--quick", "--out", str(out)])
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_figures_and_video_subcommands_redraw_from_saved_results(quick_results, tmp_path):
    out = tmp_path / "results"
    shutil.copytree(quick_results, out)
    for path in [*out.glob("fig*.png"), *out.glob("*.mp4"), *out.glob("task*.png"),
                 out / "report.html"]:
        path.unlink()
    assert run("figures", "--results", str(out)).returncode == 0
    assert len(list(out.glob("fig*.png"))) == 4 and "<video" not in (out / "report.html").read_text()
    result = run("video", "--results", str(out), "--max-videos", "2")
    assert result.returncode == 0, result.stderr
    assert len(list(out.glob("*.mp4"))) == 2 and len(list(out.glob("task*.png"))) == 2
    assert (out / "report.html").read_text().count("<video") == 2


def test_beyond_the_paper_quick(quick_results, tmp_path):
    out = tmp_path / "results"
    shutil.copytree(quick_results, out)
    result = run("beyond", "--quick", "--results", str(out))
    assert result.returncode == 0, result.stderr
    beyond = json.loads((out / "results.json").read_text())["beyond"]
    assert set(beyond) == {"robustness", "identifiability", "model_selection", "online",
                           "incremental", "regressions", "seeds"}
    seeds = beyond["seeds"]
    assert len(seeds["seeds"]) == len(seeds["per_seed"]) == 2
    counted = [t for level in seeds["levels"] for t in level["targets"].values()]
    assert counted, "no level of the quick run has issue 10's targets"
    for t in counted:
        assert t["n_met"] == sum(u is not None and u <= t["bound"] for u in t["upper_per_seed"])
        assert t["met_on_every_seed"] == (t["n_met"] == len(seeds["seeds"]))
    for level, first in zip(seeds["levels"], seeds["per_seed"][0]):
        full = level["field_error"]["full"]
        assert full["ci95"][0] <= full["mean"] <= full["ci95"][1]
        # The reproduction's own seed is read back, not recomputed.
        assert first["field_error"]["full"] == pytest.approx(
            json.loads((quick_results / "results.json").read_text())["levels"][
                seeds["levels"].index(level)]["experiment_4_2"]["full"]["policy_field"][
                "field_error_mean"])
    for table in beyond["regressions"]["conditions"].values():
        assert set(table) == {"flat", "coefficients"}
        for rows in table.values():
            assert set(rows) == {"least_squares", "ridge", "huber", "lasso"}
            assert all(0 <= r["rel_l2_mean"] < 10 for r in rows.values())
    for level in beyond["incremental"]["levels"]:
        assert len(level["rows"]) == 6
        for row in level["rows"]:
            assert 0 <= row["free_unexplained_cosine"] <= 1 + 1e-12
    noise_curve = beyond["robustness"]["axes"]["noise"]
    assert [row["value"] for row in noise_curve] == [0.0, 0.001]
    for row in noise_curve:
        for method in METHODS:
            lo, hi = row[method]["ci95"]
            assert lo <= row[method]["mean"] <= hi
    for level in beyond["identifiability"]["levels"]:
        for variant in [*level["variants"].values(), level["from_truth"]]:
            assert len(variant["cosine"]) == 6 and 0 <= variant["min_cosine"] <= 1
            assert variant["min_cosine"] <= variant["span_ceiling_min"] + 1e-9
        assert level["roughness"] in [row["roughness"] for row in level["roughness_selection"]]
    for level in beyond["model_selection"]["levels"]:
        assert level["selected_k"] in [row["k"] for row in level["rows"]]
    assert len(beyond["online"]["draws"]) == beyond["online"]["n_draws"] == 2
    online = beyond["online"]["draws"][0]["rows"]
    assert online[-1]["n_seen"] == 40
    for solver in ("recursive", "surrogate", "moments"):
        assert len({row[f"{solver}_state_bytes"] for row in online}) == 1   # constant memory
        summary = beyond["online"]["solvers"][solver]
        lo, hi = summary["final_ratio_ci95"]
        assert lo <= summary["final_ratio_mean"] <= hi and len(summary["final_ratios"]) == 2
    assert online[-1]["batch_stats_bytes"] > online[0]["batch_stats_bytes"]
    page = (out / "report.html").read_text()
    for figure in ("fig5_robustness.png", "fig6_identifiability.png", "fig7_model_selection.png",
                   "fig8_online.png", "fig9_incremental.png", "fig10_regressions.png",
                   "fig11_seeds.png"):
        assert (out / figure).is_file() and figure in page
    assert "Beyond the paper" in page


def test_beyond_needs_a_reproduction(tmp_path):
    result = run("online", "--results", str(tmp_path))
    assert result.returncode == 2
    assert "results.json: missing; run 'ifc-bench reproduce --out" in result.stderr


# ---------------------------------------------------------------- OpenGL: only rendering needs it

ROOT = Path(__file__).resolve().parents[1]


def run_here(*args, mujoco_gl):
    """``python -m ifc_bench`` from the checkout (its folders must not shadow the install),
    with MUJOCO_GL=mujoco_gl and no display."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("DISPLAY", "WAYLAND_DISPLAY", "PYOPENGL_PLATFORM")}
    return subprocess.run([sys.executable, "-m", "ifc_bench", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600, env={**env, "MUJOCO_GL": mujoco_gl})


def _skip_if_it_loads(mujoco_gl):
    from ifc_bench.envs.gl import screen_backend

    if not screen_backend(mujoco_gl):
        pytest.skip(f"MUJOCO_GL={mujoco_gl} loads on this machine")


@pytest.mark.slow  # measured over 5 s (README, Tests)
@pytest.mark.parametrize("mujoco_gl", ["osmesa", "bogus"])
def test_record_needs_no_opengl(mujoco_gl, tmp_path):
    _skip_if_it_loads(mujoco_gl)
    result = run_here("record", "--quick", "--out", str(tmp_path / "demos.npz"),
                      mujoco_gl=mujoco_gl)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    reference = run_here("record", "--quick", "--out", str(tmp_path / "reference.npz"),
                         mujoco_gl="disable")
    assert reference.returncode == 0, reference.stderr
    assert (tmp_path / "demos.npz").read_bytes() == (tmp_path / "reference.npz").read_bytes()


@pytest.mark.slow  # measured over 5 s (README, Tests)
@pytest.mark.parametrize("mujoco_gl", ["osmesa", "bogus", "glfw"])
def test_rendering_without_opengl_is_one_line_and_exit_2(mujoco_gl, tmp_path):
    if mujoco_gl != "glfw":
        _skip_if_it_loads(mujoco_gl)
    out = tmp_path / "results"
    result = run_here("reproduce", "--quick", "--out", str(out), mujoco_gl=mujoco_gl)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"ifc-bench: error: could not create an OpenGL context to "
                               f"render (MUJOCO_GL='{mujoco_gl}' in this process: ")
    assert "Fix: " in lines[0] and lines[0].endswith("Or pass --no-videos.")
    assert not out.exists()  # refused before any work
