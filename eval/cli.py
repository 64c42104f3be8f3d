"""The ``ifc-bench`` command line: reproduce, or its steps record, fit and evaluate."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ifc import RBFFeatures

from . import pipeline
from .beyond import SECTIONS
from .beyond.robustness import n_points
from .beyond.run import run_section
from .body import Body
from .config import QUICK, Config
from .dataset import load_dataset, save_dataset
from .dictionary_file import DictionaryFileError, load_dictionary
from .files import DatasetError, write_json_atomic
from .models import load_models, save_models
from .output import OutputError, claim, staged_directory
from .paper import evaluate_messages, fit_messages
from .progress import Progress
from .report import ResultsDir, make_figures, make_videos, write_report

__all__ = ["main"]

_SECTION_COMMANDS = {name.replace("_", "-"): name for name in SECTIONS}
"""Subcommand → section name, one per experiment beyond the paper."""


class UsageError(Exception):
    """A user error on the command line: one line on stderr, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _int_in(name, low, high=None):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: expected an integer, got {text!r}") from None
        if value < low or (high is not None and value > high):
            bounds = f">= {low}" if high is None else f"in [{low}, {high}]"
            raise argparse.ArgumentTypeError(f"{name}: expected {bounds}, got {value}")
        return value
    return parse


def _noise_levels(text):
    try:
        levels = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--noise: expected comma-separated numbers, got {text!r}") from None
    bad = [v for v in levels if not (math.isfinite(v) and 0 <= v <= 0.1)]
    if bad or not levels:
        raise argparse.ArgumentTypeError(
            f"--noise: expected levels in [0, 0.1] (state units), got {text!r}")
    return levels


def _config_options(parser):
    parser.add_argument("--seed", type=_int_in("--seed", 0), default=0,
                        help="random seed (default 0); the same seed gives the same numbers")
    parser.add_argument("--quick", action="store_true",
                        help=f"a reduced run for tests and smoke checks: {QUICK}")
    parser.add_argument("--n-train", type=_int_in("--n-train", 1, 100_000), metavar="N",
                        help="training demonstrations (default 200)")
    parser.add_argument("--n-test", type=_int_in("--n-test", 1, 100_000), metavar="M",
                        help="evaluation tasks (default 100)")
    parser.add_argument("--n-steps", type=_int_in("--n-steps", 2, 100_000), metavar="T",
                        help="control steps per trajectory (default 100)")
    parser.add_argument("--n-components", type=_int_in("--n-components", 1, 25), metavar="K",
                        help="primitives the learners look for (default: the "
                             "demonstrator's K, 6 for the default dictionary)")
    parser.add_argument("--noise", type=_noise_levels, metavar="S0,S1,...",
                        help="observation noise levels, state units (default 0,0.0005,0.002)")


def _dictionary_option(parser):
    parser.add_argument("--dictionary", type=Path, metavar="PATH",
                        help="the demonstrator's dictionary, an .npy/.npz array (F, K) on "
                             "the 5×5 RBF grid (default: the six PRIMITIVES); scaled down "
                             "if its speeds exceed the actuators' range")


def _config(args, n_atoms=Config.n_components) -> Config:
    """The Config the options give; K defaults to the demonstrator's ``n_atoms``."""
    values = dict(QUICK) if args.quick else {}
    values["n_components"] = n_atoms
    for field, option in (("n_train", "n_train"), ("n_test", "n_test"), ("n_steps", "n_steps"),
                          ("n_components", "n_components"), ("noise_levels", "noise")):
        if getattr(args, option) is not None:
            values[field] = getattr(args, option)
    config = Config(seed=args.seed, **values)
    if config.n_components > config.n_train:
        if args.n_components is None:   # K is the dictionary's
            raise UsageError(f"--dictionary: {config.n_components} atoms, more than the N = "
                             f"{config.n_train} training demonstrations; expected K <= N "
                             f"(or pass --n-components)")
        raise UsageError(f"--n-components: expected K <= N = {config.n_train} "
                         f"training demonstrations, got {config.n_components}")
    return config


def _parser():
    parser = _Parser(prog="ifc-bench", description=__doc__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    p = sub.add_parser("reproduce", help="record, fit, evaluate, figures and videos: all of it")
    p.add_argument("--out", type=Path, default=Path("results"),
                   help="results directory (default ./results), replaced only when complete "
                        "and only if ifc-bench made it")
    p.add_argument("--force", action="store_true",
                   help="replace --out even if it is a file or a folder ifc-bench did not make")
    p.add_argument("--no-videos", action="store_true", help="skip the MuJoCo videos")
    _dictionary_option(p)
    _config_options(p)
    p = sub.add_parser("record", help="record the training demonstrations")
    p.add_argument("--out", type=Path, default=Path("results/demos.npz"))
    _dictionary_option(p)
    _config_options(p)
    p = sub.add_parser("fit", help="fit the learners on a dataset")
    p.add_argument("--dataset", type=Path, default=Path("results/demos.npz"))
    p.add_argument("--out", type=Path, default=Path("results/models.npz"))
    _config_options(p)
    p = sub.add_parser("evaluate", help="run the imitation protocols, write results.json")
    p.add_argument("--dataset", type=Path, default=Path("results/demos.npz"))
    p.add_argument("--models", type=Path, default=Path("results/models.npz"))
    p.add_argument("--out", type=Path, default=Path("results"))
    _config_options(p)
    for name, help_text in (("robustness", "4.2's error against noise, N and T, over seeds"),
                            ("identifiability", "constrained learners' atoms against the truth"),
                            ("model-selection", "held-out loss against K"),
                            ("online", "partial_fit on a stream against the batch learner"),
                            ("incremental", "learn a withheld primitive beside the known ones"),
                            ("regressions", "ridge, Huber and lasso for eqs. 3 and 6"),
                            ("beyond", "all the experiments beyond the paper")):
        p = sub.add_parser(name, help=help_text)
        p.add_argument("--results", type=Path, default=Path("results"),
                       help="a reproduction's directory (default ./results); its results.json "
                            "gains the section and the report the figure")
        p.add_argument("--quick", action="store_true", help="a reduced experiment, for tests")
    p = sub.add_parser("figures", help="draw the figures from a results directory")
    p.add_argument("--results", type=Path, default=Path("results"))
    p = sub.add_parser("video", help="render the MuJoCo videos from a results directory")
    p.add_argument("--results", type=Path, default=Path("results"))
    p.add_argument("--max-videos", type=_int_in("--max-videos", 1, 64), default=8)
    return parser


def _check_dataset_matches(dataset, config: Config):
    n_steps, seed = dataset.positions.shape[1] - 1, dataset.meta.get("seed")
    if (len(dataset), n_steps, seed) != (config.n_train, config.n_steps, config.seed):
        raise UsageError(
            f"--dataset: holds {len(dataset)} demonstrations of {n_steps} steps recorded with "
            f"seed {seed}, but the options ask for N={config.n_train}, T={config.n_steps}, "
            f"seed {config.seed}; pass the same options as to 'ifc-bench record'")


def _demonstrator(args, lam):
    """The --dictionary file, read and fitted to the actuators; None without the option."""
    if args.dictionary is None:
        return None
    try:
        return load_dictionary(args.dictionary, RBFFeatures(), Body.ctrl_range(), lam)
    except DictionaryFileError as exc:
        raise UsageError(f"--dictionary: {exc}") from None


def _scaling_note(demonstrator):
    """One line on stderr when the --dictionary atoms were scaled to the actuators."""
    if demonstrator is not None and demonstrator.scale != 1.0:
        print(f"ifc-bench: note: --dictionary: {demonstrator.source}'s mixtures can ask for "
              f"{demonstrator.speed_bound:.3g} m/s, beyond the actuators' range "
              f"{Body.ctrl_range()[0].tolist()} m/s; its atoms are scaled by "
              f"{demonstrator.scale:.4g} to the default dictionary's margin", file=sys.stderr)


def _pictures(out: Path, progress, figures=True, videos=True, max_videos=8):
    if figures:
        make_figures(out)
        progress("figures")
    if videos:
        made = make_videos(out, max_videos=max_videos)
        progress(f"{sum(p.suffix == '.mp4' for p in made)} videos")


def _run(args):
    if args.command in _SECTION_COMMANDS or args.command == "beyond":
        names = (list(SECTIONS) if args.command == "beyond"
                 else [_SECTION_COMMANDS[args.command]])
        progress = Progress(len(names) + 1 + n_points(args.quick) * ("robustness" in names))
        for name in names:
            run_section(name, args.results, quick=args.quick, progress=progress)
            progress(f"{name} → {args.results / SECTIONS[name].figure}")
        write_report(args.results, json.loads((args.results / "results.json").read_text()))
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
    dataset = demonstrator = None
    if args.command in ("fit", "evaluate"):
        dataset = load_dataset(args.dataset)
        config = _config(args, dataset.dictionary.shape[1])
        _check_dataset_matches(dataset, config)
    else:  # record, reproduce: the dictionary is checked before any work
        demonstrator = _demonstrator(args, Config.lam)
        config = (_config(args) if demonstrator is None
                  else _config(args, demonstrator.dictionary.shape[1]))
        _scaling_note(demonstrator)
    if args.command == "record":
        progress = Progress(1)
        claim(args.out.parent)
        dataset = pipeline.record(config, demonstrator=demonstrator)
        save_dataset(args.out, dataset)
        progress(f"recorded {len(dataset)} demonstrations → {args.out}")
    elif args.command == "fit":
        progress = Progress(fit_messages(config) + 1)
        claim(args.out.parent)
        fitted = pipeline.fit(dataset, config, progress)
        save_models(args.out, fitted, config)
        progress(f"models → {args.out}")
    elif args.command == "evaluate":
        fitted = load_models(args.models, config)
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
            dataset = pipeline.record(config, demonstrator=demonstrator)
            save_dataset(stage / "demos.npz", dataset)
            progress(f"recorded {len(dataset)} demonstrations")
            fitted = pipeline.fit(dataset, config, progress)
            save_models(stage / "models.npz", fitted, config)
            results, samples = pipeline.run_evaluation(dataset, fitted, config, progress)
            pipeline.save_samples(stage / "samples.npz", samples)
            write_json_atomic(stage / "results.json", results)
            _pictures(stage, progress, videos=not args.no_videos)
            write_report(stage, results)
        progress(f"results → {args.out}/ (results.json, report.html)")
    progress.close()


def main(argv=None):
    """Entry point of ``ifc-bench``; returns the exit code."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            raise UsageError("expected a command: reproduce, record, fit or evaluate")
        _run(args)
    except (UsageError, DatasetError, OutputError) as exc:
        print(f"ifc-bench: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
