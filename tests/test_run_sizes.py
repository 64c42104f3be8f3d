"""N against K: the learners' K and the demonstrator's K_demo are checked up front, and 4.1 fits."""

import numpy as np
import pytest

from ifc_bench.eval import cli, pipeline
from ifc_bench.eval.config import Config
from ifc_bench.eval.dataset import save_dataset


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    """Three recorded demonstrations of the default demonstrator (K_demo = 6)."""
    path = tmp_path_factory.mktemp("demos") / "demos.npz"
    save_dataset(path, pipeline.record(Config(n_train=3, n_steps=20, n_components=2)))
    return path


@pytest.mark.parametrize("argv, needle", [
    (["reproduce", "--n-train", "3", "--n-components", "3"], "--n-components: expected K < N = 3"),
    (["reproduce", "--n-train", "3", "--n-components", "2"],
     "--n-train: expected more than the demonstrator's K = 6 atoms"),
    (["reproduce", "--n-train", "3"], "--n-train: expected more than the demonstrator's K = 6"),
    (["record", "--n-train", "1", "--n-components", "1"],
     "--n-components: expected K < N = 1"),
    (["fit", "--n-train", "1", "--n-components", "1"], "--n-components: expected K < N = 1"),
    (["fit", "--n-train", "3", "--n-components", "2", "--n-steps", "20"],
     "--n-train: expected more than the demonstrator's K = 6 atoms"),
])
def test_too_few_demonstrations_for_k_is_one_line_and_exit_2(argv, needle, demos, tmp_path,
                                                             capsys):
    extra = ["--dataset", str(demos)] if argv[0] == "fit" else []
    out = tmp_path / ("results" if argv[0] == "reproduce" else "out.npz")
    assert cli.main([*argv, *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert needle in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()


def test_fewer_learned_atoms_than_the_demonstrators_fit(tmp_path):
    """K = 2 < K_demo = 6 with N = 8: the 4.1 learner gets the 6 demonstrations it needs."""
    config = Config(n_train=8, n_steps=20, n_test=2, n_components=2, noise_levels=(0.0,),
                    n_init=1, n_new_starts=1)
    fitted = pipeline.fit(pipeline.record(config), config)
    assert fitted[0]["full"].shape == (25, 2)
    assert fitted[0]["from_coefficients"].shape == (25, 6)
    assert np.all(np.isfinite(fitted[0]["from_coefficients"]))
