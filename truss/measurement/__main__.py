"""``python -m truss.measurement refit [--quick]``: re-measure the engine's error models.

Writes ``truss/engine/data/error_models.json``: the reduction and linearisation errors of
:mod:`truss.measurement._model_errors` at the paper's truss and the work-precision rows of
:mod:`truss.measurement._workprecision` (quick set with ``--quick``), with provenance.
"""

from __future__ import annotations

import argparse
import sys

from ._refit import write_error_models


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m truss.measurement", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    refit = sub.add_parser("refit", help="re-measure the error models and work-precision data")
    refit.add_argument("--quick", action="store_true", help="the quick work-precision set")
    refit.add_argument("--out", default=None, help="output file (default: the package's)")
    args = parser.parse_args(argv)
    path = write_error_models(quick=args.quick, out=args.out, log=sys.stderr)
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
