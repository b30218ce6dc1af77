"""``python -m truss.codegen [--check] [--root DIR] [--no-cache]``: regenerate or check."""

from __future__ import annotations

import argparse
import sys

from . import check, generate


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m truss.codegen", description=__doc__)
    parser.add_argument("--check", action="store_true", help="only check; exit 1 if stale")
    parser.add_argument("--root", default=None, help="source tree root (default: this checkout)")
    parser.add_argument("--no-cache", action="store_true", help="derive without the disk cache")
    args = parser.parse_args(argv)
    if args.check:
        stale = check(args.root, cache=not args.no_cache)
        for rel in stale:
            print(f"out of date: {rel}")
        if not stale:
            print("generated files are up to date")
        return 1 if stale else 0
    changed = generate(args.root, cache=not args.no_cache)
    for path in changed:
        print(f"wrote {path}")
    if not changed:
        print("generated files were already up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
