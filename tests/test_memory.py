"""A run that cannot fit in memory is refused before it starts, in one line; the default is not."""

from ifc_bench.eval import cli
from ifc_bench.eval.config import QUICK, Config
from ifc_bench.eval.memory import (BASE, available_bytes, estimate_bytes, format_bytes,
                                   memory_refusal)


def test_the_estimate_grows_with_every_size():
    small = estimate_bytes(Config())
    assert BASE < small
    for field in ("n_train", "n_test", "n_steps"):
        bigger = Config(**{field: 2 * getattr(Config(), field)})
        assert estimate_bytes(bigger) > small, field


def test_the_default_and_the_quick_runs_are_accepted_here():
    available = available_bytes()
    assert available is not None and available > 0
    assert estimate_bytes(Config()) < 2**30       # measured: under 1 GB (eval.memory)
    assert memory_refusal(Config()) is None
    assert memory_refusal(Config(**QUICK)) is None


def test_the_refusal_names_the_options_the_estimate_and_what_is_available():
    message = memory_refusal(Config(n_train=1000, n_steps=1000), available=2**30)
    assert message.startswith("--n-train 1000 --n-steps 1000 --n-test 100: the run needs about ")
    assert format_bytes(estimate_bytes(Config(n_train=1000, n_steps=1000))) in message
    assert "and 1 GB is available" in message


def test_a_run_no_machine_can_hold_is_refused_before_any_work(tmp_path, capsys):
    out = tmp_path / "results"
    argv = ["reproduce", "--n-train", "100000", "--n-steps", "100000", "--n-test", "100000",
            "--no-videos", "--out", str(out)]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "--n-train 100000 --n-steps 100000 --n-test 100000: the run needs about " in err
    assert " TB of memory" in err and "is available" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []
    assert cli.main(["record", "--n-train", "100000", "--n-steps", "100000",
                     "--out", str(tmp_path / "demos.npz")]) == 2
    assert "of memory" in capsys.readouterr().err and list(tmp_path.iterdir()) == []
