"""--dictionary: a user's primitives read, checked, fitted to the actuators, and run end to end.

The command is run through ``eval.cli.main`` (this checkout's code, not the installed script).
"""

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from ifc_bench.eval import cli
from ifc_bench.eval.body import Body
from ifc_bench.eval.dataset import load_dataset
from ifc_bench.eval.dictionary_file import (DictionaryFileError, load_dictionary, mixture_speed_bound,
                                  read_dictionary_file)
from ifc_bench.eval.primitives import MIXTURE_WEIGHTS, default_dictionary, sample_mixtures
from ifc_bench.ifc import RBFFeatures, descent_velocity, mix

FEATURES = RBFFeatures()


def _random(k=4, seed=1, scale=1.0):
    return scale * np.random.default_rng(seed).normal(size=(25, k))


def _main(*args):
    return cli.main([str(a) for a in args])


def test_sample_mixtures_caps_the_mixture_size_at_k():
    rng = np.random.default_rng(0)
    for k, sizes in ((1, {1}), (2, {2}), (3, {2, 3}), (6, {2, 3})):
        a = sample_mixtures(rng, 200, k)
        assert set((a > 0).sum(axis=1)) == sizes
        assert a[a > 0].min() >= MIXTURE_WEIGHTS[0] and a.max() <= MIXTURE_WEIGHTS[1]


def test_speed_bound_bounds_every_mixture_and_is_near_tight():
    rng = np.random.default_rng(0)
    for dictionary in (default_dictionary(FEATURES), _random(4), _random(2)):
        bound = mixture_speed_bound(FEATURES, dictionary)
        betas = mix(dictionary, sample_mixtures(rng, 4000, dictionary.shape[1]))
        q = rng.uniform(0, 1, (4000, 2))
        speeds = np.abs(descent_velocity(FEATURES, betas, q)).max(axis=0)
        assert np.all(speeds <= bound)
        # the bound is the worst case at the worst point; random draws reach a good part of it
        assert np.all(speeds >= 0.3 * bound)


def test_the_default_dictionary_fits_the_actuators():
    limit = np.abs(Body.ctrl_range()).min()
    assert Body.ctrl_range().tolist() == [[-2.0, 2.0], [-2.0, 2.0]]
    assert 0.5 < mixture_speed_bound(FEATURES, default_dictionary(FEATURES)).max() / limit < 1


def test_npy_and_npz_files(tmp_path):
    d = _random()
    np.save(tmp_path / "d.npy", d)
    np.savez(tmp_path / "named.npz", dictionary=d, other=np.zeros(3))
    np.savez(tmp_path / "single.npz", atoms=d)
    np.savez(tmp_path / "ints.npz", dictionary=np.arange(1, 51).reshape(25, 2))
    for name in ("d.npy", "named.npz", "single.npz"):
        array, sha256 = read_dictionary_file(tmp_path / name, FEATURES)
        assert np.array_equal(array, d)
        assert sha256 == hashlib.sha256((tmp_path / name).read_bytes()).hexdigest()
    assert read_dictionary_file(tmp_path / "ints.npz", FEATURES)[0].dtype == np.float64


def test_a_dictionary_within_range_is_kept_as_is(tmp_path):
    np.save(tmp_path / "d.npy", default_dictionary(FEATURES))
    user = load_dictionary(tmp_path / "d.npy", FEATURES, Body.ctrl_range())
    assert user.scale == 1.0 and np.array_equal(user.dictionary, default_dictionary(FEATURES))
    assert user.names == ("atom 1", "atom 2", "atom 3", "atom 4", "atom 5", "atom 6")
    assert user.provenance()["source"] == "d.npy"


def _object_array(path):
    np.save(path, np.array([{"a": 1}] * 25, dtype=object).reshape(25, 1), allow_pickle=True)


BAD = [
    ("missing.npy", None, "cannot be read"),
    ("folder.npy", Path.mkdir, "folder.npy: a folder; expected a .npy or .npz file"),
    ("garbage.npy", b"\x00garbage", "not a readable .npy/.npz file"),
    ("d.txt", _random(), "suffix '.txt'; expected a .npy or .npz file"),
    ("objects.npy", _object_array, "object array"),
    ("flat.npy", np.ones(25), "shape (25,); expected 2-D (F, K) with F = 25"),
    ("cube.npy", np.ones((25, 2, 2)), "shape (25, 2, 2); expected 2-D"),
    ("rows.npy", np.ones((24, 4)), "shape (24, 4); expected F = 25 rows"),
    ("none.npy", np.ones((25, 0)), "expected 1 <= K <= F = 25"),
    ("many.npy", np.ones((25, 26)), "expected 1 <= K <= F = 25"),
    ("nan.npy", np.where(np.eye(25, 3) > 0, np.nan, 1.0), "3 non-finite entries"),
    ("inf.npy", np.full((25, 2), np.inf), "non-finite entries"),
    ("complex.npy", np.ones((25, 2), dtype=complex), "dtype complex128; expected real numbers"),
    ("text.npy", np.full((25, 2), "x"), "dtype <U1; expected real numbers"),
    ("bool.npy", np.ones((25, 2), dtype=bool), "dtype bool; expected real numbers"),
    ("zero.npy", np.c_[np.ones(25), np.zeros(25), np.ones(25)], "atom(s) [2]"),
    ("two.npz", {"a": np.ones((25, 2)), "b": np.ones((25, 2))}, "holds arrays ['a', 'b']"),
    ("unnamed.npz", [np.ones((25, 2)), np.ones((25, 2))], "holds arrays ['arr_0', 'arr_1']"),
    ("empty.npz", {}, "holds arrays []"),
]


def _write(path, content):
    if content is None:
        return
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif callable(content):
        content(path)
    elif isinstance(content, dict):
        np.savez(path, **content)
    elif isinstance(content, list):
        np.savez(path, *content)
    else:
        with open(path, "wb") as f:
            np.save(f, content)


@pytest.mark.parametrize("name, content, needle", BAD, ids=[b[0] for b in BAD])
def test_bad_dictionaries_are_one_line_exit_2_and_nothing_written(name, content, needle,
                                                                 tmp_path, capsys):
    path = tmp_path / name
    _write(path, content)
    before = sorted(tmp_path.iterdir())
    assert _main("reproduce", "--quick", "--no-videos", "--dictionary", path,
                 "--out", tmp_path / "results") == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ifc-bench: error: --dictionary: {path}: ") and needle in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert sorted(tmp_path.iterdir()) == before          # no results folder, no partial
    with pytest.raises(DictionaryFileError, match="expected"):
        load_dictionary(path, FEATURES, Body.ctrl_range())


def test_record_checks_the_dictionary_too(tmp_path, capsys):
    np.save(tmp_path / "rows.npy", np.ones((24, 4)))
    assert _main("record", "--dictionary", tmp_path / "rows.npy",
                 "--out", tmp_path / "demos.npz") == 2
    assert "--dictionary" in capsys.readouterr().err
    np.save(tmp_path / "five.npy", _random(5))
    assert _main("record", "--n-train", 3, "--dictionary", tmp_path / "five.npy",
                 "--out", tmp_path / "demos.npz") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--dictionary: 5 atoms, not fewer than the N = 3" in err
    assert not (tmp_path / "demos.npz").exists()


def test_fit_and_evaluate_take_no_dictionary(capsys):
    assert _main("fit", "--dictionary", "d.npy") == 2
    assert "unrecognized arguments: --dictionary" in capsys.readouterr().err


def test_too_fast_a_dictionary_is_scaled_and_not_clipped_more_than_the_default(tmp_path, capsys):
    fast = 10 * default_dictionary(FEATURES)[:, :4] + _random(4, scale=0.5)
    np.save(tmp_path / "fast.npy", fast)
    assert _main("record", "--dictionary", tmp_path / "fast.npy",
                 "--out", tmp_path / "fast.npz") == 0
    note = [line for line in capsys.readouterr().err.splitlines() if "note" in line]
    user = load_dataset(tmp_path / "fast.npz")
    scale = user.meta["dictionary"]["scale"]
    assert len(note) == 1 and "fast.npy" in note[0] and f"scaled by {scale:.4g}" in note[0]
    assert 0 < scale < 1 and np.array_equal(user.dictionary, fast * scale)
    assert _main("record", "--out", tmp_path / "default.npz") == 0
    default = load_dataset(tmp_path / "default.npz")
    assert user.clipped.mean() <= default.clipped.mean()
    # unscaled, the same tasks would ask for more than the actuators give
    assert np.abs(descent_velocity(FEATURES, mix(fast, user.coefficients)[:, None],
                                   user.positions[:, :-1])).max() > 2


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_reproduce_with_a_users_dictionary_then_fit_and_evaluate_from_its_dataset(tmp_path):
    d = _random(4)
    np.save(tmp_path / "f.npy", d)
    out = tmp_path / "results"
    assert _main("reproduce", "--quick", "--no-videos", "--dictionary", tmp_path / "f.npy",
                 "--out", out) == 0
    results = json.loads((out / "results.json").read_text())
    info = results["dataset"]["dictionary"]
    assert results["config"]["n_components"] == 4 and info["n_atoms"] == 4
    assert info["source"] == "f.npy"
    assert info["sha256"] == hashlib.sha256((tmp_path / "f.npy").read_bytes()).hexdigest()
    dataset = load_dataset(out / "demos.npz")
    assert np.array_equal(dataset.dictionary, d * info["scale"])
    assert dataset.meta["dictionary"] == info
    assert dataset.meta["primitives"] == ["atom 1", "atom 2", "atom 3", "atom 4"]
    assert (out / "fig1_dictionaries.png").is_file()
    # the other steps read the dictionary (and so K) from demos.npz
    assert _main("fit", "--quick", "--dataset", out / "demos.npz",
                 "--out", tmp_path / "models.npz") == 0
    assert (tmp_path / "models.npz").read_bytes() == (out / "models.npz").read_bytes()
    assert _main("evaluate", "--quick", "--dataset", out / "demos.npz", "--models",
                 tmp_path / "models.npz", "--out", tmp_path / "again") == 0
    assert ((tmp_path / "again" / "results.json").read_bytes()
            == (out / "results.json").read_bytes())
