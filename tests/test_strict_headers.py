"""The writers refuse NaN and inf in a JSON header or results.json, before writing anything:
a DatasetError naming the file and the field, where the reader would refuse the file later."""

import numpy as np
import pytest

from ifc_bench.eval.config import Config
from ifc_bench.eval.dataset import DemoDataset, load_dataset, save_dataset
from ifc_bench.eval.files import DatasetError, write_json_atomic
from ifc_bench.eval.models import DICTIONARIES, PRIORS, save_models
from ifc_bench.eval.primitives import default_dictionary, sample_mixtures
from ifc_bench.ifc import CoefficientPrior, RBFFeatures, first_order_rollout, mix


def _dataset(meta):
    rng = np.random.default_rng(0)
    features = RBFFeatures()
    dictionary = default_dictionary(features)
    coefficients = sample_mixtures(rng, 4)
    positions, mask = first_order_rollout(features, mix(dictionary, coefficients),
                                          rng.uniform(0, 1, (4, 2)), 10)
    return DemoDataset(positions=positions, commands=np.diff(positions, axis=1) / 0.02,
                       limit=mask, clipped=np.zeros_like(mask), coefficients=coefficients,
                       dictionary=dictionary, lam=1.0, dt=0.02,
                       features={"grid": (5, 5), "sigma": 0.25, "low": [0, 0], "high": [1, 1]},
                       meta=meta)


def _refused_and_untouched(write, path, field):
    """``write()`` raises one DatasetError line naming ``path`` and ``field``, and the file
    at ``path`` (the bytes of an older one) is as it was."""
    before = path.read_bytes()
    with pytest.raises(DatasetError) as caught:
        write()
    message = str(caught.value)
    assert message.startswith(f"{path}: {field}: expected a finite number, got ")
    assert message.endswith("nothing was written") and "\n" not in message
    assert path.read_bytes() == before
    assert [p.name for p in path.parent.iterdir()] == [path.name]   # no temporary left


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_save_dataset_refuses_a_non_finite_header_value(tmp_path, bad):
    path = save_dataset(tmp_path / "demos.npz", _dataset({"seed": 0}))
    assert load_dataset(path).meta == {"seed": 0}
    _refused_and_untouched(
        lambda: save_dataset(path, _dataset({"seed": 0, "velocity_response": [1.0, bad]})),
        path, "header.meta.velocity_response[1]")


def _fitted(loss):
    config = Config()
    f, k = 25, config.n_components
    level = {name: np.zeros((f, k)) for name in DICTIONARIES}
    level |= {"loss": loss, "relative_loss": 0.0, "n_iter": 1, "hyperparameters": {},
              "validation": {}, "priors": {name: CoefficientPrior(np.zeros(k), np.eye(k), 1e-3)
                                           for name in PRIORS}}
    return [level] * len(config.noise_levels), config


def test_save_models_refuses_a_non_finite_fit_summary(tmp_path):
    path = tmp_path / "models.npz"
    save_models(path, *_fitted(0.5))
    fitted, config = _fitted(0.5)
    fitted = [fitted[0], {**fitted[1], "loss": np.float64(np.nan)}, fitted[2]]
    _refused_and_untouched(lambda: save_models(path, fitted, config), path,
                           "header.fits[1].loss")


def test_write_json_refuses_nan_and_names_the_field(tmp_path):
    path = tmp_path / "results.json"
    write_json_atomic(path, {"levels": [{"x": 1.0}]})
    _refused_and_untouched(
        lambda: write_json_atomic(path, {"levels": [{"x": 1.0}, {"y": {"z": float("inf")}}]}),
        path, "results.levels[1].y.z")
