"""The arrays and attributes of a sweep's store, shared by the zarr store and the in-memory one.

* coordinates (their values known from the definition);
* the grid arrays: every variable of the sweep's family, ``status`` (int8 per point: 0 not
  computed, 1 computed, 2 failed) and ``error_message`` (``""`` unless the point failed),
  one chunk per block; a block's checksum covers exactly these;
* bookkeeping over the block grid: ``block_done`` (int8: 1 once the block is written) and
  ``block_checksum`` (SHA-256 of the block's grid arrays, :func:`block_digest`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field

import numpy as np

from ..files import provenance
from ._blocks import block_grid
from ._definition import SweepDefinition
from ._tasks import family

__all__ = [
    "ArraySpec",
    "FORMAT",
    "STATUS",
    "BOOKKEEPING",
    "LIBRARIES",
    "coordinates",
    "grid_arrays",
    "bookkeeping",
    "store_attrs",
    "blank",
    "block_digest",
    "digest_update",
    "json_round_trip",
]

#: Values of the ``status`` variable.
STATUS = {"pending": 0, "done": 1, "failed": 2}
#: The store's format (2: blocks carry checksums).
FORMAT = "vmtruss-sweep-2"
#: Arrays over the block grid, not part of the sweep's dataset.
BOOKKEEPING = ("block_done", "block_checksum")
#: Libraries whose versions a store's provenance records.
LIBRARIES = ("xarray", "zarr", "filelock", "tqdm", "sympy")


@dataclass(frozen=True)
class ArraySpec:
    """One array of a store: name, dimensions, dtype (``str`` for text), fill value, attributes,
    the values of a coordinate and the chunk shape of a chunked one."""

    name: str
    dims: tuple[str, ...]
    dtype: object
    fill: object
    attrs: dict = field(default_factory=dict)
    values: np.ndarray | None = None
    shape: tuple[int, ...] = ()
    chunks: tuple[int, ...] | None = None


def blank(dtype):
    """The fill value of a not-yet-computed point: NaN, 0 or False (``""`` for text)."""
    if dtype is str:
        return ""
    dtype = np.dtype(dtype)
    if dtype.kind == "b":
        return False
    if dtype.kind in "iu":
        return 0
    return np.nan


def coordinates(d: SweepDefinition) -> list[ArraySpec]:
    """The coordinate arrays of ``d`` with their values."""
    out = []
    for name, (cdims, values, attrs) in family(d).coords(d).items():
        cdims = (cdims,) if isinstance(cdims, str) else tuple(cdims)
        values = np.asarray(values)
        out.append(
            ArraySpec(name, cdims, values.dtype, None, dict(attrs), values, values.shape, None)
        )
    return out


def grid_arrays(d: SweepDefinition, bshape) -> list[ArraySpec]:
    """The arrays over the grid (variables, ``status``, ``error_message``), in storage order."""
    chunks = tuple(int(b) for b in bshape)
    out = [
        ArraySpec(name, d.dims, np.dtype(dtype), blank(dtype), dict(attrs), None, d.shape, chunks)
        for name, (dtype, attrs) in family(d).variables(d).items()
    ]
    status_attrs = {"units": "1", "long_name": "0 not computed, 1 computed, 2 failed"}
    message_attrs = {"long_name": "error message of a failed point ('' otherwise)"}
    out.append(
        ArraySpec("status", d.dims, np.dtype(np.int8), 0, status_attrs, None, d.shape, chunks)
    )
    out.append(ArraySpec("error_message", d.dims, str, "", message_attrs, None, d.shape, chunks))
    return out


def bookkeeping(d: SweepDefinition, bshape) -> list[ArraySpec]:
    """``block_done`` and ``block_checksum`` over the block grid (one chunk per block)."""
    nb = block_grid(d.shape, bshape)
    dims = tuple(f"block_{x}" for x in d.dims)
    one = (1,) * len(nb)
    chunks = [int(b) for b in bshape]
    done_attrs = {"long_name": "1 once the block's data are written", "block_shape": chunks}
    sum_attrs = {"long_name": "SHA-256 of the block's grid arrays (written before block_done)"}
    return [
        ArraySpec("block_done", dims, np.dtype(np.int8), 0, done_attrs, None, nb, one),
        ArraySpec("block_checksum", dims, str, "", sum_attrs, None, nb, one),
    ]


def store_attrs(d: SweepDefinition, bshape) -> dict:
    """The store's attributes: the sweep's settings, its definition, block shape, provenance."""
    return {
        **family(d).dataset_attrs(d),
        "format": FORMAT,
        "sweep_definition": d.canonical_text(),
        "sweep_definition_sha256": d.digest,
        "block_shape": [int(b) for b in bshape],
        "provenance": provenance(LIBRARIES),
        "invocations": [],
    }


def json_round_trip(value):
    """``value`` as a store's JSON attributes give it back (tuples become lists, ...)."""
    return json.loads(json.dumps(value))


def digest_update(h, name: str, values) -> None:
    """Feed one array of a block into the SHA-256 ``h`` (see :func:`block_digest`)."""
    a = np.asarray(values)
    h.update(name.encode() + b"\0" + repr(a.shape).encode() + b"\0")
    if a.dtype.kind in "OUST":  # text: the strings, unambiguously
        h.update(b"text\0" + json.dumps([str(x) for x in a.ravel()]).encode())
    else:
        h.update(a.dtype.str.encode() + b"\0" + np.ascontiguousarray(a).tobytes())


def block_digest(arrays) -> str:
    """SHA-256 (hex) of a block's grid arrays ``{name: array of the block's shape}``, in name
    order, each cast to its stored dtype (text compared as strings)."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        digest_update(h, name, arrays[name])
    return h.hexdigest()
