"""ifc-bench sweep on real Dask clusters: equal to serial cells, 1 and 2 workers, faults, resume.

Every cluster here is real: a LocalCluster of worker processes, or a scheduler and workers
started as separate processes on 127.0.0.1, as on a user's cluster; none is mocked. The cells
are tiny (N = 20, T = 30, 4 test tasks) so the whole file runs in minutes.
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

from ifc_bench.eval.files import write_json_atomic  # noqa: E402
from ifc_bench.eval.output import OutputError  # noqa: E402
from ifc_bench.eval.sweep import (Cell, Grid, SweepFolder, aggregate, compute_cell,  # noqa: E402
                                  product_grid)
from ifc_bench.eval.sweep.report import report_section  # noqa: E402
from ifc_bench.eval.sweep.engine import ONE_THREAD, run_cells  # noqa: E402
from ifc_bench.eval.sweep.run import run_sweep  # noqa: E402

from conftest import EXE, assert_silent_scheduler_refused, main_without  # noqa: E402

TINY = {"n_test": 4, "n_new_starts": 1, "n_init": 1}
OPTIONS = ["--n-train", "20", "--n-steps", "30", "--n-test", "4", "--seeds", "0-1",
           "--noise", "0,0.0005"]
"""The command line of GRID (with --quick's n_new_starts = 2 replaced: see grid())."""


def grid():
    """Four tiny cells: seeds 0, 1 × σ = 0, 0.0005."""
    return product_grid((0, 1), (0.0, 0.0005), (20,), (30,), (6,), **TINY)


def cli_grid():
    """The four cells the command line's OPTIONS give (--quick's sizes but N, T, M)."""
    return product_grid((0, 1), (0.0, 0.0005), (20,), (30,), (6,), n_test=4, n_new_starts=2,
                        n_init=1)


def _wait(predicate, timeout, what):
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.2)


def _bytes(folder):
    return {p.name: p.read_bytes() for p in sorted((Path(folder) / "cells").glob("*.json"))}


def _serial(cells, tmp):
    """Each cell computed here, one after another, written as the sweep writes it: name → bytes."""
    out = {}
    for cell in cells:
        outcome = compute_cell(cell)
        assert outcome["ok"], outcome.get("traceback")
        write_json_atomic(tmp / f"{cell.key}.json", outcome["record"])
        out[f"{cell.key}.json"] = (tmp / f"{cell.key}.json").read_bytes()
    return out


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    return _serial(grid().cells, tmp_path_factory.mktemp("serial"))


@pytest.fixture(scope="module")
def serial_cli(tmp_path_factory):
    return _serial(cli_grid().cells, tmp_path_factory.mktemp("serial_cli"))


@pytest.fixture
def local_cluster():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                       env=ONE_THREAD)
    try:
        yield cluster
    finally:
        cluster.close()


@pytest.mark.slow  # Dask clusters and runs: over 5 s idle
def test_two_local_workers_give_the_serial_cells_bytes(local_cluster, serial, tmp_path):
    run, sweep = run_sweep(grid(), tmp_path / "s", scheduler=local_cluster.scheduler_address)
    assert run.n_workers == 2 and sorted(run.ran) == sorted(c.key for c in grid().cells)
    assert not run.failed
    assert _bytes(tmp_path / "s") == serial
    # two seeds per group, each value the cell's own
    group = next(g for g in sweep["groups"] if g["noise"] == 0.0005)
    full = [json.loads(serial[f"{c.key}.json"])["result"]["field_error"]["full"]
            for c in grid().cells if c.noise == 0.0005]
    assert group["seeds"] == [0, 1] and group["field_error"]["full"]["per_seed"] == full
    low, high = group["field_error"]["full"]["ci95"]
    assert low <= group["field_error"]["full"]["mean"] <= high
    assert (tmp_path / "s" / "fig_sweep.png").stat().st_size > 0
    assert "## Sweep" in (tmp_path / "s" / "report.md").read_text()


@pytest.fixture
def process_cluster(tmp_path):
    """``dask scheduler --port 0`` and two ``dask worker`` processes on 127.0.0.1, as a user
    starts them; the address is read back from the scheduler file. All stopped at the end."""
    env = {**os.environ, **ONE_THREAD, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
    file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                               "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(file)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        _wait(file.exists, 120, "the scheduler file")
        address = json.loads(file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads",
                 "1", "--no-dashboard", "--host", "127.0.0.1"], env=env,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with distributed.Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=180)
        yield address
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in reversed(procs):
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
    assert all(proc.returncode is not None for proc in procs)


@pytest.mark.slow  # Dask clusters and runs: over 5 s idle
def test_a_scheduler_and_workers_started_as_processes(process_cluster, serial_cli, tmp_path):
    out = tmp_path / "s"
    result = subprocess.run([str(EXE), "sweep", "--quick", *OPTIONS, "--out", str(out),
                             "--scheduler", process_cluster], capture_output=True, text=True,
                            timeout=900)
    assert result.returncode == 0, result.stderr
    assert "4 cells, 0 already done, 4 to run on 2 workers" in result.stderr
    assert _bytes(out) == serial_cli
    assert json.loads((out / "sweep.json").read_text())["n_completed"] == 4


@pytest.mark.slow  # measured over 5 s (README, Tests): dask's connect timeout is 20 s
def test_a_scheduler_that_does_not_answer_leaves_no_folder(tmp_path):
    out = tmp_path / "s"
    assert_silent_scheduler_refused("sweep", "--quick", *OPTIONS, "--out", str(out))
    assert not out.exists()                       # no empty sweep folder to resume


@pytest.mark.slow  # Dask clusters and runs: over 5 s idle
def test_a_killed_worker_cells_rerun_elsewhere(local_cluster, serial, tmp_path):
    folder = SweepFolder(tmp_path / "s", grid())
    killed = {}
    with distributed.Client(local_cluster) as client:
        box = {}
        thread = threading.Thread(target=lambda: box.update(run=run_cells(client, folder)))
        thread.start()
        try:
            _wait(lambda: any((tmp_path / "s" / "cells").glob("*.json")), 600,
                  "the first cell")
            busy = [w for w, keys in client.processing().items() if keys]
            assert busy, "no worker was computing a cell when the first result came"
            pids = client.run(os.getpid, workers=busy[:1])
            (address, pid), = pids.items()
            killed.update(address=address, pid=pid, cells=client.processing()[address])
            os.kill(pid, signal.SIGKILL)
        finally:
            thread.join(timeout=900)
    assert not thread.is_alive()
    with pytest.raises(ProcessLookupError):
        os.kill(killed["pid"], 0)
    run = box["run"]
    assert not run.failed and sorted(run.ran) == sorted(c.key for c in grid().cells)
    assert _bytes(tmp_path / "s") == serial


@pytest.mark.slow  # Dask clusters and runs: over 5 s idle
def test_a_killed_client_resumes_with_only_the_missing_cells(serial_cli, tmp_path):
    out = tmp_path / "s"
    command = [str(EXE), "sweep", "--quick", *OPTIONS, "--out", str(out), "--workers", "1"]
    first = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             start_new_session=True)
    try:
        _wait(lambda: any((out / "cells").glob("*.json")), 600,
              "the first cell")
    finally:
        os.killpg(first.pid, signal.SIGKILL)     # the client and its cluster's processes
        first.wait()
    before = {p.name: p.stat().st_mtime_ns for p in (out / "cells").glob("*.json")}
    assert 1 <= len(before) < 4, before
    result = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stderr
    missing = 4 - len(before)
    assert f"4 cells, {len(before)} already done, {missing} to run on 1 worker" in result.stderr
    timings = json.loads((out / "timings.json").read_text())
    assert len(timings["compute_s"]) == missing
    assert not set(timings["compute_s"]) & {name.removesuffix(".json") for name in before}
    assert {p.name: p.stat().st_mtime_ns for p in (out / "cells").glob("*.json")
            if p.name in before} == before
    assert not list((out / "cells").glob("*.tmp"))   # the killed write's temporary is gone
    # one worker's bytes are the serial cells' bytes
    assert _bytes(out) == serial_cli
    # a folder made by another grid is refused in one line, before any work
    other = subprocess.run([str(EXE), "sweep", "--quick", *OPTIONS[:-4], "--seeds", "0-2",
                            "--noise", "0,0.0005", "--out", str(out)], capture_output=True,
                           text=True, timeout=300)
    assert other.returncode == 2
    assert other.stderr.count("\n") == 1 and "another grid's sweep" in other.stderr


def test_a_cell_that_raises_is_reported_and_the_others_go_on(local_cluster, tmp_path):
    good = grid().cells[0]
    bad = Cell(seed=0, noise=0.0, n_train=8, n_steps=30, n_components=12, **TINY)  # K ≥ N
    run, sweep = run_sweep(Grid((good, bad), {"noise": 0.0, "n_train": 20, "n_steps": 30,
                                             "n_components": 6}),
                           tmp_path / "s", scheduler=local_cluster.scheduler_address)
    assert run.failed == [bad.key] and sorted(run.ran) == sorted([good.key, bad.key])
    report = json.loads((tmp_path / "s" / "failed" / f"{bad.key}.json").read_text())
    assert report["cell"] == bad.as_dict()
    assert "ValueError" in report["error"] and "Traceback" in report["traceback"]
    assert (tmp_path / "s" / "cells" / f"{good.key}.json").is_file()
    assert sweep["failed"] == [bad.key] and sweep["n_completed"] == 1


@pytest.mark.slow  # Dask clusters and runs: over 5 s idle
def test_a_body_axis_runs_each_body_and_faces_the_figure(local_cluster, tmp_path):
    cells = product_grid((0,), (0.0,), (20,), (30,), (6,), bodies=("slider", "arm"),
                         **TINY).cells
    assert [c.key for c in cells] == ["seed0-noise0.0-N20-T30-K6",
                                      "arm-seed0-noise0.0-N20-T30-K6"]
    run, sweep = run_sweep(Grid(cells, {"noise": 0.0, "n_train": 20, "n_steps": 30,
                                        "n_components": 6}),
                           tmp_path / "s", scheduler=local_cluster.scheduler_address)
    assert not run.failed and sweep["axes"]["body"] == ["arm", "slider"]
    by_body = {g["body"]: g for g in sweep["groups"]}
    assert sorted(by_body) == ["arm", "slider"]
    records = {c.body: json.loads((tmp_path / "s" / "cells" / f"{c.key}.json").read_text())
               for c in cells}
    # 4.1's servo model is exact on the slider only: the arm's inertia depends on its pose
    assert records["slider"]["result"]["exp41_test_rel_l2"] < 1e-8
    assert records["arm"]["result"]["exp41_test_rel_l2"] > 1e-5
    assert records["arm"]["cell"]["body"] == "arm"
    report = (tmp_path / "s" / "report.md").read_text()
    assert "| arm | 0 | 20 | 30 | 6 | 1 |" in report and "| slider | 0 | 20 |" in report
    from matplotlib.image import imread
    height, width = imread(tmp_path / "s" / "fig_sweep.png").shape[:2]
    assert height > width  # one row of panels per body, one panel (noise) each


@pytest.mark.slow  # Dask clusters and runs: over 5 s idle
def test_two_sweeps_on_one_scheduler_get_their_own_cells(tmp_path):
    """Two grids whose cells share a key (it omits the fixed sizes) but not n_test, swept at
    once on one shared scheduler: each folder gets its own grid's cell, not the other's."""
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                       env=ONE_THREAD)
    grids = {n: product_grid((0,), (0.0,), (20,), (30,), (6,), n_test=n, n_new_starts=1,
                             n_init=1) for n in (4, 3)}
    assert grids[4].cells[0].key == grids[3].cells[0].key
    runs = {}
    try:
        with distributed.Client(cluster) as client:
            threads = [threading.Thread(target=lambda n=n: runs.update(
                {n: run_cells(client, SweepFolder(tmp_path / f"s{n}", grids[n]))}))
                for n in grids]
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join(timeout=600)
    finally:
        cluster.close()
    for n, g in grids.items():
        assert not runs[n].failed
        record = json.loads(SweepFolder(tmp_path / f"s{n}", g).cell_path(g.cells[0].key)
                            .read_text())
        assert record["cell"]["n_test"] == n and record["config"]["n_test"] == n


def _old_folder_resumes(tmp_path, key, **fixed):
    """A sweep folder whose grid.json and cell record lack ``key`` (written before it
    existed) resumes with nothing to compute, as a grid with the ``fixed`` settings."""
    g = product_grid((0,), (0.0,), (20,), (30,), (6,), **TINY, **fixed)
    folder = SweepFolder(tmp_path / "s", g)
    record = {"schema": "ifc-bench sweep cell 1", "cell": g.cells[0].as_dict(),
              "result": {"field_error": {}}}
    old_grid = g.as_dict()
    old_grid["base"].pop(key, None)
    for entry in (record["cell"], *old_grid["cells"]):
        del entry[key]
    write_json_atomic(tmp_path / "s" / "grid.json", old_grid)
    write_json_atomic(folder.cell_path(g.cells[0].key), record)
    resumed = SweepFolder(tmp_path / "s", g)
    assert resumed.missing() == [] and list(resumed.done()) == [g.cells[0].key]


def test_a_folder_from_before_the_body_axis_resumes(tmp_path):
    """A sweep folder written before bodies were an axis (no "body" in grid.json or in the
    cells' records) is the slider's: resumed with nothing to compute."""
    _old_folder_resumes(tmp_path, "body")


def test_a_folder_from_before_the_noise_models_resumes(tmp_path):
    """A sweep folder written before ``--position-noise`` (no "position_noise" in grid.json
    or in the cells' records) ran least squares alone: resumed as that grid with nothing to
    compute. A grid with other noise models, the default included, is another grid."""
    _old_folder_resumes(tmp_path, "position_noise", position_noise=(0.0,))
    other = product_grid((0,), (0.0,), (20,), (30,), (6,), **TINY)
    with pytest.raises(OutputError, match="another grid's sweep"):
        SweepFolder(tmp_path / "s", other)


@pytest.mark.slow  # a cell's fit and evaluation: over 5 s idle
def test_a_cell_chooses_among_its_noise_models():
    """A cell with ``position_noise`` runs its Config's noise models: every cost method
    records the ratio it chose, from the cell's list; behavior cloning has none."""
    cell = Cell(seed=0, noise=0.0005, n_train=20, n_steps=30, n_components=6,
                position_noise=(0.0, 100.0), **TINY)
    assert cell.config().position_noise == (0.0, 100.0)
    outcome = compute_cell(cell)
    assert outcome["ok"], outcome.get("traceback")
    record = outcome["record"]
    assert record["cell"]["position_noise"] == [0.0, 100.0]
    assert record["config"]["position_noise"] == [0.0, 100.0]
    chosen = record["result"]["hyperparameters"]
    assert "position_noise" not in chosen["behavior_cloning"]
    assert {m: chosen[m]["position_noise"] in (0.0, 100.0) for m in chosen
            if m != "behavior_cloning"} == dict.fromkeys(
                ("flat", "flat_roughness", "from_coefficients", "full", "oracle"), True)
    grid_ = Grid((cell,), {"body": "slider", "noise": 0.0005, "n_train": 20, "n_steps": 30,
                           "n_components": 6})
    sweep = aggregate(grid_, {cell.key: record})
    assert sweep["position_noise"] == [0.0, 100.0]
    assert "chose its noise model on validation among r = 0, 100" in report_section(sweep)
    assert "noise model" not in report_section({**sweep, "position_noise": [0.0]})


def test_a_cell_names_an_unknown_body():
    with pytest.raises(ValueError, match=r"body: expected one of \['arm', 'slider'\], got 'hand'"):
        Cell(seed=0, noise=0.0, n_train=20, n_steps=30, n_components=6, body="hand")


@pytest.mark.slow  # Dask clusters and runs: over 5 s idle
def test_the_local_cluster_takes_a_free_local_http_port():
    """With port 8787 taken, the engine's LocalCluster neither warns about it nor serves
    HTTP beyond 127.0.0.1."""
    import socket
    import warnings

    from ifc_bench.eval.sweep.engine import local_cluster
    holder = socket.socket()
    try:
        holder.bind(("127.0.0.1", 8787))
    except OSError:
        pass                                   # taken already, which is the case tested
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with local_cluster(1) as cluster:
                server = cluster.scheduler.http_server     # tornado's, its sockets by fd
                port = server.port
                hosts = {sock.getsockname()[0] for sock in server._sockets.values()}
    finally:
        holder.close()
    assert not [w for w in caught if "HTTP server" in str(w.message)]
    assert port != 8787 and hosts == {"127.0.0.1"}


def test_another_grid_is_refused(tmp_path):
    SweepFolder(tmp_path / "s", grid())
    with pytest.raises(OutputError, match="another grid's sweep"):
        SweepFolder(tmp_path / "s", product_grid((0,), (0.0,), (20,), (30,), (6,), **TINY))
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match="did not make"):
        SweepFolder(tmp_path / "mine", grid())
    assert (tmp_path / "mine" / "notes.txt").read_text() == "mine"


def test_sweep_without_dask_says_how_to_install_it(tmp_path):
    result = main_without(("distributed", "dask"), ["sweep", "--out", str(tmp_path / "s")])
    assert result.returncode == 2
    assert result.stderr == ("ifc-bench: error: sweep: needs dask.distributed, which is not "
                             "installed; install it with pip install 'ifc-bench[cluster]'\n")
    assert not (tmp_path / "s").exists()


@pytest.mark.slow  # Dask clusters and runs: over 5 s idle
def test_reproduce_never_imports_dask(tmp_path):
    code = ("import sys\nfrom ifc_bench.eval.cli import main\n"
            f"rc = main(['reproduce', '--quick', '--no-videos', '--out', "
            f"{str(tmp_path / 'r')!r}])\n"
            "loaded = sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed'))\n"
            "print(loaded)\nsys.exit(rc)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=900)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


@pytest.mark.parametrize("argv, message", [
    (["--seeds", "3-1"], "--seeds: expected a range FIRST-LAST with FIRST <= LAST, got '3-1'"),
    (["--seeds=-3"], "--seeds: expected seeds >= 0 or ranges FIRST-LAST, got '-3'"),
    (["--n-train", "20,x"], "--n-train: expected an integer, got 'x'"),
    (["--n-train", "6", "--n-components", "6"], "--n-components: expected K < N for every "
     "cell (K to fit, one at least held out), got K = 6 with N = 6"),
    (["--preset", "robustness", "--seeds", "0-4"], "--preset: robustness fixes the axes; "
     "expected none of --seeds with it"),
    (["--body", "arm,arm"], "--body: expected distinct bodies, got 'arm,arm'"),
    (["--body", "slider,hand"], "--body: expected one of arm, slider, got 'hand'"),
    (["--position-noise", "0,10,0"], "--position-noise: expected distinct ratios, got '0,10,0'"),
])
def test_bad_options_are_one_line(argv, message, tmp_path):
    result = subprocess.run([str(EXE), "sweep", *argv, "--out", str(tmp_path / "s")],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 2
    assert result.stderr == f"ifc-bench: error: {message}\n"


def test_the_robustness_preset_runs_the_old_points_configs():
    """robustness is a preset: each cell's Config is the one its point ran before
    (``replace(base, seed, noise_levels, n_train, n_steps, n_components=min(K, N))``), each
    point's cells once per seed, and a point on two curves once."""
    import dataclasses

    from ifc_bench.eval.beyond.robustness import AXES, BASE, robustness_grid
    from ifc_bench.eval.config import Config

    base = Config(seed=3)
    grid = robustness_grid(base)
    expected = {}
    for axis, values in AXES.items():
        for value in values:
            point = {**BASE, axis: value}
            for seed in (3, 4, 5):
                config = dataclasses.replace(
                    base, seed=seed, noise_levels=(point["noise"],), n_train=point["n_train"],
                    n_steps=point["n_steps"], n_components=min(base.n_components,
                                                               point["n_train"]))
                expected[(seed, point["noise"], point["n_train"], point["n_steps"])] = config
    got = {(c.seed, c.noise, c.n_train, c.n_steps): c.config() for c in grid.cells}
    assert got == expected
    assert len(grid.cells) == len(expected) < 3 * sum(len(v) for v in AXES.values())
