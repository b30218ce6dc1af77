"""The sweep store: a zarr group holding the whole grid, written block by block.

Layout (zarr format 3, consolidated metadata, readable with :func:`xarray.open_zarr`; see
:mod:`truss.sweeps._layout`):

* the coordinates and every variable of the sweep over the full grid, created at once and
  filled with NaN (0 for counts, False for flags); one zarr chunk per block;
* ``status`` (int8 per point: 0 not computed, 1 computed, 2 failed) and ``error_message``
  (the failure's message, ``""`` otherwise), chunked like the variables;
* ``block_checksum`` (text per block): the SHA-256 of the block's values of every grid array,
  and ``block_done`` (int8 per block): 1 once the block's data, status and checksum are written;
* attributes: the sweep's settings, ``sweep_definition`` (canonical JSON) and its SHA-256,
  ``block_shape``, ``provenance`` and ``invocations`` (one record per finished run).

Every chunk is written to a temporary file and renamed (zarr's local store), and a block is
marked done only after its data and checksum: a killed writer leaves a readable store whose
done blocks are complete. A new store is built in a temporary folder beside the target and
renamed onto it. Only the process running the sweep writes (:class:`~._lock.WriterLock`);
workers return their blocks to it.

A store checks itself when a sweep resumes (:meth:`SweepStore.verify`): every array's own
metadata must be readable, the coordinates are rewritten if they differ from the definition's,
and every block marked done is read back and compared with its checksum; a block whose data
are missing, truncated or different is computed again.
"""

from __future__ import annotations

import hashlib
import json
import os
import pathlib
import re
import shutil
import warnings

import numpy as np

from ..files import replacing
from ..processes import pid_alive, sigint_deferred
from ..validation import ParameterError
from ._blocks import block_slices
from ._definition import SweepDefinition, differences
from ._extras import require_store
from ._layout import (
    BOOKKEEPING,
    FORMAT,
    STATUS,
    ArraySpec,
    block_digest,
    bookkeeping,
    coordinates,
    digest_update,
    grid_arrays,
    store_attrs,
)
from ._lock import LOCK_NAME, OWNER_NAME, WriterLock
from ._memory import MemoryStore

__all__ = ["SweepStore", "open_sweep", "read_definition", "STATUS", "LOCK_NAME", "OWNER_NAME"]


def _zarr():
    import zarr  # lazy import of an optional heavy dependency (the sweeps extra)

    return zarr


def _consolidate(store) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # consolidated metadata is an extension of zarr v3
        _zarr().consolidate_metadata(store)


class SweepStore:
    """A sweep's zarr store, open for writing (one writer).

    Use :meth:`open` (creates the store or checks an existing one against the definition;
    with no target it returns a :class:`~truss.sweeps._memory.MemoryStore`).
    """

    def __init__(
        self, store, definition: SweepDefinition, bshape, path=None, lock=None, *, name="out"
    ):
        self._store = store
        self.path = path
        self.name = name
        self.definition = definition
        self.block_shape = tuple(int(b) for b in bshape)
        self._lock = lock
        self.group = _zarr().open_group(store, mode="r+")

    # ------------------------------------------------------------------ opening
    @classmethod
    def open(cls, target, definition: SweepDefinition, bshape, *, name: str = "out"):
        """Open the store at ``target`` (a folder path; None: in memory) for ``definition``.

        An existing store must hold the same definition (else :class:`ParameterError` naming
        ``name`` and the differing entries); its block shape is kept. A new one is created with
        ``bshape``. The store's writer lock is taken (released by :meth:`release`).
        """
        if target is None:
            return MemoryStore(definition, bshape)
        path = pathlib.Path(target)
        require_store(f"{name} {str(path)!r}")
        zarr = _zarr()
        if path.exists():
            stored = read_definition(path, name)
            if stored["sweep_definition_sha256"] != definition.digest:
                diff = differences(stored["definition"], definition.as_dict())
                raise ParameterError(
                    f"{name} {str(path)!r} holds a different sweep (differs in "
                    f"{', '.join(diff) or 'its definition'}); use another {name} or remove it"
                )
            bshape = stored["block_shape"]
        else:
            parent = path.parent if str(path.parent) else pathlib.Path(".")
            if not parent.is_dir():
                raise ParameterError(
                    f"{name} {str(path)!r}: the folder {str(parent)!r} does not exist"
                )
            _remove_stale(path)
            with replacing(path, directory=True) as tmp:
                # a Ctrl-C comes after zarr's writes (which run on in zarr's thread) have ended
                with sigint_deferred():
                    _create(zarr.storage.LocalStore(tmp), definition, bshape)
        lock = WriterLock(path, name).acquire()
        try:
            return cls(zarr.storage.LocalStore(path), definition, bshape, path, lock, name=name)
        except BaseException:
            lock.release()
            raise

    def release(self) -> None:
        """End this process's writing (release the writer lock)."""
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    # ------------------------------------------------------------------ state
    def done_blocks(self) -> np.ndarray:
        """``block_done`` as a bool array over the block grid (a block whose mark cannot be
        read counts as not done)."""
        arr = self.group["block_done"]
        try:
            return np.asarray(arr[...]) == 1
        except Exception:  # noqa: BLE001 - a damaged chunk: codecs raise many types
            done = np.zeros(arr.shape, dtype=bool)
            for b in np.ndindex(*arr.shape):
                try:
                    done[b] = int(arr[b]) == 1
                except Exception:  # noqa: BLE001 - this block's mark is damaged
                    done[b] = False
            return done

    def n_points(self, block) -> int:
        """Points of ``block``."""
        sl = block_slices(block, self.definition.shape, self.block_shape)
        return int(np.prod([s.stop - s.start for s in sl]))

    def n_failed(self) -> int:
        """Points recorded as failed in the store."""
        return int(np.sum(np.asarray(self.group["status"][...]) == STATUS["failed"]))

    # ------------------------------------------------------------------ checking
    def verify(self, blocks) -> list:
        """The blocks among ``blocks`` (marked done) whose stored data do not match their
        checksum: a chunk missing, truncated (it cannot be decoded) or changed.

        First checks the metadata of every array (:class:`ParameterError`, one line naming the
        store, if one cannot be read) and rewrites coordinates that differ from the
        definition's.
        """
        self._check_metadata()
        self._repair_coordinates()
        blocks = [tuple(b) for b in blocks]
        if not blocks:
            return []
        sums = _read_per_block(self.group["block_checksum"], blocks, lambda b: b)
        hashes = {b: hashlib.sha256() for b in blocks}
        bad = {b for b in blocks if not sums.get(b)}
        for spec in sorted(grid_arrays(self.definition, self.block_shape), key=_name):
            values = _read_per_block(self.group[spec.name], blocks, self._slices)
            for b in blocks:
                if b in values:
                    digest_update(hashes[b], spec.name, values[b])
                else:
                    bad.add(b)
        bad |= {b for b in blocks if hashes[b].hexdigest() != str(sums.get(b, ""))}
        return [b for b in blocks if b in bad]

    def mark_pending(self, blocks) -> None:
        """Clear the done mark of ``blocks`` (before they are computed again)."""
        for b in blocks:
            self.group["block_done"][tuple(b)] = 0

    def _slices(self, block):
        return block_slices(block, self.definition.shape, self.block_shape)

    def _check_metadata(self) -> None:
        """Every array's own ``zarr.json`` is readable and matches the layout."""
        zarr = _zarr()
        g = zarr.open_group(self._store, mode="r", use_consolidated=False)
        d, bshape = self.definition, self.block_shape
        for spec in coordinates(d) + grid_arrays(d, bshape) + bookkeeping(d, bshape):
            try:
                shape = tuple(g[spec.name].shape)
            except Exception as exc:  # noqa: BLE001 - JSON, zarr and key errors alike
                reason = f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:160]
            else:
                if shape == tuple(spec.shape):
                    continue
                reason = f"shape {shape} instead of {tuple(spec.shape)}"
            raise ParameterError(
                f"{self.name} {str(self.path)!r} is damaged: the metadata of {spec.name!r} "
                f"cannot be read ({reason}); remove the store or use another {self.name} to "
                "compute the sweep again"
            )

    def _repair_coordinates(self) -> None:
        """Rewrite the coordinates that cannot be read or differ from the definition's."""
        changed = False
        for spec in coordinates(self.definition):
            arr = self.group[spec.name]
            try:
                same = np.array_equal(np.asarray(arr[...]), spec.values, equal_nan=True)
            except Exception:  # noqa: BLE001 - a damaged chunk: codecs raise many types
                same = False
            if not same:
                arr[...] = spec.values
                changed = True
        if changed:
            _consolidate(self._store)

    # ------------------------------------------------------------------ writing
    def write_block(self, result: dict) -> None:
        """Write a computed block: variables, status and messages, its checksum, then its
        done mark."""
        block = tuple(result["block"])
        sl = self._slices(block)
        shape = np.shape(result["status"])
        arrays = {}
        for spec in grid_arrays(self.definition, self.block_shape):
            if spec.name in ("status", "error_message"):
                continue
            value = result["values"].get(spec.name)
            value = np.full(shape, spec.fill) if value is None else value
            arrays[spec.name] = np.asarray(value, dtype=spec.dtype)
        arrays["status"] = np.asarray(result["status"], dtype=np.int8)
        messages = np.full(shape, "", dtype=object)
        for i, msg in result["messages"].items():
            messages[np.unravel_index(int(i), shape)] = str(msg)
        arrays["error_message"] = messages.astype(str)
        for key, value in arrays.items():
            self.group[key][sl] = value
        self.group["block_checksum"][block] = block_digest(arrays)
        self.group["block_done"][block] = 1

    def record_invocation(self, record: dict) -> None:
        """Append ``record`` (JSON-able) to the ``invocations`` attribute."""
        attrs = self.group.attrs
        runs = list(attrs.get("invocations", []))
        runs.append(record)
        attrs["invocations"] = runs
        _consolidate(self._store)

    # ------------------------------------------------------------------ reading
    def dataset(self, *, keep_bookkeeping: bool = False):
        """The store as an in-memory :class:`xarray.Dataset` (``error_message`` as Python
        strings; ``block_done`` and ``block_checksum`` dropped unless ``keep_bookkeeping``)."""
        return _load(self._store, keep_bookkeeping)


def _name(spec: ArraySpec) -> str:
    return spec.name


def _read_per_block(arr, blocks, slicer) -> dict:
    """``{block: values}`` of ``arr`` at each block's slices; blocks whose chunk cannot be
    decoded are left out. One read of the whole array when it decodes, else one per block."""
    try:
        whole = np.asarray(arr[...])
    except Exception:  # noqa: BLE001 - a damaged chunk: codecs raise many types
        whole = None
    out = {}
    for b in blocks:
        sl = slicer(b)
        if whole is not None:
            out[b] = whole[sl]
            continue
        try:
            out[b] = np.asarray(arr[sl])
        except Exception:  # noqa: BLE001 - this block's chunk is damaged
            continue
    return out


def _create_array(g, spec: ArraySpec):
    kwargs = {"chunks": spec.chunks} if spec.chunks is not None else {}
    if spec.fill is not None:
        kwargs["fill_value"] = spec.fill
    return g.create_array(
        spec.name,
        shape=spec.shape,
        dtype=spec.dtype,
        dimension_names=spec.dims,
        attributes=spec.attrs,
        **kwargs,
    )


def _create(store, d: SweepDefinition, bshape) -> None:
    """The skeleton of a new store: coordinates, pre-filled variables, bookkeeping, attrs."""
    g = _zarr().open_group(store, mode="w")
    for spec in coordinates(d):
        _create_array(g, spec)[...] = spec.values
    for spec in grid_arrays(d, bshape) + bookkeeping(d, bshape):
        _create_array(g, spec)
    g.update_attributes(store_attrs(d, bshape))
    _consolidate(store)


def read_definition(path, name: str = "out") -> dict:
    """The stored definition (dict), its digest and block shape of the store at ``path``."""
    require_store(f"{name} {str(path)!r}")
    zarr = _zarr()
    path = pathlib.Path(path)
    try:
        g = zarr.open_group(zarr.storage.LocalStore(path, read_only=True), mode="r")
        attrs = dict(g.attrs)
    except (OSError, ValueError, KeyError, TypeError, FileNotFoundError) as exc:
        raise ParameterError(
            f"{name} {str(path)!r} exists and is not a vmtruss sweep store ({exc}); "
            f"use another {name}"
        ) from None
    except Exception as exc:  # noqa: BLE001 - zarr's own errors for folders that are not a group
        raise ParameterError(
            f"{name} {str(path)!r} exists and is not a vmtruss sweep store "
            f"({type(exc).__name__}); use another {name}"
        ) from None
    fmt = str(attrs.get("format", ""))
    if fmt.startswith("vmtruss-sweep-") and fmt != FORMAT:
        raise ParameterError(
            f"{name} {str(path)!r} is a sweep store of another format ({fmt}; this version "
            f"writes {FORMAT}); use another {name} or remove it"
        )
    if fmt != FORMAT:
        raise ParameterError(
            f"{name} {str(path)!r} exists and is not a vmtruss sweep store; use another {name}"
        )
    return {
        "definition": json.loads(attrs["sweep_definition"]),
        "sweep_definition_sha256": attrs["sweep_definition_sha256"],
        "block_shape": tuple(attrs["block_shape"]),
    }


def _load(store, keep_bookkeeping: bool):
    import xarray as xr  # lazy import of a heavy dependency (xarray loads pandas)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = xr.open_zarr(store, consolidated=True, chunks=None).load()
    if not keep_bookkeeping:
        ds = ds.drop_vars(list(BOOKKEEPING))
    ds["error_message"] = ds["error_message"].copy(data=ds["error_message"].values.astype(object))
    for key in ("invocations", "provenance"):
        if key in ds.attrs and not isinstance(ds.attrs[key], str):
            ds.attrs[key] = json.dumps(ds.attrs[key])
    return ds


def open_sweep(path):
    """Load a sweep store written by :func:`truss.sweeps.run_sweep` (or ``vmtruss sweep
    --out``) into memory, whether finished or not (``status`` tells which points are done).

    Raises
    ------
    ParameterError
        If ``path`` is not a sweep store, or the store libraries are not installed.
    """
    read_definition(path, "path")
    return _load(_zarr().storage.LocalStore(pathlib.Path(path), read_only=True), False)


def _remove_stale(path: pathlib.Path) -> None:
    """Remove ``.NAME.<pid>-XXXX.tmp`` folders beside ``path`` left by killed creators."""
    pattern = re.compile(rf"\.{re.escape(path.name)}\.(\d+)-[A-Za-z0-9_]+\.tmp\Z")
    try:
        entries = list(os.scandir(path.parent if str(path.parent) else "."))
    except OSError:
        return
    for entry in entries:
        m = pattern.match(entry.name)
        if m is None or pid_alive(int(m.group(1))):
            continue
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path, ignore_errors=True)
