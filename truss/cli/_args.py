"""Argument parsing helpers: one-line errors and typed, range-checked options."""

from __future__ import annotations

import argparse
import json
import re
import sys

from .. import validation as v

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


# Option groups shared by the truss commands (one definition, one help text, one range check).


def add_truss_parameters(p) -> None:
    """``--beta``, ``--l0c`` (dimensionless) and ``--t-osc`` (natural time units)."""
    p.add_argument("--beta", type=positive("--beta"), default=0.110, help="beta (default 0.110)")
    p.add_argument("--l0c", type=positive("--l0c"), default=0.655, help="L0C (default 0.655)")
    p.add_argument(
        "--t-osc",
        type=positive("--t-osc"),
        default=9.477,
        help="the time unit t_osc in natural time units (default 9.477)",
    )


def add_start_options(p, *, protocol: str = "rest") -> None:
    """``--mu0``, ``--protocol`` and ``--t-ramp`` of an unloading experiment."""
    p.add_argument(
        "--mu0",
        type=finite("--mu0"),
        default=0.35,
        help="initial end-shortening, > mu_c (default 0.35)",
    )
    note = " (no start-up oscillation)" if protocol == "slow-manifold" else ""
    p.add_argument(
        "--protocol",
        choices=("rest", "slow-manifold", "ramp"),
        default=protocol,
        help=f"start protocol (default {protocol}{note})",
    )
    p.add_argument(
        "--t-ramp",
        type=positive("--t-ramp"),
        default=1.0,
        help="ramp duration for --protocol ramp, in --time-unit (default 1)",
    )


def add_model_options(p) -> None:
    """``--model``, ``--alpha`` (radians, exact model) and ``--window`` of max |ψ_A|."""
    p.add_argument(
        "--model",
        choices=("linear", "quartic", "exact"),
        default="linear",
        help="model level (default linear: the paper's dyn1B/dyn2B)",
    )
    p.add_argument(
        "--alpha",
        type=in_range("--alpha", 0, 1, lo_open=True, hi_open=True),
        default=None,
        help="clamp angle alpha in radians (exact model only)",
    )
    p.add_argument(
        "--window",
        choices=("to-snap", "through-snap"),
        default="through-snap",
        help="window of max |psi_A| (default through-snap: t_snap + one t_osc)",
    )


def add_tolerances(p) -> None:
    """``--rtol`` and ``--atol`` of the integrators (SciPy's error norm, both paths)."""
    p.add_argument(
        "--rtol",
        type=in_range("--rtol", 1e-14, 1e-2),
        default=1e-10,
        help="relative tolerance of DOP853, in [1e-14, 1e-2] (default 1e-10)",
    )
    p.add_argument(
        "--atol",
        type=in_range("--atol", 0, 1e-2, lo_open=True),
        default=1e-12,
        help="absolute tolerance, in (0, 1e-2] (default 1e-12)",
    )


def add_time_unit(p, applies_to: str) -> None:
    """``--time-unit``: ``t_osc`` (the paper's t̃ = t̂/t_osc) or ``natural`` (t̂ = α√(k/m)·t)."""
    p.add_argument(
        "--time-unit",
        choices=("t_osc", "natural"),
        default="t_osc",
        help=f"unit of {applies_to} (default t_osc)",
    )
