"""Argument parsing helpers: one-line errors and typed, range-checked options."""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys

from .. import validation as v
from ..constants import BETA, L0C, T_OSC
from ..dynamics import PROTOCOLS, TIME_UNITS, WINDOWS
from ..statics import MODELS

__all__ = [
    "ArgumentParser",
    "UserError",
    "finite",
    "positive",
    "nonnegative",
    "in_range",
    "int_in_range",
    "beta_type",
    "l0c_type",
    "print_json",
    "add_experiment_file",
    "add_truss_parameters",
    "add_start_options",
    "add_model_options",
    "add_tolerances",
    "add_time_unit",
    "read_experiment_file",
    "experiment_from_args",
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
    # the command-line text is a number to read (NumberText), which the checks parse
    def convert(text: str):
        try:
            return check(name, v.NumberText(text), *extra)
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


def beta_type(name: str = "--beta"):
    """argparse ``type=`` for β in [1e-3, 1] (:data:`truss.validation.BETA_RANGE`)."""
    return _typed(v.as_beta, name)


def l0c_type(name: str = "--l0c"):
    """argparse ``type=`` for L0C in [0.05, 4] (:data:`truss.validation.L0C_RANGE`)."""
    return _typed(v.as_l0c, name)


def print_json(obj) -> None:
    """Print ``obj`` as JSON (NaN/inf refused: they are never valid output)."""
    json.dump(obj, sys.stdout, indent=2, sort_keys=False, allow_nan=False)
    sys.stdout.write("\n")


# Option groups shared by the truss commands (one definition, one help text, one range check).
# Options that are fields of truss.Experiment default to None: the experiment's value is then
# taken from --experiment FILE, the command's own default, or the Experiment's default, in this
# order (experiment_from_args).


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


def add_truss_parameters(p, *, experiment: bool = True) -> None:
    """``--beta``, ``--l0c`` (dimensionless) and ``--t-osc`` (natural time units).

    With ``experiment=False`` (a command without an experiment) the defaults are the paper's
    values themselves; otherwise None (see :func:`experiment_from_args`).
    """
    beta, l0c, t_osc = (None, None, None) if experiment else (BETA, L0C, T_OSC)
    p.add_argument(
        "--beta", type=beta_type(), default=beta, help=f"beta, in [0.001, 1] (default {BETA})"
    )
    p.add_argument("--l0c", type=l0c_type(), default=l0c, help=f"L0C, in [0.05, 4] (default {L0C})")
    lo, hi = v.T_OSC_RANGE
    p.add_argument(
        "--t-osc",
        type=_typed(v.as_positive_in_range, "--t-osc", lo, hi),
        default=t_osc,
        help=f"the time unit t_osc in natural time units, in [{lo:g}, {hi:g}] (default {T_OSC})",
    )


def add_start_options(p, *, protocol: str = "rest") -> None:
    """``--mu0``, ``--protocol`` and ``--t-ramp`` of an unloading experiment."""
    p.add_argument(
        "--mu0",
        type=in_range("--mu0", None, v.MU0_MAX),
        default=None,
        help=f"initial end-shortening, > mu_c and <= {v.MU0_MAX:g} (default 0.35)",
    )
    note = {
        "slow-manifold": " (no start-up oscillation to first order in the rate)",
        "adiabatic": " (the protocol-free start: no start-up oscillation)",
    }.get(protocol, "")
    p.add_argument(
        "--protocol",
        choices=PROTOCOLS,
        default=None,
        help=f"start protocol (default {protocol}{note})",
    )
    p.add_argument(
        "--t-ramp",
        type=positive("--t-ramp"),
        default=None,
        help="ramp duration for --protocol ramp, in --time-unit (default 1)",
    )


def add_model_options(p) -> None:
    """``--model``, ``--alpha`` (radians, exact model) and ``--window`` of max |ψ_A|."""
    p.add_argument(
        "--model",
        choices=MODELS,
        default=None,
        help="model level (default linear: the paper's dyn1B/dyn2B)",
    )
    p.add_argument(
        "--alpha",
        type=in_range("--alpha", v.ALPHA_MIN, 1, hi_open=True),
        default=None,
        help=f"clamp angle alpha in radians, in [{v.ALPHA_MIN:g}, 1) (exact model only)",
    )
    p.add_argument(
        "--window",
        choices=WINDOWS,
        default=None,
        help="window of max |psi_A| (default first-stroke: to the first maximum of psi_S after "
        "the snap, the end of the snap stroke; unstable-region: to mu = b1/b2, after which f > 0; "
        "to-zero: to mu = 0; to-snap; through-snap: to t_snap + one t_osc)",
    )


def add_tolerances(p, *, rtol: float = 1e-10, atol: float = 1e-12) -> None:
    """``--rtol`` and ``--atol`` of the integrators (SciPy's error norm, both paths)."""
    p.add_argument(
        "--rtol",
        type=in_range("--rtol", 1e-14, 1e-2),
        default=None,
        help=f"relative tolerance of DOP853, in [1e-14, 1e-2] (default {rtol:g})",
    )
    p.add_argument(
        "--atol",
        type=in_range("--atol", v.ATOL_MIN, 1e-2),
        default=None,
        help=f"absolute tolerance, in [{v.ATOL_MIN:g}, 1e-2] (default {atol:g})",
    )


def add_time_unit(p, applies_to: str) -> None:
    """``--time-unit``: ``t_osc`` (the paper's t̃ = t̂/t_osc) or ``natural`` (t̂ = α√(k/m)·t)."""
    p.add_argument(
        "--time-unit",
        choices=TIME_UNITS,
        default=None,
        help=f"unit of {applies_to} (default t_osc)",
    )


def read_experiment_file(path) -> dict:
    """The fields of an experiment file (JSON object or TOML table); errors name the file."""
    import pathlib
    import tomllib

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


def experiment_from_args(args, defaults: dict | None = None, *, skip=(), **fixed):
    """The :class:`truss.Experiment` of a command: ``--experiment FILE``, then the command's
    ``defaults``, then every experiment option given on the command line (except those named
    in ``skip``, e.g. the axes of a sweep), then ``fixed``."""
    from ..dynamics import Experiment, as_experiment

    fields = {f.name for f in dataclasses.fields(Experiment)}
    given = {k: v for k, v in vars(args).items() if k in fields and k not in skip and v is not None}
    path = getattr(args, "experiment", None)
    if path is not None:
        base = read_experiment_file(path)
        unknown = sorted(set(base) - fields)
        if unknown:
            raise UserError(
                f"--experiment: unknown field(s) {', '.join(unknown)} in {path} "
                f"(allowed: {', '.join(sorted(fields))})"
            )
        return _named_as_options(as_experiment, {**base, **given, **fixed}, None, given)
    return _named_as_options(as_experiment, {**given, **fixed}, defaults, given)


def _named_as_options(build, fields: dict, defaults, given: dict):
    """``build(None, fields, defaults)``, with an error about a field the command line gave
    naming its option (``rate ...`` becomes ``--rate ...``), as the user wrote it."""
    try:
        return build(None, fields, defaults)
    except v.ParameterError as exc:
        msg = str(exc)
        for name in given:
            if re.match(rf"{name}\b(?![_-])", msg):
                msg = "--" + name.replace("_", "-") + msg[len(name) :]
                break
        raise v.ParameterError(msg) from None
