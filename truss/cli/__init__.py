"""The ``vmtruss`` command line.

Each sub-command lives in its own private module ``truss.cli._<name>`` exposing
``register(subparsers)``; registration imports nothing heavy, so ``vmtruss --help`` is fast.
User errors (:class:`truss.ParameterError`, :class:`truss.cli.UserError`) print one line to
stderr and exit with status 2; no traceback is shown for them.
"""

from __future__ import annotations

import importlib
import sys

from ._args import ArgumentParser, UserError

__all__ = ["main", "UserError"]

# Sub-command modules, in the order `vmtruss --help` lists them. A module that is not present
# (a later issue's command) is skipped.
_COMMANDS = (
    "run",
    "derive",
    "statics",
    "simulate",
    "critical_rate",
    "sweep",
    "asymptotics",
    "rod",
    "check_rod",
)


def _build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="vmtruss",
        description="Snap-through of an imperfectly clamped arch: the double-mass von Mises "
        "truss, its asymptotics and a discrete-elastic-rod check.",
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"vmtruss {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    for name in _COMMANDS:
        importlib.import_module(f"._{name}", __name__).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``vmtruss`` console script; returns the exit status."""
    from ..validation import ParameterError

    parser = _build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        status = args.func(args)
    except (ParameterError, UserError) as exc:
        print(f"vmtruss {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vmtruss {args.command}: interrupted", file=sys.stderr)
        return 130
    return 0 if status is None else int(status)
