"""The ``vmtruss`` parser for sphinx-argparse, with its help texts made safe for reST.

The help texts write absolute values as ``|dmu/dt|``, which reST would read as substitution
references; they are escaped here, on a freshly built parser, so that the page shows them as
``vmtruss --help`` does.
"""

from __future__ import annotations

import argparse


def _escape(text):
    return text.replace("|", "\\|") if isinstance(text, str) else text


def _walk(parser: argparse.ArgumentParser) -> None:
    parser.description = _escape(parser.description)
    parser.epilog = _escape(parser.epilog)
    for action in parser._actions:  # argparse has no public API to list the actions
        action.help = _escape(action.help)
        if isinstance(action, argparse._SubParsersAction):
            for choice in action._choices_actions:
                choice.help = _escape(choice.help)
            for sub in action.choices.values():
                _walk(sub)


def parser() -> argparse.ArgumentParser:
    """The parser of ``truss.cli.main``, help texts escaped for reST."""
    from truss.cli import build_parser

    p = build_parser()
    _walk(p)
    return p
