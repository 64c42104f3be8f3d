"""The dataset file: round trip, atomic writes, and clear errors on bad files."""

import json

import numpy as np
import pytest

from ifc_bench.eval.dataset import SCHEMA_VERSION, DatasetError, DemoDataset, load_dataset, save_dataset
from ifc_bench.eval.primitives import PRIMITIVES, default_dictionary, sample_mixtures
from ifc_bench.ifc import RBFFeatures, first_order_rollout, mix


def _dataset(n=8, t=20, seed=0):
    rng = np.random.default_rng(seed)
    features = RBFFeatures()
    dictionary = default_dictionary(features)
    coefficients = sample_mixtures(rng, n)
    positions, mask = first_order_rollout(features, mix(dictionary, coefficients),
                                          rng.uniform(0, 1, (n, 2)), t)
    return DemoDataset(positions=positions, commands=np.diff(positions, axis=1) / 0.02,
                       limit=mask, clipped=np.zeros_like(mask), coefficients=coefficients,
                       dictionary=dictionary, lam=1.0, dt=0.02,
                       features={"grid": (5, 5), "sigma": 0.25, "low": [0, 0], "high": [1, 1]},
                       meta={"env_id": "ifc/Slider-v0", "seed": seed})


def test_round_trip_is_exact(tmp_path):
    data = _dataset()
    path = save_dataset(tmp_path / "d.npz", data)
    back = load_dataset(path)
    for name in ("positions", "commands", "limit", "clipped", "coefficients", "dictionary"):
        assert getattr(back, name).tobytes() == getattr(data, name).tobytes()
    assert (back.lam, back.dt, back.meta) == (data.lam, data.dt, data.meta)
    assert back.make_features().n_features == 25
    assert list(tmp_path.iterdir()) == [path]     # no temporary left behind


def test_same_data_same_bytes(tmp_path):
    a = save_dataset(tmp_path / "a.npz", _dataset()).read_bytes()
    b = save_dataset(tmp_path / "b.npz", _dataset()).read_bytes()
    assert a == b


def test_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    path = save_dataset(tmp_path / "d.npz", _dataset())
    before = path.read_bytes()

    def boom(*args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(np, "savez", boom)
    with pytest.raises(OSError, match="disk full"):
        save_dataset(path, _dataset(seed=1))
    assert path.read_bytes() == before
    assert list(tmp_path.iterdir()) == [path]


def test_missing_file(tmp_path):
    with pytest.raises(DatasetError, match="no such dataset file.*ifc-bench record"):
        load_dataset(tmp_path / "nope.npz")


def test_corrupt_file(tmp_path):
    path = tmp_path / "bad.npz"
    path.write_bytes(b"not a zip at all")
    with pytest.raises(DatasetError, match=r"not an .npz archive \(starts with b'not a zi'\)"):
        load_dataset(path)
    path.write_bytes(b"PK\x03\x04 but no archive")
    with pytest.raises(DatasetError, match="not a readable .npz dataset"):
        load_dataset(path)


def test_foreign_npz(tmp_path):
    path = tmp_path / "foreign.npz"
    np.savez(path, x=np.zeros(3))
    with pytest.raises(DatasetError, match="not an ifc-bench dataset"):
        load_dataset(path)


def _rewrite(path, **changes):
    with np.load(path) as data:
        contents = {k: data[k] for k in data.files}
    contents.update(changes)
    np.savez(path, **contents)


def test_other_schema_version(tmp_path):
    path = save_dataset(tmp_path / "d.npz", _dataset())
    header = json.loads(str(np.load(path)["header"]))
    header["schema_version"] = SCHEMA_VERSION + 1
    _rewrite(path, header=np.array(json.dumps(header)))
    with pytest.raises(DatasetError, match=f"schema version {SCHEMA_VERSION + 1}, expected"):
        load_dataset(path)


def test_bad_shapes_and_values_are_named(tmp_path):
    path = save_dataset(tmp_path / "d.npz", _dataset())
    with np.load(path) as data:
        commands, positions = data["commands"], data["positions"]
    _rewrite(path, commands=commands[:, 1:])
    with pytest.raises(DatasetError, match=r"commands: expected shape \(8, 20, 2\)"):
        load_dataset(path)
    _rewrite(path, commands=commands, positions=np.where(positions > 0.5, np.nan, positions))
    with pytest.raises(DatasetError, match="positions: expected finite values"):
        load_dataset(path)


def test_truncated_file(tmp_path):
    path = save_dataset(tmp_path / "d.npz", _dataset())
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(DatasetError, match=str(path)):
        load_dataset(path)


def test_default_dictionary_is_six_named_primitives():
    dictionary = default_dictionary()
    assert dictionary.shape == (25, len(PRIMITIVES)) == (25, 6)
    assert np.linalg.matrix_rank(dictionary) == 6
    coefficients = sample_mixtures(np.random.default_rng(0), 500)
    active = (coefficients > 0).sum(axis=1)
    assert set(active) == {2, 3} and np.all(coefficients >= 0)
