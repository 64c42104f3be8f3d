"""Shared test setup: ``import ifc_bench.envs`` first (it picks MUJOCO_GL before anything imports
MuJoCo), the installed command, and one quick reproduction for the file checks."""

import os
import subprocess
import sys
from pathlib import Path

from ifc_bench import envs  # noqa: F401 - must run before the first `import mujoco`
import pytest

# The console script pip installs beside the interpreter that runs the tests.
EXE = Path(sys.executable).with_name("ifc-bench")


def pytest_collection_modifyitems(items):
    """Every test that needs the quick reproduction is slow: the fixture alone is a run."""
    for item in items:
        if "quick_results" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)


def run(*args, timeout=600, env=None):
    """Run the installed ``ifc-bench`` console script with ``args`` (``env``: variables added
    to this process's environment): a CompletedProcess."""
    assert EXE.is_file(), f"{EXE}: no ifc-bench script; install the project with pip first"
    full_env = None if env is None else {**os.environ, **env}
    return subprocess.run([str(EXE), *args], capture_output=True, text=True, timeout=timeout,
                          env=full_env)


def assert_silent_scheduler_refused(*args):
    """Run ``ifc-bench *args --scheduler`` at a 127.0.0.1 port nothing listens on, and check
    the refusal: exit code 2, one last line naming --scheduler and the address, no traceback."""
    import socket
    with socket.socket() as free:
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    result = run(*args, "--scheduler", f"tcp://127.0.0.1:{port}", timeout=300)
    assert result.returncode == 2
    assert result.stderr.splitlines()[-1].startswith(
        f"ifc-bench: error: --scheduler: expected a dask scheduler answering at "
        f"tcp://127.0.0.1:{port}, got: ")
    assert "Traceback" not in result.stderr


def main_without(modules, argv, env=None, cwd=None, timeout=300):
    """``ifc_bench.eval.cli.main(argv)`` in a fresh interpreter where importing any of
    ``modules`` fails as if it were not installed (``env``: variables added): a
    CompletedProcess."""
    block = "".join(f"sys.modules[{name!r}] = None; " for name in modules)
    code = (f"import sys; {block}\nfrom ifc_bench.eval.cli import main\n"
            f"sys.exit(main({list(argv)!r}))\n")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout,
                          env=None if env is None else {**os.environ, **env})


@pytest.fixture(scope="session")
def quick_results(tmp_path_factory):
    """One ``ifc-bench reproduce --quick`` run (with videos), shared by the file checks."""
    out = tmp_path_factory.mktemp("quick") / "results"
    result = run("reproduce", "--quick", "--out", str(out))
    assert result.returncode == 0, result.stderr
    return out


@pytest.fixture(scope="session")
def gl():
    """Skip the test, with the full reason, when this machine has no working OpenGL backend."""
    from ifc_bench.envs.render import gl_status

    ok, message = gl_status()
    if not ok:
        pytest.skip(f"no OpenGL backend can render here: {message}")
    return message


def mixture_stats(n, noise, seed=0, t=60, position_noise=0.0):
    """n first-order demonstrations of the default dictionary's mixtures, t steps each,
    observed with noise: (features, dictionary, coefficients, DemoStats), the statistics
    under noise model r = ``position_noise`` (``ifc.demo_stats``)."""
    import numpy as np

    from ifc_bench.eval.primitives import default_dictionary, sample_mixtures
    from ifc_bench.ifc import RBFFeatures, demo_stats, first_order_rollout, mix
    rng = np.random.default_rng(seed)
    features = RBFFeatures()
    dictionary = default_dictionary(features)
    coefficients = sample_mixtures(rng, n)
    positions, mask = first_order_rollout(features, mix(dictionary, coefficients),
                                          rng.uniform(0, 1, (n, 2)), t, dt=0.02)
    seen = positions + rng.normal(0, noise, positions.shape) if noise else positions
    return features, dictionary, coefficients, demo_stats(None, features, positions=seen,
                                                          mask=mask, dt=0.02,
                                                          position_noise=position_noise)
