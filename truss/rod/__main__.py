"""``python -m truss.rod validity [PATH]``: regenerate the shipped validity map.

Writes ``truss/rod/validity.json`` (or PATH): the calibrated truss-versus-rod rows of
:func:`truss.rod.validity_map` on the grid below, with the calibration, the settings and the
provenance (command, date, git commit, versions). Takes a few minutes on one core.
"""

from __future__ import annotations

import sys

from ._validity_file import DEFAULT_PATH, write_validity


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] != "validity" or len(argv) > 2:
        print("usage: python -m truss.rod validity [PATH]", file=sys.stderr)
        return 2
    path = argv[1] if len(argv) == 2 else DEFAULT_PATH
    out = write_validity(path)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
