"""The parsers of the command line's option values: each names its option, what it saw and
what it expected (argparse turns their errors into one line and exit code 2)."""

from __future__ import annotations

import argparse
import math

from ifc_bench.envs.bodies import BODIES

from .schema import CONFIG_FIELDS, NOISE_LEVEL, NOISE_RATIO

__all__ = ["int_in", "field_int", "numbers", "noise_levels", "noise_ratios", "field_ints",
           "seed_list", "SCHEMES", "scheduler_address", "body_name", "body_names"]


def int_in(name, low, high=None):
    """The parser of option ``name``: an int in [low, high] (no upper bound if None)."""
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


def field_int(name, field):
    """The parser of option ``name``: an int in Config ``field``'s range (``schema``)."""
    return int_in(name, CONFIG_FIELDS[field].low, CONFIG_FIELDS[field].high)


def numbers(option, rule, name, unit="", distinct=False):
    """A parser of comma-separated numbers in ``rule``'s range, called ``name`` (in ``unit``)
    in its errors; no repeats if ``distinct``."""
    def parse(text):
        try:
            values = tuple(float(part) for part in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{option}: expected comma-separated numbers, got {text!r}") from None
        if not all(math.isfinite(v) and rule.low <= v <= rule.high for v in values):
            raise argparse.ArgumentTypeError(
                f"{option}: expected {name} in [{rule.low:g}, {rule.high:g}]{unit}, "
                f"got {text!r}")
        if distinct and len(set(values)) != len(values):
            raise argparse.ArgumentTypeError(
                f"{option}: expected distinct {name}, got {text!r}")
        return values
    return parse


noise_levels = numbers("--noise", NOISE_LEVEL, "levels", " (state units)")
noise_ratios = numbers("--position-noise", NOISE_RATIO, "ratios", distinct=True)


def field_ints(name, field):
    """The parser of a comma-separated list of ints, each in Config ``field``'s range."""
    one = field_int(name, field)
    return lambda text: tuple(one(part) for part in text.split(","))


def seed_list(text):
    """'0-9', '0,3,5' or '0-4,7' → the seeds, in order, each once."""
    one, seeds = field_int("--seeds", "seed"), []
    for part in text.split(","):
        low, dash, high = part.partition("-")
        if dash and not low:            # '-3': a negative seed, not a range
            raise argparse.ArgumentTypeError(f"--seeds: expected seeds >= 0 or ranges "
                                             f"FIRST-LAST, got {part!r}")
        values = range(one(low), one(high) + 1) if dash else [one(low)]
        if dash and not len(values):
            raise argparse.ArgumentTypeError(f"--seeds: expected a range FIRST-LAST with FIRST "
                                             f"<= LAST, got {part!r}")
        seeds += [v for v in values if v not in seeds]
    return tuple(seeds)


SCHEMES = ("tcp", "tls", "ucx", "ws", "wss")
"""The dask transports a scheduler's address may name."""


def scheduler_address(text):
    """'tcp://HOST:PORT' (or another of ``SCHEMES``): checked for form, not reached yet."""
    scheme, sep, rest = text.partition("://")
    host, colon, port = rest.rpartition(":")
    if not (sep and scheme in SCHEMES and colon and host and not any(c.isspace() for c in text)
            and port.isascii() and port.isdigit() and 1 <= int(port) <= 65535):
        raise argparse.ArgumentTypeError(
            f"--scheduler: expected a dask scheduler's address SCHEME://HOST:PORT, SCHEME one "
            f"of {', '.join(SCHEMES)}, PORT in [1, 65535], got {text!r}")
    return text


def body_name(text):
    if text not in BODIES:
        raise argparse.ArgumentTypeError(f"--body: expected one of {', '.join(sorted(BODIES))}, "
                                         f"got {text!r}")
    return text


def body_names(text):
    """'slider,arm' → the bodies, in order; each named once."""
    names = tuple(body_name(part) for part in text.split(","))
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"--body: expected distinct bodies, got {text!r}")
    return names
