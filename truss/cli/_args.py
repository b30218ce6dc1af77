"""Argument parsing helpers: one-line errors, typed and range-checked values, shared options.

Every value is checked when the command line is parsed, before anything is computed: a bad one
is one line ``vmtruss COMMAND: error: --option must be ... (got ...)`` and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import re
import tomllib

from .. import validation as v

__all__ = [
    "ArgumentParser",
    "UserError",
    "typed",
    "finite",
    "positive",
    "nonnegative",
    "in_range",
    "int_in_range",
    "beta_type",
    "l0c_type",
    "comma_list",
    "add_json",
    "add_experiment_file",
    "read_experiment_file",
    "renamed",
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
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())}\n")


def typed(check, name: str, *extra):
    """argparse ``type=`` from a :mod:`truss.validation` check ``check(name, value, *extra)``.

    The command-line text is passed as :class:`~truss.validation.NumberText`, which the checks
    read as a number; their error, naming ``name``, becomes argparse's one-line error.
    """

    def convert(text: str):
        try:
            return check(name, v.NumberText(text), *extra)
        except v.ParameterError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = name  # argparse uses this in "invalid <name> value" messages
    return convert


def finite(name: str):
    """argparse ``type=`` for a finite float; errors name ``name``."""
    return typed(v.as_finite, name)


def positive(name: str):
    """argparse ``type=`` for a finite float > 0; errors name ``name``."""
    return typed(v.as_positive, name)


def nonnegative(name: str):
    """argparse ``type=`` for a finite float >= 0; errors name ``name``."""
    return typed(v.as_nonnegative, name)


def in_range(name: str, lo=None, hi=None, *, lo_open=False, hi_open=False):
    """argparse ``type=`` for a finite float inside an interval; errors name it."""

    def check(n, text):
        return v.as_in_range(n, text, lo, hi, lo_open=lo_open, hi_open=hi_open)

    return typed(check, name)


def int_in_range(name: str, lo=None, hi=None):
    """argparse ``type=`` for an integer in ``[lo, hi]``; errors name ``name``."""
    return typed(v.as_int_in_range, name, lo, hi)


def beta_type(name: str = "--beta"):
    """argparse ``type=`` for β in [1e-3, 1] (:data:`truss.validation.BETA_RANGE`)."""
    return typed(v.as_beta, name)


def l0c_type(name: str = "--l0c"):
    """argparse ``type=`` for L0C in [0.05, 4] (:data:`truss.validation.L0C_RANGE`)."""
    return typed(v.as_l0c, name)


def comma_list(name: str, allowed, *, what: str = "names"):
    """argparse ``type=`` for a comma-separated list of distinct ``allowed`` strings.

    An empty list, an empty item (``"a,,b"``, ``","``), an unknown or a repeated name is refused
    with one line naming ``name`` and the allowed values.
    """
    allowed = tuple(allowed)

    def convert(text: str) -> list[str]:
        items = [s.strip() for s in text.split(",")]
        bad = [s for s in items if s not in allowed]
        if bad or len(set(items)) != len(items):
            why = "repeats a name" if not bad else f"got {text!r}"
            raise argparse.ArgumentTypeError(
                f"{name} must be a comma-separated list of distinct {what} among "
                f"{', '.join(allowed)} ({why})"
            )
        return items

    convert.__name__ = name
    return convert


def add_json(p, help: str = "print one JSON object") -> None:
    """``--json``: the command's result as JSON on stdout (anything else goes to stderr)."""
    p.add_argument("--json", action="store_true", help=help)


def add_experiment_file(p) -> None:
    """``--experiment FILE``: the fields of a :class:`truss.Experiment` (JSON or TOML)."""
    p.add_argument(
        "--experiment",
        metavar="FILE",
        default=None,
        help="read the experiment from FILE (a JSON object or a TOML table of truss.Experiment "
        "fields, e.g. the 'experiment' of a --json output); options given on the command line "
        "replace its fields",
    )


def read_experiment_file(path) -> dict:
    """The fields of an experiment file (JSON object or TOML table); errors name the file."""
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise UserError(f"--experiment: cannot read {path} ({exc.strerror or exc})") from None
    try:
        data = tomllib.loads(text) if path.suffix == ".toml" else json.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        kind = "TOML" if path.suffix == ".toml" else "JSON"
        raise UserError(f"--experiment: {path} is not valid {kind} ({exc})") from None
    if isinstance(data, dict) and isinstance(data.get("experiment"), dict):
        data = data["experiment"]  # the --json output of a command
    if not isinstance(data, dict):
        raise UserError(f"--experiment: {path} must hold one object of experiment fields")
    if isinstance(data.get("window"), list):
        data["window"] = tuple(data["window"])
    return data


def renamed(exc: v.ParameterError, names: dict) -> v.ParameterError:
    """``exc`` with the parameter it names at its start replaced by its option: with
    ``{"rate": "--rates"}``, ``rate (per t_osc) must be ...`` becomes ``--rates (per t_osc) must
    be ...``. Unchanged if it starts with none of ``names``."""
    msg = str(exc)
    for name, option in names.items():
        if re.match(rf"{re.escape(name)}\b(?![_-])", msg):
            return v.ParameterError(option + msg[len(name) :])
    return v.ParameterError(msg)
