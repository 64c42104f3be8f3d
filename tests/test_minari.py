"""The demonstrations as a Minari dataset: export, load, recover the env, refit to the same bits."""

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import main_without

from ifc_bench.eval import cli, pipeline
from ifc_bench.eval.body import Body, body_features
from ifc_bench.eval.config import Config
from ifc_bench.eval.dataset import save_dataset
from ifc_bench.eval.files import DatasetError
from ifc_bench.eval.minari_io import HEADER_KEY, INSTALL, export_minari, load_minari
from ifc_bench.eval.models import save_models
from ifc_bench.ifc import RBFFeatures

minari = pytest.importorskip("minari")   # the test extra installs it

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"n_train": 12, "n_steps": 30, "n_test": 2, "noise_levels": (0.0005,), "n_init": 1,
         "n_new_starts": 2}
"""A dataset small enough to fit twice in a test: 9 demonstrations fit K = 6, 3 validate."""
SMALL_OPTIONS = ["--quick", "--n-train", "12", "--n-steps", "30", "--n-test", "2", "--noise",
                 "0.0005"]


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    """A small recorded dataset, written as demos.npz in a results folder: (dataset, path)."""
    path = tmp_path_factory.mktemp("results") / "demos.npz"
    dataset = pipeline.record(Config(**SMALL))
    save_dataset(path, dataset)
    return dataset, path


@pytest.fixture
def root(tmp_path, monkeypatch):
    """Minari's datasets folder, a temporary one (never ~/.minari)."""
    folder = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(folder))
    return folder


def _one_line_exit_2(argv, capsys, needle):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


def test_round_trip_gives_the_same_arrays_and_header(demos, root):
    dataset, _ = demos
    target = export_minari(dataset, "ifc/slider-v0")
    assert target == root / "ifc" / "slider-v0"
    back = load_minari("ifc/slider-v0")
    for name in ("positions", "commands", "limit", "clipped", "coefficients", "dictionary"):
        a, b = getattr(dataset, name), getattr(back, name)
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), name
    assert (back.lam, back.dt, back.features, back.meta) == (dataset.lam, dataset.dt,
                                                             dataset.features, dataset.meta)
    assert back.meta["velocity_response"] == dataset.meta["velocity_response"]
    assert [p.name for p in root.iterdir()] == ["ifc"]     # no staging folder left


def test_the_episodes_carry_what_the_learners_need(demos, root):
    dataset, _ = demos
    export_minari(dataset, "slider-v0")
    loaded = minari.load_dataset("slider-v0")
    assert loaded.total_episodes == len(dataset)
    assert loaded.total_steps == dataset.commands.size // 2
    episodes = list(loaded.iterate_episodes())
    for i in (0, len(dataset) - 1):
        episode, t = episodes[i], dataset.commands.shape[1]
        np.testing.assert_array_equal(episode.observations, dataset.positions[i])
        np.testing.assert_array_equal(episode.actions, dataset.commands[i])
        np.testing.assert_array_equal(episode.infos["limit"][1:] | episode.infos["clipped"][1:],
                                      dataset.mask[i])
        assert episode.infos["coefficients"].shape == (t + 1, dataset.dictionary.shape[1])
        np.testing.assert_array_equal(episode.infos["coefficients"][0], dataset.coefficients[i])
        np.testing.assert_allclose(episode.infos["beta"][-1],
                                   dataset.dictionary @ dataset.coefficients[i], rtol=1e-12)
        assert episode.truncations.tolist() == [False] * (t - 1) + [True]
        assert not episode.terminations.any() and np.all(np.isfinite(episode.rewards))
    stored = loaded.storage.metadata[HEADER_KEY]
    assert json.loads(stored["header"])["meta"]["velocity_response"] == \
        dataset.meta["velocity_response"]
    assert json.loads(stored["header"])["lam"] == dataset.lam
    assert loaded.observation_space.shape == (2,)


def test_the_rewards_are_the_envs(demos, root):
    """Episode 0's rewards replayed through SliderEnv's own reward of its task."""
    from ifc_bench.envs.task import CostTask
    dataset, _ = demos
    export_minari(dataset, "slider-v0")
    episode = next(minari.load_dataset("slider-v0").iterate_episodes())
    task = CostTask(dataset.make_features())
    task.set(episode.infos["beta"][0])
    q = dataset.positions[0]
    expected = [task.reward(q[t + 1], q[t], q[t + 1], dataset.dt)[0] for t in range(len(q) - 1)]
    np.testing.assert_allclose(episode.rewards, expected, rtol=1e-12, atol=1e-12)


def test_recover_environment_in_a_fresh_process(demos, root):
    """gym.make from the stored spec alone: nothing of ifc_bench imported beforehand."""
    export_minari(demos[0], "ifc/slider-v0")
    code = ("import minari, numpy as np\n"
            "d = minari.load_dataset('ifc/slider-v0')\n"
            "env = d.recover_environment()\n"
            "obs, info = env.reset(seed=0, options={'qpos': [0.2, 0.7]})\n"
            "assert env.action_space == d.action_space, (env.action_space, d.action_space)\n"
            "print(env.spec.id, env.spec.max_episode_steps, obs.shape, obs[:2].tolist())\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            cwd=root.parent, env={**os.environ, "MUJOCO_GL": "egl"}, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["ifc/Slider-v0", "30", "(4,)", "[0.2,", "0.7]"]


def test_refit_on_the_loaded_episodes_gives_the_same_models_bytes(demos, root, tmp_path,
                                                                   capsys):
    """``fit --dataset minari:NAME`` writes the models.npz ``fit --dataset demos.npz`` does."""
    _, path = demos
    assert cli.main(["export", "--minari", "ifc/slider-v0", "--results", str(path.parent)]) == 0
    for name, source in (("npz", str(path)), ("minari", "minari:ifc/slider-v0")):
        assert cli.main(["fit", "--dataset", source, "--out", str(tmp_path / name / "m.npz"),
                         *SMALL_OPTIONS]) == 0, capsys.readouterr().err
    assert (tmp_path / "npz" / "m.npz").read_bytes() == (tmp_path / "minari" / "m.npz").read_bytes()


def test_same_data_same_bytes(demos, root):
    dataset, _ = demos
    export_minari(dataset, "a-v0")
    export_minari(dataset, "b-v0")
    a, b = root / "a-v0" / "data", root / "b-v0" / "data"
    assert (a / "main_data.hdf5").read_bytes() == (b / "main_data.hdf5").read_bytes()
    meta_a, meta_b = (json.loads((p / "metadata.json").read_text()) for p in (a, b))
    assert meta_a.pop("dataset_id") == "a-v0" and meta_b.pop("dataset_id") == "b-v0"
    assert meta_a == meta_b


def test_an_existing_name_is_refused_unless_force(demos, root, capsys):
    _, path = demos
    argv = ["export", "--minari", "ifc/slider-v0", "--dataset", str(path)]
    assert cli.main(argv) == 0
    capsys.readouterr()
    data = root / "ifc" / "slider-v0" / "data" / "main_data.hdf5"
    before = data.read_bytes(), data.stat().st_mtime_ns
    _one_line_exit_2(argv, capsys, "--minari: a Minari dataset ifc/slider-v0 exists at")
    assert (data.read_bytes(), data.stat().st_mtime_ns) == before
    assert cli.main([*argv, "--force"]) == 0
    assert data.stat().st_mtime_ns != before[1]
    assert len(load_minari("ifc/slider-v0")) == len(demos[0])
    assert sorted(p.name for p in root.iterdir()) == ["ifc"]
    assert sorted(p.name for p in (root / "ifc").iterdir()) == ["namespace_metadata.json",
                                                                "slider-v0"]


def test_force_swaps_the_dataset_in_whole(demos, root, capsys):
    """On Linux --force never leaves the name empty between two renames: with os.replace
    broken in minari_io, the export still replaces the old dataset, by one exchange."""
    import sys

    from ifc_bench.eval import minari_io
    if not sys.platform.startswith("linux"):
        pytest.skip("renameat2's exchange is Linux's")
    _, path = demos
    argv = ["export", "--minari", "ifc/slider-v0", "--dataset", str(path)]
    assert cli.main(argv) == 0
    data = root / "ifc" / "slider-v0" / "data" / "main_data.hdf5"
    before = data.stat().st_mtime_ns

    def no_replace(*args):
        raise AssertionError(f"os.replace{args}: a two-rename swap")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(minari_io.os, "replace", no_replace)
        assert cli.main([*argv, "--force"]) == 0
    assert data.stat().st_mtime_ns != before
    assert len(load_minari("ifc/slider-v0")) == len(demos[0])
    assert sorted(p.name for p in (root / "ifc").iterdir()) == ["namespace_metadata.json",
                                                                "slider-v0"]
    capsys.readouterr()


@pytest.mark.parametrize("argv, needle", [
    (["export", "--minari", "no-version"], "--minari: expected a Minari dataset id"),
    (["export", "--minari", "../x-v0"], "--minari: expected a Minari dataset id"),
    (["export", "--minari", "x-v0", "--dataset", "minari:y-v0"], "--dataset: export reads a"),
    (["export", "--minari", "x-v0", "--results", "/nonexistent"], "no such dataset file"),
    (["export"], "the following arguments are required: --minari"),
    (["fit", "--dataset", "minari:nope-v0"], "minari:nope-v0: no such Minari dataset under"),
    (["fit", "--dataset", "minari:nope"], "--dataset: expected a Minari dataset id"),
])
def test_user_errors_are_one_line_and_exit_2(argv, needle, root, capsys):
    _one_line_exit_2(argv, capsys, needle)


def _tamper_metadata(folder, update):
    path = folder / "data" / "metadata.json"
    metadata = json.loads(path.read_text())
    update(metadata)
    path.write_text(json.dumps(metadata))


def _tamper_episode(folder, episode, key, change):
    with h5py.File(folder / "data" / "main_data.hdf5", "a") as f:
        group = f[f"episode_{episode}"]
        value = change(group[key][()])
        del group[key]
        group[key] = value


@pytest.mark.parametrize("tamper, needle", [
    (lambda d: _tamper_metadata(d, lambda m: m.pop(HEADER_KEY)),
     f"metadata.{HEADER_KEY}: expected the demos.npz header"),
    (lambda d: _tamper_metadata(d, lambda m: m[HEADER_KEY].update(dictionary=[[1.0]])),
     "dictionary: expected shape (25, any), got (1, 1)"),
    (lambda d: _tamper_metadata(d, lambda m: m[HEADER_KEY].update(dictionary=[[1.0], []])),
     f"metadata.{HEADER_KEY}.dictionary: expected a list of equal-length rows"),
    (lambda d: _tamper_episode(d, 3, "observations", lambda v: v * 1e30),
     "positions: expected values in"),
    (lambda d: _tamper_episode(d, 2, "observations", lambda v: v[:-1]),
     "episode 2.positions: expected shape (31, 2), as episode 0's, got (30, 2)"),
    (lambda d: _tamper_episode(d, 1, "infos/coefficients",
                               lambda v: v + np.arange(len(v))[:, None]),
     "episode 1.infos.coefficients: expected one task per episode"),
    (lambda d: _tamper_episode(d, 0, "infos/limit", lambda v: v.astype(float)),
     "limit: expected booleans"),
    (lambda d: _tamper_episode(d, 0, "infos/beta", lambda v: v + 1.0),
     "infos.beta: expected β = D a"),
])
def test_a_corrupt_minari_dataset_is_refused_at_load(demos, root, tamper, needle, capsys):
    folder = export_minari(demos[0], "ifc/slider-v0")
    tamper(folder)
    with pytest.raises(DatasetError, match="^minari:ifc/slider-v0: ") as raised:
        load_minari("ifc/slider-v0")
    assert needle in str(raised.value)
    _one_line_exit_2(["fit", "--dataset", "minari:ifc/slider-v0", *SMALL_OPTIONS,
                      "--out", str(root.parent / "m.npz")], capsys, needle)


def test_without_minari_export_says_how_to_install_it(demos, tmp_path):
    result = main_without(("minari",), ["export", "--minari", "x-v0", "--dataset",
                                        str(demos[1])],
                          env={"MINARI_DATASETS_PATH": str(tmp_path / "m")}, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [
        f"ifc-bench: error: the Minari format needs the minari package, which is not "
        f"installed; install it with {INSTALL}"]
    assert not (tmp_path / "m").exists()


def test_the_command_imports_minari_only_when_asked():
    """No module imports minari at its top (reproduce, record, fit from a file never load it);
    only ``eval.minari_io``'s functions do."""
    code = ("import sys\nimport ifc_bench.eval.cli\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('minari', 'h5py')))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0 and result.stdout.strip() == "[]", result
    sites = []
    for path in sorted((ROOT / "eval").rglob("*.py")):
        tree = ast.parse(path.read_text())
        top = {id(node) for node in tree.body}
        for node in ast.walk(tree):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module] if isinstance(node, ast.ImportFrom) else [])
            if any((n or "").split(".")[0] == "minari" for n in names):
                sites.append((path.name, id(node) in top))
    assert sites and {site for site in sites} == {("minari_io.py", False)}


def test_an_arm_dataset_is_refused_not_exported_as_the_sliders(root, tmp_path, capsys):
    """Its rewards and env spec would be the slider's: one line, exit 2, nothing written."""
    path = tmp_path / "arm" / "demos.npz"
    path.parent.mkdir()
    config = Config(**SMALL)
    arm = Body(body_features("arm", RBFFeatures()), lam=config.lam, n_steps=config.n_steps,
               body="arm")
    save_dataset(path, pipeline.record(config, body=arm))
    _one_line_exit_2(["export", "--minari", "ifc/arm-v0", "--dataset", str(path)], capsys,
                     "--minari: export supports the slider's demonstrations; this dataset was "
                     "recorded on the arm")
    assert not root.exists() or not any(root.rglob("*.hdf5"))
