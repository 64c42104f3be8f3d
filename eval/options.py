"""The command line's grammar: every subcommand and option, with the checks argparse runs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .beyond import SECTIONS
from .config import QUICK, Config
from .option_values import (body_name, body_names, field_int, field_ints, int_in, noise_levels,
                            noise_ratios, scheduler_address, seed_list)
from .sweep.presets import PRESETS

__all__ = ["UsageError", "SECTION_COMMANDS", "build_parser", "check_option_order", "config_of",
           "check_dataset_matches"]

SECTION_COMMANDS = {name.replace("_", "-"): name for name in SECTIONS}
"""Subcommand → section name, one per experiment beyond the paper."""


class UsageError(Exception):
    """A user error on the command line: one line on stderr, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def parse_known_args(self, args=None, namespace=None):
        """argparse's, but '--seed=--' is refused: argparse would give the option [] unparsed."""
        for token in sys.argv[1:] if args is None else args:
            option, equals, value = str(token).partition("=")
            if equals and value == "--" and option.startswith("--"):
                self.error(f"argument {option}: expected a value, got '--'")
        return super().parse_known_args(args, namespace)

    def error(self, message):
        """argparse's message as one line naming the option once: '--n-train: expected ...'."""
        if message.startswith("argument "):
            name, _, rest = message[len("argument "):].partition(": ")
            message = f"{name}: {rest.removeprefix(name + ': ')}"
        raise UsageError(message)


def check_option_order(argv, parser):
    """UsageError for a command's option given before it ('ifc-bench --seed 5 reproduce');
    unknown options are left to argparse."""
    commands = parser.commands
    for token in argv:
        if token in commands:
            return
        if token.split("=")[0] in parser.command_options:
            raise UsageError(f"{token}: options go after the command, e.g. 'ifc-bench "
                             f"reproduce {token} ...'; expected one of {', '.join(commands)} "
                             f"first")


def config_of(args, n_atoms=Config.n_components) -> Config:
    """The Config the options give; K defaults to the demonstrator's ``n_atoms``."""
    values = dict(QUICK) if args.quick else {}
    values["n_components"] = n_atoms
    for field, option in (("n_train", "n_train"), ("n_test", "n_test"), ("n_steps", "n_steps"),
                          ("n_components", "n_components"), ("noise_levels", "noise"),
                          ("position_noise", "position_noise"), ("sparse", "sparse")):
        if getattr(args, option, None) is not None:
            values[field] = getattr(args, option)
    config = Config(seed=args.seed, **values)
    # K demonstrations to fit, and at least one held out to choose the hyperparameters; the
    # 4.1 learner and the oracle fit the demonstrator's K_demo atoms, so as many again.
    if args.n_components is not None and config.n_components >= config.n_train:
        raise UsageError(f"--n-components: expected K < N = {config.n_train} training "
                         f"demonstrations (K to fit, one at least held out for validation), "
                         f"got {config.n_components}")
    if n_atoms >= config.n_train:
        if getattr(args, "dictionary", None) is not None:
            raise UsageError(f"--dictionary: {n_atoms} atoms, not fewer than the N = "
                             f"{config.n_train} training demonstrations; expected K < N (the "
                             f"4.1 learner fits every atom from known coefficients)")
        raise UsageError(f"--n-train: expected more than the demonstrator's K = {n_atoms} "
                         f"atoms (the 4.1 learner fits every one from known coefficients, "
                         f"one demonstration at least held out), got N = {config.n_train}")
    return config


def check_dataset_matches(dataset, config: Config):
    """UsageError unless ``dataset`` holds the N, T and seed that ``config`` asks for."""
    n_steps, seed = dataset.positions.shape[1] - 1, dataset.meta.get("seed")
    if (len(dataset), n_steps, seed) != (config.n_train, config.n_steps, config.seed):
        asked = (config.n_train, config.n_steps)
        quick = (len(dataset), n_steps) == (QUICK["n_train"], QUICK["n_steps"]) != asked
        raise UsageError(
            f"--dataset: holds {len(dataset)} demonstrations of {n_steps} steps recorded with "
            f"seed {seed}, but the options ask for N={config.n_train}, T={config.n_steps}, "
            f"seed {config.seed}; pass the same options as to 'ifc-bench record'"
            + (" (--quick's sizes: add --quick)" if quick else ""))


def _sweep_options(parser):
    parser.add_argument("--out", type=Path, default=Path("sweep"),
                        help="the sweep folder (default ./sweep); an interrupted sweep's "
                             "folder is resumed, one of another grid refused")
    parser.add_argument("--preset", choices=sorted(PRESETS),
                        help="a named grid instead of the axes: robustness (noise, N and T "
                             "curves, 3 seeds; --body picks its bodies)")
    parser.add_argument("--seeds", type=seed_list, metavar="S", help="seeds, e.g. 0-9 or 0,3,5 "
                        "(default 0); each records its own demonstrations and tasks")
    parser.add_argument("--body", type=body_names, metavar="BODY,...",
                        help="bodies, one cell each: slider (default), arm, or slider,arm")
    parser.add_argument("--noise", type=noise_levels, metavar="S0,S1,...",
                        help="noise levels, one cell each (default 0,0.0005,0.002)")
    for option, field, metavar, default in (("--n-train", "n_train", "N", 200),
                                            ("--n-steps", "n_steps", "T", 100),
                                            ("--n-components", "n_components", "K", 6)):
        parser.add_argument(option, type=field_ints(option, field), metavar=f"{metavar},...",
                            help=f"values of {metavar} (default {default})")
    parser.add_argument("--n-test", type=field_int("--n-test", "n_test"), metavar="M",
                        help="evaluation tasks per cell (default 100)")
    parser.add_argument("--quick", action="store_true",
                        help="the reduced sizes of 'reproduce --quick' in every cell")
    _position_noise_option(parser, " in every cell")
    _sparse_option(parser, " in every cell")
    _cluster_options(parser, "its cells")


def _cluster_options(parser, what, otherwise=""):
    """--scheduler and --workers: where the dask workers that compute ``what`` are."""
    parser.add_argument("--scheduler", type=scheduler_address, metavar="tcp://HOST:PORT",
                        help=f"a running dask scheduler to compute {what} (default "
                             f"$DASK_SCHEDULER_ADDRESS, else a local cluster of one worker "
                             f"process per core{otherwise})")
    parser.add_argument("--workers", type=int_in("--workers", 1, 1024), metavar="W",
                        help="workers of the local cluster (default: one per core)")


def _position_noise_option(parser, where=""):
    parser.add_argument("--position-noise", type=noise_ratios, metavar="R0,R1,...",
                        help=f"noise models each cost method chooses from on validation{where}, "
                             "ratios r of differenced position noise's generalized least "
                             "squares; 0 is least squares (default 0,10,100)")


def _sparse_option(parser, where=""):
    parser.add_argument("--sparse", action="store_true",
                        help=f"the full learner also tries its sparse model on validation{where}"
                             " (at most 3 non-negative atoms a task; off by default)")


def _config_options(parser, fits=False):
    if fits:  # reproduce, fit, and evaluate, whose --models must have been fitted with them
        _position_noise_option(parser)
        _sparse_option(parser)
    parser.add_argument("--seed", type=field_int("--seed", "seed"), default=0,
                        help="random seed (default 0); the same seed gives the same numbers")
    parser.add_argument("--quick", action="store_true",
                        help=f"a reduced run for tests and smoke checks ({QUICK['n_train']} "
                             f"demonstrations of {QUICK['n_steps']} steps, {QUICK['n_test']} "
                             f"tasks)")
    parser.add_argument("--n-train", type=field_int("--n-train", "n_train"), metavar="N",
                        help="training demonstrations (default 200)")
    parser.add_argument("--n-test", type=field_int("--n-test", "n_test"), metavar="M",
                        help="evaluation tasks (default 100)")
    parser.add_argument("--n-steps", type=field_int("--n-steps", "n_steps"), metavar="T",
                        help="control steps per trajectory (default 100)")
    parser.add_argument("--n-components", type=field_int("--n-components", "n_components"),
                        metavar="K",
                        help="primitives the learners look for (default: the "
                             "demonstrator's K, 6 for the default dictionary)")
    parser.add_argument("--noise", type=noise_levels, metavar="S0,S1,...",
                        help="observation noise levels, state units (default 0,0.0005,0.002)")


def _dictionary_option(parser):
    parser.add_argument("--dictionary", type=Path, metavar="PATH",
                        help="the demonstrator's dictionary, an .npy/.npz array (F, K) on "
                             "the 5×5 RBF grid (default: the six PRIMITIVES); scaled down "
                             "if its speeds exceed the actuators' range")


def _body_option(parser):
    parser.add_argument("--body", type=body_name, default="slider", metavar="BODY",
                        help="the MuJoCo body: slider (default, ifc/Slider-v0) or arm "
                             "(ifc/Arm-v0, the tasks on its hand)")


def _dataset_option(parser):
    parser.add_argument("--dataset", type=Path, default=Path("results/demos.npz"),
                        help="the dataset 'ifc-bench record' wrote (default results/demos.npz), "
                             "or minari:NAME for a local Minari dataset 'ifc-bench export' wrote")


def _export_command(sub):
    """``export --minari NAME``: a results folder's (or --dataset's) demos.npz as Minari's."""
    p = sub.add_parser("export", help="export the demonstrations as a Minari dataset "
                                      "(needs the minari extra)")
    p.add_argument("--minari", required=True, metavar="NAME",
                   help="the Minari dataset id to write, (namespace/)name-vN, under "
                        "MINARI_DATASETS_PATH (default ~/.minari/datasets)")
    source = p.add_mutually_exclusive_group()
    source.add_argument("--results", type=Path, metavar="DIR",
                        help="a results folder whose demos.npz to export (default ./results)")
    source.add_argument("--dataset", type=Path, metavar="PATH",
                        help="a demos.npz to export (default results/demos.npz)")
    p.add_argument("--force", action="store_true",
                   help="replace a Minari dataset of that name (else refused)")


def _step_force_option(parser, what):
    parser.add_argument("--force", action="store_true",
                        help=f"write --out even over {what} in a folder ifc-bench did not make "
                             f"(else refused)")


def _results_folder_options(parser, default):
    """--out (a results folder, swapped in whole), --force and --no-videos."""
    parser.add_argument("--out", type=Path, default=Path(default),
                        help=f"results directory (default ./{default}), replaced only when "
                             f"complete and only if ifc-bench made it")
    parser.add_argument("--force", action="store_true",
                        help="replace --out even if it is a file or a folder ifc-bench did not "
                             "make")
    parser.add_argument("--no-videos", action="store_true", help="skip the MuJoCo videos")


def build_parser(version="unknown"):
    """The ``ifc-bench`` parser, all subcommands with a help line for every option."""
    parser = _Parser(prog="ifc-bench", description="Mangin & Oudeyer (2012)'s inverse "
                     "feedback control on a MuJoCo body: reproduce the paper, and more.")
    parser.add_argument("--version", action="version", version=f"ifc-bench {version}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    p = sub.add_parser("reproduce", help="record, fit, evaluate, figures and videos: all of it")
    _results_folder_options(p, "results")
    _body_option(p)
    _dictionary_option(p)
    _config_options(p, fits=True)
    p = sub.add_parser("record", help="record the training demonstrations")
    p.add_argument("--out", type=Path, default=Path("results/demos.npz"),
                   help="the dataset file to write (default results/demos.npz)")
    _step_force_option(p, "a file")
    _body_option(p)
    _dictionary_option(p)
    _config_options(p)
    p = sub.add_parser("fit", help="fit the learners on a dataset")
    _dataset_option(p)
    p.add_argument("--out", type=Path, default=Path("results/models.npz"),
                   help="the models file to write (default results/models.npz)")
    _step_force_option(p, "a file")
    _config_options(p, fits=True)
    p = sub.add_parser("evaluate", help="run the imitation protocols, write results.json")
    _dataset_option(p)
    p.add_argument("--models", type=Path, default=Path("results/models.npz"),
                   help="the models 'ifc-bench fit' wrote (default results/models.npz)")
    p.add_argument("--out", type=Path, default=Path("results"),
                   help="the folder for results.json, samples.npz and the reports "
                        "(default ./results)")
    _step_force_option(p, "files")
    _config_options(p, fits=True)
    p = sub.add_parser("lasa", help="the LASA handwriting set: real demonstrations, shared "
                                    "primitives, leave one shape out (needs the 'lasa' extra)")
    _results_folder_options(p, "results-lasa")
    p.add_argument("--seed", type=field_int("--seed", "seed"), default=0,
                   help="random seed (default 0); the same seed gives the same results.json")
    p.add_argument("--quick", action="store_true", help="four shapes, K in {2, 3}: for tests")
    _cluster_options(p, "the held-out shapes", "; without dask installed, in-process")
    _export_command(sub)
    # One subcommand per registered section (its title is the help line), then all of them.
    for name, help_text in (*((command, SECTIONS[section].title)
                              for command, section in SECTION_COMMANDS.items()),
                            ("beyond", "all the experiments beyond the paper")):
        p = sub.add_parser(name, help=help_text)
        p.add_argument("--results", type=Path, default=Path("results"),
                       help="a reproduction's directory (default ./results); its results.json "
                            "gains the section and the report the figure")
        p.add_argument("--quick", action="store_true", help="a reduced experiment, for tests")
    p = sub.add_parser("sweep", help="a grid of seeds, bodies, noise levels and sizes, each "
                       "cell a reproduction without videos, on Dask; aggregated over seeds")
    _sweep_options(p)
    for name, help_text in (("figures", "draw the figures from a results directory"),
                            ("video", "render the MuJoCo videos from a results directory")):
        p = sub.add_parser(name, help=help_text)
        p.add_argument("--results", type=Path, default=Path("results"),
                       help="a reproduction's directory (default ./results)")
    p.add_argument("--max-videos", type=int_in("--max-videos", 1, 64), default=8,
                   help="videos at most (default 8)")
    parser.commands = list(sub.choices)
    # Every subcommand's option strings (argparse lists actions only in _actions).
    parser.command_options = {option for p in sub.choices.values()
                              for action in p._actions for option in action.option_strings
                              if option not in ("-h", "--help")}
    return parser


