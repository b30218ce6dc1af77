"""CSV tables of the main job's results."""

from __future__ import annotations

import csv
import pathlib

import numpy as np

__all__ = ["write_columns", "write_records", "write_rows"]


def write_rows(path: pathlib.Path, header, rows) -> str:
    """Write a header and rows (values as ``str`` gives them); return the file name."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path.name


def write_columns(path: pathlib.Path, columns: dict) -> str:
    """Write equal-length numeric columns, named by the keys, to 12 significant digits."""
    keys = list(columns)
    cols = [np.atleast_1d(columns[k]) for k in keys]
    rows = ([f"{float(c[i]):.12g}" for c in cols] for i in range(len(cols[0])))
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        w.writerows(rows)
    return path.name


def write_records(path: pathlib.Path, records: list[dict]) -> str | None:
    """Write dicts as rows (columns: every key, first-seen order; None as empty).

    Returns the file name, or None (and writes nothing) if there are no records.
    """
    if not records:
        return None
    keys = list(dict.fromkeys(k for r in records for k in r))
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in records:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in keys})
    return path.name
