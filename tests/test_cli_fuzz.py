"""Fuzzing the command line's options: every mutated value is one line on stderr, exit 2, and
the old results untouched (issue 11, §2).

Each case gives one option of one subcommand a bad value (wrong type, out of range, empty,
huge, NaN, negative; for a path, a file where a folder belongs, a folder where a file does,
a missing or a corrupt file) beside otherwise good options that point at an old results
folder. The cases run in-process through ``eval.cli.main``; the work itself (recording,
fitting, the sections, the pictures) is replaced by a tripwire, so a case the command
accepted fails at once instead of running a reproduction.

``sweep`` and ``export`` are left out: their values are lists, ranges, addresses and Minari
ids that this table does not model; tests/test_sweep.py and tests/test_minari.py give their
bad inputs case by case.
"""

import contextlib
import dataclasses
import io
import json
import os
import re
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ifc_bench.eval import cli
from ifc_bench.eval.beyond import SECTIONS
from ifc_bench.eval.lasa import command as lasa_command
from ifc_bench.eval.options import build_parser

CASES = {}
"""Subcommand → cases run (``pytest -s`` prints them)."""


class ReachedTheWork(AssertionError):
    """A fuzz case got past every check and started the work."""


def _tripwire(*args, **kwargs):
    raise ReachedTheWork("the command accepted the case and started its work")


_WORK = [(cli.pipeline, "record"), (cli.pipeline, "fit"), (cli.pipeline, "run_evaluation"),
         (cli.pipeline, "fit_and_evaluate"),
         (cli, "make_pictures"), (cli, "write_report"),
         (lasa_command, "load_lasa")]
"""The work, replaced by the tripwire; each section's ``run`` as well (``run_section`` checks
the folder first), and lasa's first step (``run_lasa`` claims --out before it)."""


NOT_FUZZED = ("sweep", "export")


def _value_options():
    """(subcommand, option, parse) for every option that takes a value, from the parser."""
    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    return [(name, action.option_strings[-1], action.type)
            for name, sub in commands.items() if name not in NOT_FUZZED
            for action in sub._actions
            if action.option_strings and action.nargs != 0
            and action.option_strings[-1] not in ("-h", "--help")]


OPTIONS = _value_options()
INT_RANGES = {"--seed": (0, None), "--n-train": (1, 100_000), "--n-test": (1, 100_000),
              "--n-steps": (2, 100_000), "--n-components": (1, 25), "--max-videos": (1, 64),
              "--workers": (1, 1024)}
"""The options' ranges as the README and results.json's schema state them."""


def _valid_int(text, low, high):
    try:
        value = int(text)
    except ValueError:
        return False
    return value >= low and (high is None or value <= high)


def _valid_noise(text):
    try:
        levels = [float(part) for part in text.split(",")]
    except ValueError:
        return False
    return all(0 <= v <= 0.1 for v in levels)


def _valid_ratios(text):
    """``--position-noise``: distinct ratios r in [0, 1e6]."""
    try:
        ratios = [float(part) for part in text.split(",")]
    except ValueError:
        return False
    return all(0 <= r <= 1e6 for r in ratios) and len(set(ratios)) == len(ratios)


_NUMBERISH = st.one_of(
    st.sampled_from(["", " ", "abc", "1.5", "1e3", "nan", "NaN", "inf", "-inf", "-1", "-0.5",
                     "0x10", "1,2", "9" * 400, "-" + "9" * 40, "1e999", "None", "[]", "--"]),
    st.integers(-10 ** 30, 10 ** 30).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(max_size=12))


def _valid_address(text):
    """A dask scheduler's address as ``lasa --scheduler`` takes it: SCHEME://HOST:PORT."""
    found = re.fullmatch(r"(tcp|tls|ucx|ws|wss)://(\S+):([0-9]+)", text)
    return bool(found) and 1 <= int(found[3]) <= 65535


def _bad_value(option):
    """Values the option must refuse."""
    if option in INT_RANGES:
        low, high = INT_RANGES[option]
        return _NUMBERISH.filter(lambda t: not _valid_int(t, low, high))
    if option == "--body":
        return st.one_of(st.sampled_from(["", "Slider", "arm3", "slider,arm", "--"]),
                         st.text(max_size=12)).filter(lambda t: t not in ("slider", "arm"))
    if option == "--scheduler":
        return st.one_of(st.sampled_from(["", "127.0.0.1:8786", "tcp://", "tcp://:8786",
                                          "tcp://host", "tcp://host:0", "tcp://host:65536",
                                          "tcp://host:８７", "tcp://host:²", "http://host:80",
                                          "tcp://my host:8786", "--"]),
                         st.text(max_size=24)).filter(lambda t: not _valid_address(t))
    if option == "--noise":
        return st.one_of(_NUMBERISH, st.lists(_NUMBERISH, min_size=1, max_size=4).map(
            ",".join)).filter(lambda t: not _valid_noise(t))
    if option == "--position-noise":
        return st.one_of(_NUMBERISH, st.sampled_from(["0,0", "10,1e1", "0,-1"]),
                         st.lists(_NUMBERISH, min_size=1, max_size=4).map(",".join)).filter(
            lambda t: not _valid_ratios(t))
    raise KeyError(option)


def _folders(root):
    """An old results folder (ifc-bench's marker, results and models) and some bad paths."""
    old = root / "old"
    old.mkdir()
    (old / ".ifc-bench").write_text(json.dumps({"made_by": "ifc-bench"}) + "\n")
    for name, text in (("results.json", "{\"old\": true}\n"), ("models.npz", "old models"),
                       ("demos.npz", "old demos"), ("samples.npz", "old samples")):
        (old / name).write_text(text)
    (root / "a_file.txt").write_text("the user's notes\n")
    (root / "theirs").mkdir()
    (root / "theirs" / "notes.txt").write_text("the user's folder\n")
    (root / "empty.npy").write_bytes(b"")
    (root / "garbage.npz").write_bytes(b"PK\x03\x04 not a zip")
    (root / "empty_dir").mkdir()
    return old


PATHS = {
    # Files where a folder belongs, a folder that is not ifc-bench's, under a file, nothing.
    "reproduce --out": ["a_file.txt", "theirs", "a_file.txt/sub", ""],
    "evaluate --out": ["a_file.txt", "a_file.txt/sub", ""],
    "lasa --out": ["a_file.txt", "theirs", "a_file.txt/sub", ""],
    "record --out": ["empty_dir", "a_file.txt/demos.npz", "", "old"],
    "fit --out": ["empty_dir", "a_file.txt/models.npz", "", "old"],
    "--dataset": ["missing.npz", "empty_dir", "garbage.npz", "a_file.txt", "", "old/demos.npz"],
    "--models": ["missing.npz", "empty_dir", "garbage.npz", "", "old/models.npz"],
    "--results": ["missing", "a_file.txt", "empty_dir", "theirs", ""],
    "--dictionary": ["missing.npy", "empty_dir", "empty.npy", "garbage.npz", "a_file.txt", ""],
}
"""Bad values of each path option (relative to the test's folder), per command or option."""
PATH_OPTIONS = {key.split()[-1] for key in PATHS}


def _good_rest(command, option, old):
    """Good options beside the mutated one, aimed at the old results where they can be."""
    rest = {"reproduce": ["--quick", "--no-videos", "--out", str(old)],
            "record": ["--quick", "--out", str(old / "demos.npz")],
            "fit": ["--quick", "--dataset", str(old / "demos.npz"),
                    "--out", str(old / "models.npz")],
            "evaluate": ["--quick", "--dataset", str(old / "demos.npz"),
                         "--models", str(old / "models.npz"), "--out", str(old)],
            "figures": ["--results", str(old)], "video": ["--results", str(old)],
            "lasa": ["--quick", "--no-videos", "--out", str(old)]}.get(
        command, ["--quick", "--results", str(old)])
    if option in rest:                                # the mutated option replaces the good
        i = rest.index(option)
        rest = rest[:i] + rest[i + 2:]
    return rest


def _case(data, old):
    command, option, _ = data.draw(st.sampled_from(OPTIONS))
    path_key = f"{command} {option}" if f"{command} {option}" in PATHS else option
    if path_key in PATHS:
        value = str(old.parent / data.draw(st.sampled_from(PATHS[path_key])))
        value = "" if value.endswith(os.sep) or value == str(old.parent) else value
    else:
        value = data.draw(_bad_value(option))
    how = data.draw(st.sampled_from(["separate", "equals", "missing", "before"]))
    rest = _good_rest(command, option, old)
    if how == "missing":                 # the option last, with no value
        return command, option, [command, *rest, option]
    if how == "before":                  # a command's option before the command
        return command, option, [option, value or "5", command, *rest]
    if how == "equals":
        return command, option, [command, f"{option}={value}", *rest]
    return command, option, [command, option, value, *rest]


def _snapshot(root):
    return {str(p.relative_to(root)): p.read_bytes() if p.is_file() else None
            for p in sorted(root.rglob("*"))}


@pytest.fixture(scope="module")
def fuzz_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("cli_fuzz")
    old = _folders(root)
    before = os.getcwd()
    os.chdir(root)                       # the default paths (./results) land here, if at all
    try:
        yield root, old, _snapshot(root)
    finally:
        os.chdir(before)
        print(f"\nCLI fuzz cases per command: {dict(sorted(CASES.items()))}, "
              f"{sum(CASES.values())} in all")


@settings(max_examples=1500, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@pytest.mark.slow  # measured over 5 s (README, Tests)
@given(data=st.data())
def test_fuzzed_options_give_one_line_and_exit_2_and_touch_nothing(data, fuzz_root):
    root, old, snapshot = fuzz_root
    command, option, argv = _case(data, old)
    CASES[command] = CASES.get(command, 0) + 1
    err, out = io.StringIO(), io.StringIO()
    with contextlib.ExitStack() as stack:
        for owner, name in _WORK:
            stack.enter_context(mock.patch.object(owner, name, _tripwire))
        stack.enter_context(mock.patch.dict(SECTIONS, {
            name: dataclasses.replace(entry, run=_tripwire) for name, entry in SECTIONS.items()}))
        stack.enter_context(contextlib.redirect_stderr(err))
        stack.enter_context(contextlib.redirect_stdout(out))
        code = cli.main(argv)
    message = err.getvalue()
    assert code == 2, (argv, code, message)
    assert message.count("\n") == 1 and message.startswith("ifc-bench: error: "), (argv, message)
    assert "Traceback" not in message and not out.getvalue(), argv
    if option not in PATH_OPTIONS:        # a bad value is named by its option
        assert f"{option}" in message, (argv, message)
    assert _snapshot(root) == snapshot, argv          # the old results and the user's files


def test_ctrl_c_is_one_line_exit_130_and_the_old_results_stay(tmp_path, monkeypatch, capsys):
    old = _folders(tmp_path)
    snapshot = _snapshot(tmp_path)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli.pipeline, "record", interrupted)
    for argv in (["reproduce", "--quick", "--no-videos", "--out", str(old)],
                 ["record", "--quick", "--out", str(tmp_path / "new" / "demos.npz")]):
        assert cli.main(argv) == 130
        err = capsys.readouterr().err
        assert err == "ifc-bench: interrupted; the old results are untouched\n"
        assert _snapshot(tmp_path) == snapshot or not (tmp_path / "new" / "demos.npz").exists()
    assert {k: v for k, v in _snapshot(tmp_path).items() if not k.startswith("new")} == snapshot
