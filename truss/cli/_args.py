"""Argument parsing helpers: one-line errors and typed, range-checked options."""

from __future__ import annotations

import argparse
import json
import re
import sys

from .. import _validate as v

__all__ = [
    "ArgumentParser",
    "UserError",
    "finite",
    "positive",
    "nonnegative",
    "in_range",
    "int_in_range",
    "print_json",
]


class UserError(Exception):
    """An error caused by the user's input (bad file, bad combination of options)."""


class ArgumentParser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose errors are a single line on stderr."""

    def error(self, message: str):  # noqa: D401 - argparse API
        # "argument --beta: --beta must be ..." -> "--beta must be ..."
        match = re.match(r"argument ([^:]+): (.*)$", message, flags=re.S)
        if match and match.group(2).startswith(match.group(1).split("/")[0]):
            message = match.group(2)
        self.exit(2, f"{self.prog}: error: {message}\n")


def _typed(check, name: str, *extra):
    def convert(text: str):
        try:
            return check(name, text, *extra)
        except v.ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = name  # argparse uses this in "invalid <name> value" messages
    return convert


def finite(name: str):
    """argparse ``type=`` for a finite float; errors name ``name``."""
    return _typed(v.as_finite, name)


def positive(name: str):
    """argparse ``type=`` for a finite float > 0; errors name ``name``."""
    return _typed(v.as_positive, name)


def nonnegative(name: str):
    """argparse ``type=`` for a finite float >= 0; errors name ``name``."""
    return _typed(v.as_nonnegative, name)


def in_range(name: str, lo=None, hi=None, *, lo_open=False, hi_open=False):
    """argparse ``type=`` for a finite float inside an interval; errors name it."""

    def check(n, text):
        return v.as_in_range(n, text, lo, hi, lo_open=lo_open, hi_open=hi_open)

    return _typed(check, name)


def int_in_range(name: str, lo=None, hi=None):
    """argparse ``type=`` for an integer in ``[lo, hi]``; errors name ``name``."""
    return _typed(v.as_int_in_range, name, lo, hi)


def print_json(obj) -> None:
    """Print ``obj`` as JSON (NaN/inf refused: they are never valid output)."""
    json.dump(obj, sys.stdout, indent=2, sort_keys=False, allow_nan=False)
    sys.stdout.write("\n")
