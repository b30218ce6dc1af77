"""The ``vmtruss`` command line.

Each sub-command lives in its own private module ``truss.cli._<name>`` exposing
``register(subparsers)``; registration imports nothing heavy, so ``vmtruss --help`` is fast.
The options of the unloading experiment are declared once, by the fields of
:class:`truss.Experiment` (:mod:`truss.cli._options`); every value is checked when the command
line is parsed or, for what needs the whole command line (a sweep's grid, output paths), before
anything is computed.

No command shows a traceback unless ``--debug`` is given (before or after the sub-command):

* user errors (:class:`truss.ParameterError`, :class:`truss.cli.UserError`) and integrations
  that cannot finish (:class:`RuntimeError`, e.g. no snap in the window) print one line
  ``vmtruss COMMAND: error: ...`` to stderr and exit with status 2;
* a result that cannot be written (a non-finite number in JSON output) prints one line naming
  the key and exits with status 1;
* any other exception is an internal error: one line
  ``vmtruss COMMAND: internal error: <Type>: <message> (rerun with --debug for the traceback)``
  and status 1; ``--debug`` re-raises it with the full traceback;
* a closed output pipe (``vmtruss derive --json | head -5``) ends quietly with status 141
  (128 + SIGPIPE, like other command-line tools); Ctrl-C ends with status 130.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import json
import math
import os
import signal
import sys
import threading

from .._version import __version__
from ..processes import end_child_processes
from ..validation import ParameterError
from ._args import ArgumentParser, UserError

__all__ = ["main", "build_parser", "UserError", "OutputError", "print_json", "check_finite"]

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
    "bench",
)

#: Exit status of a command whose output pipe was closed (128 + SIGPIPE).
EXIT_BROKEN_PIPE = 141

_DEBUG_HELP = "show the full traceback of an error (for bug reports)"


class OutputError(Exception):
    """A result that cannot be written as requested (e.g. a non-finite number in JSON)."""


def _non_finite(obj, path: str = ""):
    """The ``(path, value)`` of the first non-finite float in ``obj``, or None."""
    if isinstance(obj, float):
        return None if math.isfinite(obj) else (path or "<top level>", obj)
    if isinstance(obj, dict):
        for key, value in obj.items():
            found = _non_finite(value, f"{path}.{key}" if path else str(key))
            if found is not None:
                return found
    elif isinstance(obj, (list, tuple)):
        for i, value in enumerate(obj):
            found = _non_finite(value, f"{path}[{i}]")
            if found is not None:
                return found
    return None


def check_finite(obj):
    """Return ``obj`` if it holds only finite numbers; raise :class:`OutputError` naming the
    first non-finite one (as ``key.sub[i]``) otherwise."""
    found = _non_finite(obj)
    if found is not None:
        key, value = found
        raise OutputError(f"the result {key} is {value!r}, which JSON cannot represent")
    return obj


def print_json(obj) -> None:
    """Print ``obj`` as JSON after checking that every number in it is finite (NaN and inf are
    never valid output; the check runs before anything is written)."""
    check_finite(obj)
    text = json.dumps(obj, indent=2, sort_keys=False, allow_nan=False)
    sys.stdout.write(text + "\n")


def build_parser() -> ArgumentParser:
    """The ``vmtruss`` argument parser with every sub-command registered (the documentation's
    CLI reference is generated from it)."""
    parser = ArgumentParser(
        prog="vmtruss",
        description="Snap-through of an imperfectly clamped arch: the double-mass von Mises "
        "truss, its asymptotics and a discrete-elastic-rod check.",
        epilog="Errors are one line on stderr (status 2 for bad input, 1 for an internal "
        "error); --debug, before or after COMMAND, shows the traceback instead.",
    )
    parser.add_argument("--version", action="version", version=f"vmtruss {__version__}")
    parser.add_argument("--debug", action="store_true", default=False, help=_DEBUG_HELP)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    for name in _COMMANDS:
        importlib.import_module(f"._{name}", __name__).register(sub)
    for p in sub.choices.values():
        # Also accepted after the sub-command; SUPPRESS keeps a top-level --debug in force.
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=_DEBUG_HELP)
    return parser


def _is_broken_pipe(exc: BaseException) -> bool:
    return isinstance(exc, BrokenPipeError) or (
        isinstance(exc, OSError) and exc.errno == errno.EPIPE
    )


def _quiet_stdout() -> None:
    """Point stdout at devnull so the interpreter's final flush cannot fail again (the Python
    documentation's recipe for SIGPIPE, see the ``signal`` module)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


def _error(command: str, message: str) -> None:
    try:
        print(f"vmtruss {command}: {message}", file=sys.stderr)
    except (OSError, ValueError):
        pass


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


def _wants_debug(argv) -> bool:
    return "--debug" in (sys.argv[1:] if argv is None else argv)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``vmtruss`` console script; returns the exit status.

    Whatever the outcome, the pools and clusters the command started are closed, and their
    processes waited for, before it returns. Called as the program (``argv`` None), it then
    waits for the remaining helper processes (:func:`truss.processes.end_child_processes`), and
    a Ctrl-C that comes once the command has finished is ignored: the status is the command's.
    """
    try:
        return _main(argv)
    finally:
        if argv is None and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            end_child_processes()


def _main(argv) -> int:
    command = "(startup)"
    debug = _wants_debug(argv)
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        debug = bool(getattr(args, "debug", False))
        if getattr(args, "func", None) is None:
            parser.print_help(sys.stderr)
            return 2
        command = args.command
        try:
            status = args.func(args)
            sys.stdout.flush()  # a closed pipe shows here, inside the handlers below
        except (ParameterError, UserError) as exc:
            if debug:
                raise
            _error(command, f"error: {exc}")
            return 2
        except OutputError as exc:
            if debug:
                raise
            _error(command, f"error: {exc}")
            return 1
    except KeyboardInterrupt:
        _error(command, "interrupted")
        return 130
    except SystemExit:
        raise
    except BaseException as exc:
        if _is_broken_pipe(exc):
            _quiet_stdout()
            return EXIT_BROKEN_PIPE
        if debug or not isinstance(exc, Exception):
            raise
        if isinstance(exc, RuntimeError) and not isinstance(
            exc, (NotImplementedError, RecursionError)
        ):
            # an integration or solve that cannot finish (no snap, no convergence): bad input
            _error(command, f"error: {_one_line(exc)}")
            return 2
        _error(
            command,
            f"internal error: {type(exc).__name__}: {_one_line(exc)} "
            "(rerun with --debug for the traceback)",
        )
        return 1
    return 0 if status is None else int(status)
