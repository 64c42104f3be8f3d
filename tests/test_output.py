"""Nothing of the user's is lost: --out refuses what ifc-bench did not make, the swap is
crash-safe at each step, concurrent writers of one folder lose nothing, modes keep the umask."""

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from ifc_bench.eval import cli
from ifc_bench.eval.files import atomic_write
from ifc_bench.eval.options import build_parser
from ifc_bench.eval.output import MARKER, OutputError, staged_directory, update_json

ROOT = Path(__file__).resolve().parents[1]


def _results(folder, text):
    folder.mkdir()
    (folder / MARKER).write_text("{}\n")
    (folder / "results.json").write_text(text)


def test_out_that_is_a_file_is_refused_and_kept(tmp_path, capsys):
    target = tmp_path / "mine.txt"
    target.write_text("my notes")
    assert cli.main(["reproduce", "--quick", "--no-videos", "--out", str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out:" in err[0] and "is a file" in err[0] and "--force" in err[0]
    assert target.read_text() == "my notes"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.txt"]


def test_out_folder_with_the_users_files_is_refused_and_kept(tmp_path, capsys):
    target = tmp_path / "results"
    target.mkdir()
    (target / "notes.txt").write_text("keep me")
    assert cli.main(["reproduce", "--quick", "--no-videos", "--out", str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "did not make (notes.txt)" in err[0]
    assert (target / "notes.txt").read_text() == "keep me"


def test_missing_empty_and_own_folders_are_replaced_force_replaces_the_rest(tmp_path):
    for name, prepare in (("missing", lambda p: None), ("empty", Path.mkdir),
                          ("own", lambda p: _results(p, "old"))):
        target = tmp_path / name
        prepare(target)
        with staged_directory(target) as stage:
            (stage / "results.json").write_text("new")
        assert (target / "results.json").read_text() == "new" and (target / MARKER).is_file()
    foreign = tmp_path / "foreign"
    foreign.write_text("a file")
    with pytest.raises(OutputError, match="is a file"):
        staged_directory(foreign).__enter__()
    with staged_directory(foreign, force=True) as stage:
        (stage / "results.json").write_text("new")
    assert (foreign / "results.json").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty", "foreign", "missing", "own"]


def test_a_failed_run_leaves_the_old_results_and_no_staging(tmp_path):
    target = tmp_path / "results"
    _results(target, "old")
    with pytest.raises(RuntimeError):
        with staged_directory(target) as stage:
            (stage / "results.json").write_text("half")
            raise RuntimeError("interrupted")
    assert (target / "results.json").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


_SWAP = """
import sys
from pathlib import Path
from ifc_bench.eval.output import staged_directory
with staged_directory(Path(sys.argv[1])) as stage:
    (stage / "results.json").write_text("new")
    (stage / "models.npz").write_text("new")
    if sys.argv[2] == "during-work":
        import os
        os._exit(75)
"""


@pytest.mark.parametrize("step", ["during-work", "before-swap", "after-exchange"])
def test_a_run_killed_at_any_step_leaves_old_or_new_results_and_is_cleaned_up(tmp_path, step):
    target = tmp_path / "results"
    _results(target, "old")
    env = {**os.environ, "IFC_BENCH_FAULT": step}
    killed = subprocess.run([sys.executable, "-c", _SWAP, str(target), step], env=env,
                            capture_output=True, text=True, timeout=120)
    assert killed.returncode == 75, killed.stderr
    files = {p.name: p.read_text() for p in target.iterdir()}
    if step == "after-exchange":
        assert files == {MARKER: '{"made_by": "ifc-bench"}\n', "results.json": "new",
                         "models.npz": "new"}
    else:
        assert files == {MARKER: "{}\n", "results.json": "old"}
    assert len(list(tmp_path.iterdir())) == 2          # the killed run's staging is left
    with staged_directory(target) as stage:            # the next run cleans it up
        (stage / "results.json").write_text("next")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]
    assert (target / "results.json").read_text() == "next"


_WRITER = """
import sys
from ifc_bench.eval.output import update_json
for i in range(int(sys.argv[3])):
    update_json(sys.argv[1], lambda r, i=i: r.setdefault("beyond", {}).update(
        {f"{sys.argv[2]}{i}": i}))
"""


def test_two_concurrent_writers_of_one_results_file_lose_nothing(tmp_path):
    target = tmp_path / "results"
    _results(target, json.dumps({"config": {}}))
    writers = [subprocess.Popen([sys.executable, "-c", _WRITER, str(target / "results.json"),
                                 name, "40"]) for name in ("a", "b")]
    assert [w.wait(timeout=120) for w in writers] == [0, 0]
    beyond = json.loads((target / "results.json").read_text())["beyond"]
    assert sorted(beyond) == sorted(f"{n}{i}" for n in "ab" for i in range(40))
    update_json(target / "results.json", lambda r: r.update(done=True))
    assert json.loads((target / "results.json").read_text())["done"] is True


def test_written_files_and_folders_keep_the_users_umask(tmp_path):
    old = os.umask(0o027)
    try:
        path = atomic_write(tmp_path / "a.json", lambda f: f.write(b"{}"))
        with staged_directory(tmp_path / "results") as stage:
            (stage / "x").write_text("1")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert stat.S_IMODE((tmp_path / "results").stat().st_mode) == 0o750


def test_old_results_stranded_by_the_fallback_swap_are_restored_not_deleted(tmp_path):
    target = tmp_path / "results"
    stranded = tmp_path / ".results.old-x1"             # killed between the two renames
    stranded.mkdir()
    _results(stranded / "previous", "old")
    with pytest.raises(RuntimeError):
        with staged_directory(target):
            raise RuntimeError("interrupted")
    assert (target / "results.json").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_a_folder_the_steps_wrote_can_be_replaced_by_reproduce(tmp_path):
    out = tmp_path / "results"
    quick = ["--quick", "--n-train", "12", "--n-test", "3", "--n-steps", "30"]
    assert cli.main(["record", *quick, "--out", str(out / "demos.npz")]) == 0
    assert (out / MARKER).is_file()
    assert cli.main(["fit", *quick, "--dataset", str(out / "demos.npz"),
                     "--out", str(out / "models.npz")]) == 0
    assert cli.main(["reproduce", *quick, "--no-videos", "--out", str(out)]) == 0
    assert (out / "results.json").is_file() and (out / MARKER).is_file()


@pytest.mark.parametrize("args, message", [
    (["record", "--out", "{file}"], "a_file exists in a folder ifc-bench did not make"),
    (["fit", "--out", "{dir}/thesis.txt"], "thesis.txt exists in a folder ifc-bench did not"),
    (["evaluate", "--out", "{dir}"], "a_dir holds files ifc-bench did not make (thesis.txt)"),
    (["evaluate", "--out", "{file}"], "a_file is a file, not a results folder"),
])
def test_the_steps_overwrite_no_file_ifc_bench_did_not_make(tmp_path, capsys, args, message):
    """record, fit and evaluate write into the user's folders only what is new there: an
    existing file is theirs unless its folder carries ifc-bench's marker (or --force)."""
    (tmp_path / "a_dir").mkdir()
    (tmp_path / "a_dir" / "thesis.txt").write_text("my thesis")
    (tmp_path / "a_file").write_text("mine")
    args = [a.format(dir=tmp_path / "a_dir", file=tmp_path / "a_file") for a in args]
    assert cli.main([*args, "--quick"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ifc-bench: error: --out:") and message in err[0]
    assert "--force" in err[0]
    assert (tmp_path / "a_file").read_text() == "mine"
    assert (tmp_path / "a_dir" / "thesis.txt").read_text() == "my thesis"
    assert sorted(p.name for p in (tmp_path / "a_dir").iterdir()) == ["thesis.txt"]


def test_the_steps_replace_their_own_files_and_force_replaces_the_users(tmp_path):
    out = tmp_path / "results"
    quick = ["--quick", "--n-train", "12", "--n-test", "3", "--n-steps", "30"]
    assert cli.main(["record", *quick, "--out", str(out / "demos.npz")]) == 0
    first = (out / "demos.npz").read_bytes()
    assert cli.main(["record", *quick, "--seed", "1", "--out", str(out / "demos.npz")]) == 0
    assert (out / "demos.npz").read_bytes() != first       # replaced: the folder is ours
    mine = tmp_path / "mine.npz"
    mine.write_text("not a dataset")
    assert cli.main(["record", *quick, "--out", str(mine), "--force"]) == 0
    assert mine.read_bytes()[:2] == b"PK"


@pytest.mark.parametrize("args, message", [
    (["record", "--out", "{dir}"], "is a folder; expected a file path"),
    (["fit", "--out", "{file}/models.npz"], "is a file, so"),
    (["evaluate", "--out", "{file}/sub"], "is a file, so"),
    (["record", "--out", ""], "names nothing"),
    (["reproduce", "--out", "{file}/deeper/results"], "is a file, so"),
])
def test_unwritable_out_is_refused_before_any_work(tmp_path, capsys, args, message):
    (tmp_path / "a_dir").mkdir()
    (tmp_path / "a_file").write_text("mine")
    args = [a.format(dir=tmp_path / "a_dir", file=tmp_path / "a_file") for a in args]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ifc-bench: error: --out:") and message in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_dir", "a_file"]
    assert (tmp_path / "a_file").read_text() == "mine"


@pytest.mark.parametrize("args, message", [
    (["--seed", "5", "reproduce"], "--seed: options go after the command"),
    (["reproduce", "--n-train", "x"], "--n-train: expected an integer, got 'x'"),
    ([], "expected a command: one of reproduce, record, fit, evaluate, "),
])
def test_command_line_errors_are_one_line_naming_the_option_once(capsys, args, message):
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    name = message.split(":")[0]
    assert f"{name}: {name}:" not in err[0] and "argument " not in err[0]


def test_the_bare_command_lists_every_subcommand(capsys):
    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    assert cli.main([]) == 2
    listed = capsys.readouterr().err.strip().split("one of ", 1)[1].split(", ")
    assert sorted(listed) == sorted(commands) and len(commands) >= 17


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_version_help_and_python_dash_m(capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["--version"])
    assert stop.value.code == 0 and capsys.readouterr().out.startswith("ifc-bench ")
    for command in ("record", "fit", "evaluate", "figures", "video"):
        text = subprocess.run([sys.executable, "-m", "ifc_bench", command, "--help"],
                              capture_output=True, text=True, timeout=120).stdout
        for option in ("--out", "--dataset", "--models", "--results"):
            if option in text:       # every option it has comes with a help line
                line = next(x for x in text.splitlines() if x.strip().startswith(option))
                assert "default" in line or len(line.split()) > 2, (command, line)
        assert "{" not in text, text


def test_ctrl_c_is_one_line_and_exit_130(monkeypatch, tmp_path, capsys):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(cli.pipeline, "record", interrupted)
    assert cli.main(["reproduce", "--quick", "--out", str(tmp_path / "r")]) == 130
    assert capsys.readouterr().err.strip() == ("ifc-bench: interrupted; the old results are "
                                               "untouched")
    assert list(tmp_path.iterdir()) == []
