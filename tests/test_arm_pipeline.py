"""The arm through the pipeline: --body, the dataset's body field, its validation, determinism."""

import json

import numpy as np
import pytest

from ifc_bench.eval import cli, pipeline
from ifc_bench.eval.body import Body, body_features
from ifc_bench.eval.config import Config
from ifc_bench.eval.dataset import load_dataset, save_dataset
from ifc_bench.eval.files import DatasetError
from ifc_bench.ifc import KinematicFeatures, RBFFeatures

CONFIG = Config(n_train=6, n_test=2, n_steps=12, n_new_starts=1, n_init=1, seed=3)


def _arm():
    return Body(body_features("arm", RBFFeatures()), lam=CONFIG.lam, n_steps=CONFIG.n_steps,
                body="arm")


@pytest.fixture(scope="module")
def recorded():
    return pipeline.record(CONFIG, _arm())


def test_record_on_the_arm_names_it_and_starts_the_hands_in_the_box(recorded):
    assert recorded.body == "arm" and recorded.meta["env_id"] == "ifc/Arm-v0"
    features = recorded.make_features()
    assert isinstance(features, KinematicFeatures)
    hands = features.forward(recorded.positions[:, 0])
    assert np.all((hands > -1e-12) & (hands < 1 + 1e-12))
    assert len(recorded.meta["velocity_response"]) > 1


def test_same_seed_same_bytes(recorded):
    again = pipeline.record(CONFIG, _arm())
    for name in ("positions", "commands", "limit", "clipped", "coefficients"):
        assert getattr(again, name).tobytes() == getattr(recorded, name).tobytes()


def test_the_dataset_file_keeps_the_body_and_checks_it(recorded, tmp_path):
    path = tmp_path / "demos.npz"
    save_dataset(path, recorded)
    loaded = load_dataset(path)
    assert loaded.body == "arm"
    np.testing.assert_array_equal(loaded.positions, recorded.positions)
    contents = dict(np.load(path))
    header = json.loads(str(contents["header"]))
    for bad, expected in (("octopus", "one of"), (3, "text")):
        header["body"] = bad
        contents["header"] = np.array(json.dumps(header))
        np.savez(tmp_path / "bad.npz", **contents)
        with pytest.raises(DatasetError, match=rf"header\.body.*{expected}"):
            load_dataset(tmp_path / "bad.npz")
    del header["body"]   # written before the arm: the slider, whose positions lie in [0, 1]²
    contents["header"] = np.array(json.dumps(header))
    np.savez(tmp_path / "old.npz", **contents)
    with pytest.raises(DatasetError, match="positions"):
        load_dataset(tmp_path / "old.npz")


def test_a_bad_body_is_one_line_and_exit_2(capsys, tmp_path):
    assert cli.main(["record", "--body", "octopus", "--out", str(tmp_path / "d.npz")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--body" in err and "arm, slider" in err
    assert not (tmp_path / "d.npz").exists()


@pytest.mark.slow  # an end-to-end run, 8 s idle
def test_reproduce_on_the_arm_end_to_end(tmp_path):
    """A tiny run: every file written, validated on reading, naming the arm; the figures too."""
    out = tmp_path / "arm"
    assert cli.main(["reproduce", "--body", "arm", "--no-videos", "--quick", "--n-train", "12",
                     "--n-steps", "20", "--n-test", "2", "--noise", "0", "--out",
                     str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["dataset"]["env_id"] == "ifc/Arm-v0"
    assert load_dataset(out / "demos.npz").body == "arm"
    for name in ("fig2_reproductions.png", "fig3_imitators.png", "fig5_joint_paths.png"):
        assert (out / name).stat().st_size > 0
    assert "fig5_joint_paths.png" in (out / "report.md").read_text()
