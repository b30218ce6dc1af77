"""The sweep store: a zarr group holding the whole grid, written block by block.

Layout (zarr format 3, consolidated metadata, readable with :func:`xarray.open_zarr`):

* the coordinates and every variable of the sweep over the full grid, created at once and
  filled with NaN (0 for counts, False for flags); one zarr chunk per block;
* ``status`` (int8 per point: 0 not computed, 1 computed, 2 failed) and ``error_message``
  (the failure's message, ``""`` otherwise), chunked like the variables;
* ``block_done`` (int8 per block): 1 once the block's data and status are written;
* attributes: the sweep's settings, ``sweep_definition`` (canonical JSON) and its SHA-256,
  ``block_shape``, ``provenance`` and ``invocations`` (one record per finished run).

Every chunk is written to a temporary file and renamed (zarr's local store), and a block is
marked done only after its data: a killed writer leaves a readable store whose done blocks are
complete. A new store is built in a temporary folder beside the target and renamed onto it.
Only the process running the sweep writes; workers return their blocks to it.
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import tempfile
import warnings

import numpy as np

from ..processes import pid_alive
from ..validation import ParameterError
from ._blocks import block_grid, block_slices
from ._definition import SweepDefinition, differences
from ._provenance import provenance
from ._tasks import family

__all__ = ["SweepStore", "open_sweep", "STATUS"]

#: Values of the ``status`` variable.
STATUS = {"pending": 0, "done": 1, "failed": 2}
_FORMAT = "vmtruss-sweep-1"


def _zarr():
    import zarr

    return zarr


def _consolidate(store) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # consolidated metadata is an extension of zarr v3
        _zarr().consolidate_metadata(store)


def _blank(dtype):
    dtype = np.dtype(dtype)
    if dtype.kind == "b":
        return False
    if dtype.kind in "iu":
        return 0
    return np.nan


class SweepStore:
    """A sweep's store, open for writing (one writer).

    Use :meth:`open` (creates the store or checks an existing one against the definition).
    """

    def __init__(self, store, definition: SweepDefinition, bshape, path=None):
        self._store = store
        self.path = path
        self.definition = definition
        self.block_shape = tuple(int(b) for b in bshape)
        self.group = _zarr().open_group(store, mode="r+")

    # ------------------------------------------------------------------ opening
    @classmethod
    def open(cls, target, definition: SweepDefinition, bshape, *, name: str = "out"):
        """Open the store at ``target`` (a folder path; None: in memory) for ``definition``.

        An existing store must hold the same definition (else :class:`ParameterError` naming
        ``name`` and the differing entries); its block shape is kept. A new one is created with
        ``bshape``.
        """
        zarr = _zarr()
        if target is None:
            store = zarr.storage.MemoryStore()
            _create(store, definition, bshape)
            return cls(store, definition, bshape)
        path = pathlib.Path(target)
        if path.exists():
            stored = read_definition(path, name)
            if stored["sweep_definition_sha256"] != definition.digest:
                diff = differences(stored["definition"], definition.as_dict())
                raise ParameterError(
                    f"{name} {str(path)!r} holds a different sweep (differs in "
                    f"{', '.join(diff) or 'its definition'}); use another {name} or remove it"
                )
            _lock(path, name)
            return cls(zarr.storage.LocalStore(path), definition, stored["block_shape"], path)
        parent = path.parent if str(path.parent) else pathlib.Path(".")
        if not parent.is_dir():
            raise ParameterError(f"{name} {str(path)!r}: the folder {str(parent)!r} does not exist")
        _remove_stale(path)
        tmp = pathlib.Path(
            tempfile.mkdtemp(prefix=f".{path.name}.{os.getpid()}-", suffix=".tmp", dir=parent)
        )
        try:
            _create(zarr.storage.LocalStore(tmp), definition, bshape)
            _lock(tmp, name)
            os.replace(tmp, path)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return cls(zarr.storage.LocalStore(path), definition, bshape, path)

    def release(self) -> None:
        """End this process's writing (remove its lock file)."""
        if self.path is not None:
            lock = self.path / LOCK_NAME
            try:
                if int(lock.read_text().strip() or 0) == os.getpid():
                    lock.unlink()
            except (OSError, ValueError):
                pass

    # ------------------------------------------------------------------ state
    def done_blocks(self) -> np.ndarray:
        """``block_done`` as a bool array over the block grid."""
        return np.asarray(self.group["block_done"][...]) == 1

    def n_points(self, block) -> int:
        sl = block_slices(block, self.definition.shape, self.block_shape)
        return int(np.prod([s.stop - s.start for s in sl]))

    def n_failed(self) -> int:
        return int(np.sum(np.asarray(self.group["status"][...]) == STATUS["failed"]))

    # ------------------------------------------------------------------ writing
    def write_block(self, result: dict) -> None:
        """Write a computed block: variables, status and messages, then its done mark."""
        block = tuple(result["block"])
        sl = block_slices(block, self.definition.shape, self.block_shape)
        for key, value in result["values"].items():
            self.group[key][sl] = value
        self.group["status"][sl] = result["status"]
        shape = result["status"].shape
        messages = np.full(shape, "", dtype=object)
        for i, msg in result["messages"].items():
            messages[np.unravel_index(int(i), shape)] = str(msg)
        self.group["error_message"][sl] = messages.astype(str)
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
        strings; ``block_done`` dropped unless ``keep_bookkeeping``)."""
        return _load(self._store, keep_bookkeeping)


def _create(store, d: SweepDefinition, bshape) -> None:
    """The skeleton of a new store: coordinates, pre-filled variables, bookkeeping, attrs."""
    zarr = _zarr()
    fam = family(d)
    g = zarr.open_group(store, mode="w")
    dims = d.dims
    for name, (cdims, values, attrs) in fam.coords(d).items():
        cdims = (cdims,) if isinstance(cdims, str) else tuple(cdims)
        values = np.asarray(values)
        arr = g.create_array(
            name, shape=values.shape, dtype=values.dtype, dimension_names=cdims, attributes=attrs
        )
        arr[...] = values
    chunks = tuple(int(b) for b in bshape)
    for name, (dtype, attrs) in fam.variables(d).items():
        g.create_array(
            name,
            shape=d.shape,
            chunks=chunks,
            dtype=dtype,
            fill_value=_blank(dtype),
            dimension_names=dims,
            attributes=attrs,
        )
    g.create_array(
        "status",
        shape=d.shape,
        chunks=chunks,
        dtype=np.int8,
        fill_value=0,
        dimension_names=dims,
        attributes={"units": "1", "long_name": "0 not computed, 1 computed, 2 failed"},
    )
    g.create_array(
        "error_message",
        shape=d.shape,
        chunks=chunks,
        dtype=str,
        fill_value="",
        dimension_names=dims,
        attributes={"long_name": "error message of a failed point ('' otherwise)"},
    )
    nb = block_grid(d.shape, bshape)
    g.create_array(
        "block_done",
        shape=nb,
        chunks=(1,) * len(nb),
        dtype=np.int8,
        fill_value=0,
        dimension_names=tuple(f"block_{x}" for x in dims),
        attributes={"long_name": "1 once the block's data are written", "block_shape": chunks},
    )
    g.update_attributes(
        {
            **fam.dataset_attrs(d),
            "format": _FORMAT,
            "sweep_definition": d.canonical_text(),
            "sweep_definition_sha256": d.digest,
            "block_shape": list(chunks),
            "provenance": provenance(),
            "invocations": [],
        }
    )
    _consolidate(store)


def read_definition(path, name: str = "out") -> dict:
    """The stored definition (dict), its digest and block shape of the store at ``path``."""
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
    except Exception as exc:  # zarr's own errors for folders that are not a group
        raise ParameterError(
            f"{name} {str(path)!r} exists and is not a vmtruss sweep store "
            f"({type(exc).__name__}); use another {name}"
        ) from None
    if attrs.get("format") != _FORMAT:
        raise ParameterError(
            f"{name} {str(path)!r} exists and is not a vmtruss sweep store; use another {name}"
        )
    return {
        "definition": json.loads(attrs["sweep_definition"]),
        "sweep_definition_sha256": attrs["sweep_definition_sha256"],
        "block_shape": tuple(attrs["block_shape"]),
    }


def _load(store, keep_bookkeeping: bool):
    import xarray as xr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = xr.open_zarr(store, consolidated=True, chunks=None).load()
    if not keep_bookkeeping:
        ds = ds.drop_vars("block_done")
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
        If ``path`` is not a sweep store.
    """
    read_definition(path, "path")
    return _load(_zarr().storage.LocalStore(pathlib.Path(path), read_only=True), False)


#: File in a store naming the process writing it (removed when it finishes; a killed
#: writer's file is taken over once its process is gone).
LOCK_NAME = ".vmtruss-writer"


def _lock(path: pathlib.Path, name: str) -> None:
    """Make this process the store's only writer, or raise naming the process writing it."""
    lock = pathlib.Path(path) / LOCK_NAME
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                pid = int(lock.read_text().strip() or 0)
            except (OSError, ValueError):
                pid = 0
            if pid and pid_alive(pid) and pid != os.getpid():
                raise ParameterError(
                    f"{name} {str(path)!r} is being written by process {pid}; wait for it to "
                    f"finish or stop it"
                ) from None
            try:
                lock.unlink()  # left by a killed writer
            except FileNotFoundError:
                pass
            continue
        with os.fdopen(fd, "w") as f:
            f.write(str(os.getpid()))
        return
    raise ParameterError(f"{name} {str(path)!r}: cannot take the writer's lock {str(lock)!r}")


def _remove_stale(path: pathlib.Path) -> None:
    """Remove ``.NAME.<pid>-XXXX.tmp`` folders beside ``path`` left by killed creators."""
    import re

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
