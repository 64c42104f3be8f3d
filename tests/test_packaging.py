"""The package lives beside others: another ``envs`` on the path and a user's ``envs/`` folder
in the working directory shadow nothing of ours (everything is under ``ifc_bench``)."""

import importlib.metadata
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import EXE

README = Path(__file__).resolve().parent.parent / "README.md"
STRANGERS = ("envs", "eval", "ifc", "assets")


@pytest.fixture
def crowded(tmp_path):
    """(working folder with the user's own envs/, eval/, …, env with a foreign envs on the path)."""
    site = tmp_path / "site"           # stands in for PyPI's envs, installed in the same venv
    work = tmp_path / "work"
    for root, who in ((site, "another distribution"), (work, "the user's own folder")):
        for name in STRANGERS:
            (root / name).mkdir(parents=True)
            (root / name / "__init__.py").write_text(
                f"raise ImportError('{name} of {who} was imported')\n")
    env = {**os.environ, "PYTHONPATH": str(site)}
    return work, env


def test_the_readme_example_runs_beside_a_foreign_envs(crowded, gl):
    work, env = crowded
    code = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)[0]
    done = subprocess.run([sys.executable, "-c", code + "\nprint(obs.shape, frame.shape)"],
                          cwd=work, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[-2] == "(4,) (480, 480, 3)"
    spec = subprocess.run([sys.executable, "-c", "import gymnasium as gym; "
                           "print(gym.make('ifc_bench.envs:ifc/Slider-v0').spec.entry_point)"],
                          cwd=work, env=env, capture_output=True, text=True, timeout=300)
    assert spec.stdout.strip() == "ifc_bench.envs.make:make_slider", spec.stderr


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_the_command_runs_beside_a_foreign_envs(crowded):
    work, env = crowded
    done = subprocess.run([str(EXE), "reproduce", "--quick", "--no-videos", "--out", "results"],
                          cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert (work / "results" / "results.json").is_file()
    version = subprocess.run([sys.executable, "-m", "ifc_bench", "--version"], cwd=work,
                             env=env, capture_output=True, text=True, timeout=120)
    assert version.returncode == 0 and version.stdout.startswith("ifc-bench "), version.stderr


def test_importing_the_namespace_imports_nothing_heavy():
    code = "import sys, ifc_bench; print(ifc_bench.__version__, 'mujoco' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    version, mujoco_loaded = done.stdout.split()
    assert re.fullmatch(r"\d+\.\d+\.\d+.*", version) and mujoco_loaded == "False", done.stderr


def test_the_script_s_processes_import_only_what_their_tasks_run():
    """The processes ``ifc-bench`` spawns run its script again, without calling ``main``: the
    script's import loads no command line, and a fit process's task (``paper.fitting``) no
    experiment or plotting library. Before, each process imported all of them, 1.2 s or more
    of its start (docs/results.md, *Timings*)."""
    scripts = [e for e in importlib.metadata.entry_points(group="console_scripts")
               if e.name == "ifc-bench"]
    assert [e.value for e in scripts] == ["ifc_bench:main"]
    code = ("import sys; from ifc_bench import main; import ifc_bench.eval.paper.fitting; "
            "print(sorted(m for m in ('ifc_bench.eval.cli', 'ifc_bench.eval.paper.experiments',"
            " 'matplotlib') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "[]", done.stderr
