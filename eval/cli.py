"""The ``ifc-bench`` command line: reproduce, or its steps record, fit and evaluate."""

from __future__ import annotations

import sys
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from ifc_bench.envs.gl import require_rendering  # first: envs screens MUJOCO_GL before MuJoCo loads
from ifc_bench.envs.errors import RenderingUnavailableError
from ifc_bench.ifc import RBFFeatures

from . import pipeline
from .beyond import SECTIONS
from .beyond.robustness import n_points
from .beyond.run import run_section
from .blas import one_blas_thread
from .body import Body
from .config import QUICK, Config
from .dataset import load_dataset, save_dataset
from .dictionary_file import DictionaryFileError, load_dictionary
from .files import DatasetError, named_option, write_json_atomic
from .lasa.command import messages as lasa_messages
from .lasa.command import NO_DASK, lasa_engine, run_lasa
from .lasa.data import LasaUnavailableError
from .lasa.loso import HeldOutShapeFailed
from .memory import memory_refusal, picture_processes
from .minari_io import (PREFIX, MinariUnavailableError, check_dataset_id, export_minari,
                        load_demonstrations, require_minari)
from .models import load_models, save_models
from .options import (SECTION_COMMANDS, UsageError, build_parser, check_dataset_matches,
                      check_option_order, config_of)
from .output import OutputError, check_out, claim, staged_directory
from .paper import evaluate_messages, fit_messages, load_report_results
from .processes import ProcessDied, usable_cores
from .progress import Progress
from .report import ResultsDir, make_pictures, write_report
from .sweep import product_grid
from .sweep.engine import ClusterUnavailable, dask_available, needs_dask
from .sweep.grid import DEFAULT_BODY
from .sweep.presets import PRESETS
from .sweep.run import run_sweep

__all__ = ["main"]


def _demonstrator(args, lam, ctrl_range):
    """The --dictionary file, read and fitted to the actuators' ``ctrl_range``."""
    try:
        return load_dictionary(args.dictionary, RBFFeatures(), ctrl_range, lam)
    except DictionaryFileError as exc:
        raise UsageError(f"--dictionary: {exc}") from None


def _scaling_note(demonstrator, ctrl_range):
    """One line on stderr when the --dictionary atoms were scaled to the actuators."""
    if demonstrator.scale != 1.0:
        print(f"ifc-bench: note: --dictionary: {demonstrator.source}'s mixtures can ask for "
              f"{demonstrator.speed_bound:.3g} m/s, beyond the actuators' range "
              f"{ctrl_range[0].tolist()} m/s; its atoms are scaled by "
              f"{demonstrator.scale:.4g} to the default dictionary's margin", file=sys.stderr)


def _body(args, config: Config) -> Body:
    """The --body to record on, with its joint-state features on the default RBF grid."""
    return Body.named(args.body, lam=config.lam, n_steps=config.n_steps)


def _pictures(out: Path, progress, figures=True, videos=True, max_videos=8):
    """The figures and videos, in two processes where there are two cores."""
    _, made = make_pictures(out, figures=figures, videos=videos, max_videos=max_videos,
                            processes=picture_processes(usable_cores()))
    if figures:
        progress("figures")
    if videos:
        progress(f"{sum(p.suffix == '.mp4' for p in made)} videos")


def _needs_rendering(args) -> bool:
    """Whether the command renders (the videos): only these need OpenGL."""
    return args.command == "video" or (args.command in ("reproduce", "lasa") and not args.no_videos)


def _export(args):
    """``export --minari NAME``: the demos.npz of --results or --dataset as a Minari dataset."""
    require_minari()                     # before reading anything: say how to install it
    check_dataset_id(args.minari, "--minari")
    if str(args.dataset).startswith(PREFIX):
        raise UsageError(f"--dataset: export reads a demos.npz file, got {args.dataset}, "
                         f"which names a Minari dataset already")
    dataset = load_dataset(args.dataset or (args.results or Path("results")) / "demos.npz")
    if dataset.body != "slider":     # the episodes' rewards and env spec are the slider's
        raise UsageError(f"--minari: export supports the slider's demonstrations; this "
                         f"dataset was recorded on the {dataset.body}")
    progress = Progress(1)
    target = export_minari(dataset, args.minari, force=args.force)
    progress(f"exported {len(dataset)} demonstrations → Minari dataset {args.minari} ({target})")
    progress.close()


class CellsFailed(Exception):
    """Some cells of a sweep raised: named on stderr, exit code 1, the others are stored."""


def _sweep_grid(args):
    """The sweep's Grid: a preset around the options' sizes, or the product of the axes."""
    sizes = dict(QUICK) if args.quick else {}
    sizes.update({field: getattr(args, field) for field in ("n_test", "position_noise", "sparse")
                  if getattr(args, field) is not None})
    base = Config(**sizes)
    if args.preset is not None:
        given = [o for o, v in (("--seeds", args.seeds), ("--noise", args.noise),
                                ("--n-train", args.n_train), ("--n-steps", args.n_steps),
                                ("--n-components", args.n_components)) if v is not None]
        if given:
            raise UsageError(f"--preset: {args.preset} fixes the axes; expected none of "
                             f"{', '.join(given)} with it")
        return PRESETS[args.preset](base, args.quick, bodies=args.body or (DEFAULT_BODY,))
    try:
        return product_grid(args.seeds or (0,), args.noise or base.noise_levels,
                            args.n_train or (base.n_train,), args.n_steps or (base.n_steps,),
                            args.n_components or (base.n_components,),
                            bodies=args.body or (DEFAULT_BODY,), n_test=base.n_test,
                            n_new_starts=base.n_new_starts, n_init=base.n_init,
                            position_noise=base.position_noise, sparse=base.sparse)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _sweep(args):
    """``ifc-bench sweep``: the grid's missing cells on Dask, then sweep.json and the report."""
    if not dask_available():
        raise UsageError(needs_dask("sweep"))
    grid = _sweep_grid(args)
    progress = Progress(1, eta=True)

    def started(info):
        progress.total, progress.start = max(info["n_missing"], 1), time.perf_counter()
        print(f"ifc-bench: sweep: {info['n_cells']} cells, {info['n_cells'] - info['n_missing']}"
              f" already done, {info['n_missing']} to run"
              + ("" if info["n_workers"] is None else f" on {info['n_workers']} worker"
                 + "s" * (info["n_workers"] != 1))
              + f" → {args.out}", file=sys.stderr)
    run, _ = run_sweep(grid, args.out, scheduler=args.scheduler, n_workers=args.workers,
                       progress=progress, started=started)
    progress.close()
    print(f"ifc-bench: sweep → {args.out / 'sweep.json'}, {args.out / 'report.md'}",
          file=sys.stderr)
    if run is not None and run.failed:
        raise CellsFailed(f"{len(run.failed)} of {run.n_cells} cells failed: "
                          f"{', '.join(run.failed)}; their configs and tracebacks are in "
                          f"{args.out / 'failed'}/")


def _run(args):
    if args.command == "sweep":
        return _sweep(args)
    if args.command == "export":
        return _export(args)
    if _needs_rendering(args):
        require_rendering()  # before any work, not after the fits
    if args.command == "lasa":
        engine = lasa_engine(args.scheduler, args.workers)    # UsageError, before any work
        if engine is None:
            print(f"ifc-bench: note: {NO_DASK}", file=sys.stderr)
        progress = Progress(lasa_messages(args.quick))
        run_lasa(args.out, seed=args.seed, quick=args.quick, videos=not args.no_videos,
                 force=args.force, progress=progress, engine=engine)
        progress.close()
        return
    if args.command in SECTION_COMMANDS or args.command == "beyond":
        names = (list(SECTIONS) if args.command == "beyond"
                 else [SECTION_COMMANDS[args.command]])
        progress = Progress(len(names) + 1 + n_points(args.quick) * ("robustness" in names))
        for name in names:
            run_section(name, args.results, quick=args.quick, progress=progress)
            progress(f"{name} → {args.results / SECTIONS[name].figure}")
        write_report(args.results, load_report_results(args.results / "results.json")[0])
        progress(f"report → {args.results / 'report.html'}")
        progress.close()
        return
    if args.command in ("figures", "video"):
        results = ResultsDir(args.results).results
        progress = Progress(2)
        _pictures(args.results, progress, figures=args.command == "figures",
                  videos=args.command == "video",
                  max_videos=getattr(args, "max_videos", 8))
        write_report(args.results, results)
        progress(f"report → {args.results / 'report.html'}")
        progress.close()
        return
    check_out(args.command, args.out, args.force)
    dataset = demonstrator = None
    if args.command in ("fit", "evaluate"):
        dataset = load_demonstrations(args.dataset)   # demos.npz, or minari:NAME
        config = config_of(args, dataset.dictionary.shape[1])
        check_dataset_matches(dataset, config)
    else:  # record, reproduce: the dictionary is checked before any work
        if args.dictionary is None:
            config = config_of(args)
        else:
            ctrl_range = Body.ctrl_range(args.body)  # compiles the MJCF: only for --dictionary
            demonstrator = _demonstrator(args, Config.lam, ctrl_range)
            config = config_of(args, demonstrator.dictionary.shape[1])
            _scaling_note(demonstrator, ctrl_range)
    refusal = memory_refusal(config)   # before the work, not a MemoryError deep in it
    if refusal is not None:
        raise UsageError(refusal)
    if args.command == "record":
        progress = Progress(1)
        claim(args.out.parent)
        dataset = pipeline.record(config, _body(args, config), demonstrator=demonstrator)
        save_dataset(args.out, dataset)
        progress(f"recorded {len(dataset)} demonstrations → {args.out}")
    elif args.command == "fit":
        progress = Progress(fit_messages(config) + 1)
        claim(args.out.parent)
        fitted = pipeline.fit(dataset, config, progress)
        save_models(args.out, fitted, config)
        progress(f"models → {args.out}")
    elif args.command == "evaluate":
        with named_option("--models"):
            fitted = load_models(args.models, config, dataset)
        progress = Progress(evaluate_messages(config) + 1)
        claim(args.out)
        results, samples = pipeline.run_evaluation(dataset, fitted, config, progress)
        pipeline.save_samples(args.out / "samples.npz", samples)
        write_json_atomic(args.out / "results.json", results)
        write_report(args.out, results)
        progress(f"results → {args.out / 'results.json'}")
    else:  # reproduce
        # recorded, the fits, the evaluation, figures, videos, done
        progress = Progress(1 + fit_messages(config) + evaluate_messages(config) + 1
                            + (not args.no_videos) + 1)
        with staged_directory(args.out, force=args.force) as stage:
            dataset = pipeline.record(config, _body(args, config), demonstrator=demonstrator)
            save_dataset(stage / "demos.npz", dataset)
            progress(f"recorded {len(dataset)} demonstrations")
            fitted, results, samples = pipeline.fit_and_evaluate(dataset, config, progress)
            save_models(stage / "models.npz", fitted, config)
            pipeline.save_samples(stage / "samples.npz", samples)
            write_json_atomic(stage / "results.json", results)
            _pictures(stage, progress, videos=not args.no_videos)
            write_report(stage, results)
        progress(f"results → {args.out}/ (results.json, report.html)")
    progress.close()


def main(argv=None):
    """Entry point of ``ifc-bench``; returns the exit code."""
    try:
        installed = version("ifc-bench")
    except PackageNotFoundError:
        installed = "unknown (not installed)"
    parser = build_parser(installed)
    commands = parser.commands
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        check_option_order(argv, parser)
        args = parser.parse_args(argv)
        if args.command is None:
            raise UsageError(f"expected a command: one of {', '.join(commands)}")
        with one_blas_thread():  # same bytes on every core count
            _run(args)
    except (UsageError, DatasetError, OutputError, LasaUnavailableError,
            MinariUnavailableError, ClusterUnavailable) as exc:
        print(f"ifc-bench: error: {exc}", file=sys.stderr)
        return 2
    except (CellsFailed, HeldOutShapeFailed, ProcessDied) as exc:
        print(f"ifc-bench: error: {exc}", file=sys.stderr)
        return 1
    except RenderingUnavailableError as exc:
        summary = getattr(exc, "summary", " ".join(str(exc).split()))
        skip = " Or pass --no-videos." if args.command in ("reproduce", "lasa") else ""
        print(f"ifc-bench: error: {summary}{skip}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ifc-bench: interrupted; the old results are untouched", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
