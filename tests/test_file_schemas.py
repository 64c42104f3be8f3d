"""Every bad results file is refused at load: one line naming the file and the field, exit 2.

The corruptions are the ones issue 11 measured as tracebacks or silent acceptance, each run
through the command that reads the file (in-process ``cli.main``, so the tests check this
tree's code); the fuzz tests mutate every field of each file kind at the loader level.
"""

import json
import shutil

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ifc_bench.eval import cli
from ifc_bench.eval.dataset import load_dataset
from ifc_bench.eval.files import DatasetError
from ifc_bench.eval.models import load_models
from ifc_bench.eval.paper import load_report_results, load_samples
from ifc_bench.eval.report.document import report_blocks
from ifc_bench.eval.schema import load_results

FUZZ = settings(max_examples=60, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])
"""Modest and reproducible: the same cases every run, a few seconds per file kind."""

FUZZ_RESULTS = settings(FUZZ, max_examples=400)
"""results.json loads in milliseconds, and has some 2,000 fields to reach."""

FUZZ_CASES = {}
"""File kind → fuzz cases run, counted for the report (``pytest -s`` prints them)."""


@pytest.fixture(scope="module")
def valid(quick_results, tmp_path_factory):
    """The quick reproduction's four files and its figures (which a refused ``figures`` must
    leave as they were), copied once (no videos)."""
    out = tmp_path_factory.mktemp("valid") / "results"
    out.mkdir()
    for name in ("demos.npz", "models.npz", "samples.npz", "results.json", ".ifc-bench"):
        shutil.copy2(quick_results / name, out / name)
    for figure in quick_results.glob("fig*.png"):
        shutil.copy2(figure, out / figure.name)
    yield out
    print(f"\nfuzz cases per file kind: {FUZZ_CASES}")


def _npz(path):
    with np.load(path) as data:
        return {name: data[name] for name in data.files}


def _header(contents, change):
    """``contents`` with its JSON header changed in place by ``change(header)``."""
    header = json.loads(str(contents["header"]))
    change(header)
    return {**contents, "header": np.array(json.dumps(header))}


def _set(contents, name, value):
    return {**contents, name: value}


def _poke(contents, name, value, index=0):
    array = contents[name].copy()
    array.reshape(-1)[index] = value
    return _set(contents, name, array)


def _drop(contents, name):
    return {k: v for k, v in contents.items() if k != name}


DEMOS = {
    "1-D dictionary": (lambda c: _set(c, "dictionary", c["dictionary"][:, 0]), "dictionary"),
    "velocity_response [NaN]": (lambda c: _header(c, lambda h: h["meta"].update(
        velocity_response=[float("nan")])), "header.meta.velocity_response[0]"),
    "velocity_response 'abc'": (lambda c: _header(c, lambda h: h["meta"].update(
        velocity_response="abc")), "header.meta.velocity_response"),
    "positions 1e30": (lambda c: _poke(c, "positions", 1e30, 7), "positions"),
    "positions outside the box": (lambda c: _set(c, "positions", c["positions"] + 3),
                                  "positions"),
    "complex positions": (lambda c: _set(c, "positions", c["positions"] + 0j), "positions"),
    "NaN commands": (lambda c: _poke(c, "commands", np.nan), "commands"),
    "int limit": (lambda c: _set(c, "limit", c["limit"].astype(int)), "limit"),
    "short coefficients": (lambda c: _set(c, "coefficients", c["coefficients"][1:]),
                           "coefficients"),
    "no coefficients": (lambda c: _drop(c, "coefficients"), "coefficients"),
    "lam -1": (lambda c: _header(c, lambda h: h.update(lam=-1)), "header.lam"),
    "grid [5]": (lambda c: _header(c, lambda h: h["features"].update(grid=[5])),
                 "header.features.grid"),
    "header not JSON": (lambda c: _set(c, "header", np.array("{")), "header"),
    "header a list": (lambda c: _set(c, "header", np.array("[1, 2]")), "header"),
}

MODELS = {
    "header a JSON list": (lambda c: _set(c, "header", np.array("[]")), "header"),
    "no fits": (lambda c: _header(c, lambda h: h.pop("fits")), "header.fits"),
    "fits of ints": (lambda c: _header(c, lambda h: h.update(fits=[1, 2, 3])),
                     "header.fits[0]"),
    "too few fits": (lambda c: _header(c, lambda h: h.update(fits=h["fits"][:2])),
                     "header.fits"),
    "NaN loss": (lambda c: _header(c, lambda h: h["fits"][1].update(loss=float("nan"))),
                 "header.fits[1].loss"),
    "n_iter -1": (lambda c: _header(c, lambda h: h["fits"][2].update(n_iter=-1)),
                  "header.fits[2].n_iter"),
    "int array": (lambda c: _set(c, "level0_full", c["level0_full"].astype(int)),
                  "level0_full"),
    "NaN array": (lambda c: _poke(c, "level1_from_coefficients", np.nan, 3),
                  "level1_from_coefficients"),
    "inf array": (lambda c: _poke(c, "level2_full", np.inf), "level2_full"),
    "complex array": (lambda c: _set(c, "level0_full", c["level0_full"] * 1j), "level0_full"),
    "1-D array": (lambda c: _set(c, "level0_full", c["level0_full"].ravel()), "level0_full"),
    "wrong rows": (lambda c: _set(c, "level0_full", c["level0_full"][:20]), "level0_full"),
    "(25, 2) under K = 6": (lambda c: _set(c, "level0_full", c["level0_full"][:, :2]),
                            "level0_full"),
    "missing level": (lambda c: _drop(c, "level2_from_coefficients_first_order"),
                      "level2_from_coefficients_first_order"),
    "another schema version": (lambda c: _header(c, lambda h: h.update(schema_version=99)),
                               "header.schema_version"),
}

SAMPLES = {
    "NaN error": (lambda c: _poke(c, "level0/4.2/flat/new_start/rel_l2", np.nan),
                  "level0/4.2/flat/new_start/rel_l2"),
    "NaN example": (lambda c: _poke(c, "examples/beta", np.nan), "examples/beta"),
    "empty array": (lambda c: _set(c, "level1/4.1/train/rel_l2", np.zeros(0)),
                    "level1/4.1/train/rel_l2"),
    "negative error": (lambda c: _poke(c, "level2/4.2/full/same_start/disp_l2", -1.0),
                       "level2/4.2/full/same_start/disp_l2"),
    "position 1e30": (lambda c: _poke(c, "examples/demonstrator/same_start", 1e30),
                      "examples/demonstrator/same_start"),
    "text array": (lambda c: _set(c, "examples/4.1/coefficients", np.array(["a", "b"])),
                   "examples/4.1/coefficients"),
    "wrong shape": (lambda c: _set(c, "examples/full/new_start",
                                   c["examples/full/new_start"][:, 0]), "examples/full/new_start"),
    "missing entry": (lambda c: _drop(c, "examples/flat/beta"), "examples/flat/beta"),
    "no header": (lambda c: _drop(c, "header"), "header"),
    "schema version 0": (lambda c: _header(c, lambda h: h.update(schema_version=0)),
                         "header.schema_version"),
}


def _results(change):
    def corrupt(text):
        value = json.loads(text)
        change(value)
        return json.dumps(value)
    return corrupt


RESULTS = {
    "{}": (lambda text: "{}", "results.schema_version"),
    "[]": (lambda text: "[]", "results"),
    "null": (lambda text: "null", "results"),
    "truncated": (lambda text: text[: len(text) // 2], "results"),
    "config a string": (_results(lambda r: r.update(config="abc")), "results.config"),
    "levels an object": (_results(lambda r: r.update(levels={})), "results.levels"),
    "NaN literal": (_results(lambda r: r["levels"][0]["experiment_4_1"]["train"].update(
        rel_l2_mean=float("nan"))), "results.levels[0].experiment_4_1.train.rel_l2_mean"),
    "n_train -5": (_results(lambda r: r["config"].update(n_train=-5)), "results.config.n_train"),
    "n_train '40'": (_results(lambda r: r["config"].update(n_train="40")),
                     "results.config.n_train"),
    "noise inf": (_results(lambda r: r["config"].update(noise_levels=[0, float("inf")])),
                  "results.config.noise_levels[1]"),
    "an unknown config key": (_results(lambda r: r["config"].update(extra=1)), "results.config"),
    "too few levels": (_results(lambda r: r.update(levels=r["levels"][:1])), "results.levels"),
    "no dataset": (_results(lambda r: r.pop("dataset")), "results.dataset"),
    "schema version 2": (_results(lambda r: r.update(schema_version=2)),
                         "results.schema_version"),
    # Inner fields the report and the figures read (eval/paper/results_fields.py).
    "no full learner's fit": (_results(lambda r: r["levels"][0]["experiment_4_2"]["full"].pop(
        "fit")), "results.levels[0].experiment_4_2.full.fit"),
    "fit n_iter 2.5": (_results(lambda r: r["levels"][1]["experiment_4_2"]["full"]["fit"].update(
        n_iter=2.5)), "results.levels[1].experiment_4_2.full.fit.n_iter"),
    "no policy field": (_results(lambda r: r["levels"][2]["experiment_4_2"]["oracle"].pop(
        "policy_field")), "results.levels[2].experiment_4_2.oracle.policy_field"),
    "a ci95 of one": (_results(lambda r: r["levels"][0]["experiment_4_1"]["test"].update(
        rel_l2_ci95=[0.1])), "results.levels[0].experiment_4_1.test.rel_l2_ci95"),
    "a mean 'x'": (_results(lambda r: r["levels"][1]["experiment_4_2"]["stand_still"][
        "new_start"].update(disp_l2_mean="x")),
        "results.levels[1].experiment_4_2.stand_still.new_start.disp_l2_mean"),
    "no ratio": (_results(lambda r: r["levels"][0]["experiment_4_2"]["ratios"].pop("full/flat")),
                 "results.levels[0].experiment_4_2.ratios.full/flat"),
    "no validation rows": (_results(lambda r: r["levels"][0]["experiment_4_2"][
        "validation"].update(flat=[])), "results.levels[0].experiment_4_2.validation.flat"),
    "a hyperparameter 'big'": (_results(lambda r: r["levels"][2]["experiment_4_2"][
        "hyperparameters"]["flat"].update(ridge="big")),
        "results.levels[2].experiment_4_2.hyperparameters.flat.ridge"),
    "no cosines": (_results(lambda r: r["levels"][0]["experiment_4_1"]["dictionary"].update(
        cosine=[])), "results.levels[0].experiment_4_1.dictionary.cosine"),
    "velocity_response [1, 'h']": (_results(lambda r: r["dataset"].update(
        velocity_response=[1, "h"])), "results.dataset.velocity_response[1]"),
}


def _refused(capsys, argv, path, field, folder):
    """``argv`` exits 2 with one line on stderr naming ``path`` and ``field``, and every file
    of ``folder`` is as it was."""
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and captured.err.startswith("ifc-bench: error: "), \
        captured.err
    assert str(path) in captured.err and f": {field}: " in captured.err, captured.err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def _corrupt_copy(valid, tmp_path, name, corrupt):
    folder = tmp_path / "results"
    shutil.copytree(valid, folder)
    path = folder / name
    if name.endswith(".npz"):
        np.savez(path, **corrupt(_npz(path)))
    else:
        path.write_text(corrupt(path.read_text()))
    return folder, path


@pytest.mark.parametrize("case", DEMOS)
def test_a_bad_dataset_is_refused(case, valid, tmp_path, capsys):
    corrupt, field = DEMOS[case]
    folder, path = _corrupt_copy(valid, tmp_path, "demos.npz", corrupt)
    _refused(capsys, ["fit", "--quick", "--dataset", str(path), "--out",
                      str(folder / "m.npz")], path, field, folder)
    _refused(capsys, ["figures", "--results", str(folder)], path, field, folder)


@pytest.mark.parametrize("case", MODELS)
def test_bad_models_are_refused(case, valid, tmp_path, capsys):
    corrupt, field = MODELS[case]
    folder, path = _corrupt_copy(valid, tmp_path, "models.npz", corrupt)
    _refused(capsys, ["evaluate", "--quick", "--dataset", str(folder / "demos.npz"),
                      "--models", str(path), "--out", str(tmp_path / "new")],
             path, field, folder)
    assert not (tmp_path / "new").exists()
    _refused(capsys, ["figures", "--results", str(folder)], path, field, folder)


@pytest.mark.parametrize("case", SAMPLES)
def test_bad_samples_are_refused(case, valid, tmp_path, capsys):
    corrupt, field = SAMPLES[case]
    folder, path = _corrupt_copy(valid, tmp_path, "samples.npz", corrupt)
    for command in ("figures", "video"):
        _refused(capsys, [command, "--results", str(folder)], path, field, folder)


@pytest.mark.parametrize("case", RESULTS)
def test_bad_results_are_refused(case, valid, tmp_path, capsys):
    corrupt, field = RESULTS[case]
    folder, path = _corrupt_copy(valid, tmp_path, "results.json", corrupt)
    for command in ("figures", "online"):
        _refused(capsys, [command, "--results", str(folder)], path, field, folder)


@pytest.mark.parametrize("given, option", [("models.npz", "--dataset"),
                                             ("samples.npz", "--dataset"),
                                             ("demos.npz", "--models"),
                                             ("samples.npz", "--models")])
def test_a_file_of_another_kind_is_named_as_such(given, option, valid, tmp_path, capsys):
    # once, a models file given as the dataset was refused for its schema version
    kinds = {"demos.npz": ("dataset", "ifc-bench record"),
             "models.npz": ("models", "ifc-bench fit"),
             "samples.npz": ("samples", "ifc-bench evaluate")}
    files = {"--dataset": valid / "demos.npz", "--models": valid / "models.npz",
             option: valid / given}
    before = {p.name: p.read_bytes() for p in valid.iterdir()}
    argv = ["evaluate", "--quick", "--dataset", str(files["--dataset"]), "--models",
            str(files["--models"]), "--out", str(tmp_path / "new")]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    expected = kinds["demos.npz" if option == "--dataset" else "models.npz"]
    assert err == (f"ifc-bench: error: {option}: {valid / given}: a {kinds[given][0]} file "
                   f"('{kinds[given][1]}' writes it); expected the {expected[0]} file "
                   f"'{expected[1]}' writes\n"), err
    assert {p.name: p.read_bytes() for p in valid.iterdir()} == before
    assert not (tmp_path / "new").exists()


def test_the_files_carry_their_versions(valid):
    results, config = load_results(valid / "results.json")
    samples_header = json.loads(str(_npz(valid / "samples.npz")["header"]))
    for header in (results, samples_header):
        assert header["schema_version"] == 1 and header["ifc_bench_version"]
    dataset = load_dataset(valid / "demos.npz")
    assert len(load_models(valid / "models.npz", config, dataset)) == len(config.noise_levels)
    assert "header" not in load_samples(valid / "samples.npz", config, dataset)


# Fuzzing: each field of each kind mutated, reshaped, retyped or cut; the loader either
# refuses the file with one DatasetError line naming it, or loads it.

_VALUES = st.sampled_from([np.nan, np.inf, -np.inf, 1e30, -1e30, -1.0, 0.0, 0.5, 3.0])
_JSON = st.sampled_from([None, True, -5, 0, 2.5, 1e300, float("nan"), "abc", "", [], {},
                         [1.0, "x"], {"a": 1}, 2 ** 70])


def _paths(tree, here=()):
    """Every path of keys and indices into a JSON tree."""
    found = [here]
    if isinstance(tree, dict):
        for key, value in tree.items():
            found += _paths(value, (*here, key))
    elif isinstance(tree, list):
        for i, value in enumerate(tree[:4]):
            found += _paths(value, (*here, i))
    return found


def _mutate_json(data, tree):
    """``tree`` (a copy) with one value replaced or removed; the root may be replaced."""
    tree = json.loads(json.dumps(tree))
    path = data.draw(st.sampled_from(_paths(tree)))
    value = data.draw(_JSON)
    if not path:
        return value
    parent = tree
    for step in path[:-1]:
        parent = parent[step]
    if data.draw(st.booleans()) and isinstance(parent, dict):
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return tree


def _mutate_array(data, array):
    how = data.draw(st.sampled_from(["value", "dtype", "ravel", "cut", "axis", "empty"]))
    if how == "value" and array.size and array.dtype.kind == "f":
        array = array.copy()
        array.reshape(-1)[data.draw(st.integers(0, array.size - 1))] = data.draw(_VALUES)
    elif how == "dtype":
        kind = data.draw(st.sampled_from([np.int64, np.complex128, np.bool_, np.float32, "U3"]))
        # Text (a header) has no numeric value: a number of its shape stands in for it.
        array = (np.zeros(array.shape, kind) if array.dtype.kind == "U" and kind != "U3"
                 else array.astype(kind))
    elif how == "ravel":
        array = array.ravel()
    elif how == "cut" and array.ndim:
        axis = data.draw(st.integers(0, array.ndim - 1))
        array = np.take(array, range(data.draw(st.integers(0, array.shape[axis]))), axis)
    elif how == "axis":
        array = array[None]
    elif how == "empty":
        array = np.zeros((0,))
    return array


def _mutate_npz(data, contents):
    name = data.draw(st.sampled_from(sorted(contents)))
    how = data.draw(st.sampled_from(["array", "header", "drop"]))
    if how == "drop":
        return _drop(contents, name)
    if how == "header":
        header = json.loads(str(contents["header"]))
        return _set(contents, "header", np.array(json.dumps(_mutate_json(data, header))))
    return _set(contents, name, _mutate_array(data, contents[name]))


def _loads_or_refuses(load, path):
    """Run ``load``: a valid load, or a DatasetError of one line naming ``path``."""
    try:
        load()
    except DatasetError as exc:
        assert str(exc).startswith(f"{path}: ") and "\n" not in str(exc), str(exc)


def _fuzz_npz(data, valid, tmp, name, load):
    FUZZ_CASES[name] = FUZZ_CASES.get(name, 0) + 1
    path = tmp / name
    if data.draw(st.integers(0, 9)) == 0:       # a file cut short
        raw = (valid / name).read_bytes()
        path.write_bytes(raw[:data.draw(st.integers(0, len(raw) - 1))])
    else:
        np.savez(path, **_mutate_npz(data, _npz(valid / name)))
    _loads_or_refuses(lambda: load(path), path)


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module")
def loaded(valid):
    """The valid reproduction's config and dataset, which the models and samples follow."""
    _, config = load_results(valid / "results.json")
    return config, load_dataset(valid / "demos.npz")


@FUZZ
@given(data=st.data())
def test_fuzz_demos(data, valid, fuzz_dir):
    _fuzz_npz(data, valid, fuzz_dir, "demos.npz", load_dataset)


@FUZZ
@given(data=st.data())
def test_fuzz_models(data, valid, fuzz_dir, loaded):
    _fuzz_npz(data, valid, fuzz_dir, "models.npz", lambda p: load_models(p, *loaded))


@FUZZ
@given(data=st.data())
def test_fuzz_samples(data, valid, fuzz_dir, loaded):
    _fuzz_npz(data, valid, fuzz_dir, "samples.npz", lambda p: load_samples(p, *loaded))


@FUZZ_RESULTS
@given(data=st.data())
def test_fuzz_results(data, valid, fuzz_dir):
    FUZZ_CASES["results.json"] = FUZZ_CASES.get("results.json", 0) + 1
    path, text = fuzz_dir / "results.json", (valid / "results.json").read_text()
    if data.draw(st.integers(0, 9)) == 0:
        path.write_text(text[:data.draw(st.integers(0, len(text) - 1))])
    else:
        path.write_text(json.dumps(_mutate_json(data, json.loads(text))))
    accepted = []
    _loads_or_refuses(lambda: accepted.append(load_report_results(path)[0]), path)
    if accepted:                 # what loads, the report can render: no KeyError or TypeError
        report_blocks(accepted[0])
