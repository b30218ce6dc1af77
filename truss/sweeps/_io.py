"""NetCDF input/output of sweep datasets (h5netcdf engine, atomic writes; the ``sweeps`` extra)."""

from __future__ import annotations

import json
import os
import pathlib
import re

from ..files import replacing
from ..processes import pid_alive
from ._extras import require_netcdf
from ._store import open_sweep

__all__ = ["save_netcdf", "load_netcdf", "export_netcdf"]


def _remove_stale_temporaries(path: pathlib.Path) -> None:
    """Remove ``.NAME.<pid>-XXXX.tmp`` files beside ``path`` left by killed writers of the same
    target (their process no longer exists); other files are never touched."""
    pattern = re.compile(rf"\.{re.escape(path.name)}\.(\d+)-[A-Za-z0-9_]+\.tmp\Z")
    try:
        entries = list(os.scandir(path.parent))
    except OSError:
        return
    for entry in entries:
        m = pattern.match(entry.name)
        if m is None or pid_alive(int(m.group(1))):
            continue
        try:
            if entry.is_file(follow_symlinks=False):
                os.unlink(entry.path)
        except OSError:
            pass


def save_netcdf(ds, path) -> pathlib.Path:
    """Write ``ds`` to ``path`` (NetCDF4/HDF5 via h5netcdf) atomically.

    The data are written to a temporary file ``.NAME.<pid>-XXXX.tmp`` in the same directory,
    flushed to disk and renamed onto ``path`` (:func:`truss.files.replacing`): a reader never
    sees a half-written file, and an interrupted write leaves any previous file intact.
    Temporary files of the same target left by a killed process (SIGKILL, power loss) are
    removed first.

    Returns
    -------
    pathlib.Path
        The written path.

    Raises
    ------
    truss.sweeps._extras.MissingExtraError
        Without the NetCDF libraries (``pip install "vmtruss[sweeps]"``), before writing.
    """
    path = pathlib.Path(path)
    require_netcdf(f"the NetCDF file {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale_temporaries(path)
    with replacing(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    return path


def load_netcdf(path):
    """Load a dataset written by :func:`save_netcdf` fully into memory (the file is closed)."""
    import xarray as xr  # lazy import of a heavy dependency (xarray loads pandas)

    require_netcdf(f"the NetCDF file {str(path)!r}")
    return xr.load_dataset(pathlib.Path(path), engine="h5netcdf")


def export_netcdf(store, path) -> pathlib.Path:
    """Write a sweep store (a path of a zarr store written by :func:`truss.sweeps.run_sweep`,
    or a dataset) to the NetCDF file ``path`` atomically (see :func:`save_netcdf`); the
    ``error_message`` strings become variable-length strings, nested attributes JSON text."""
    require_netcdf(f"the NetCDF file {str(path)!r}")
    ds = store if hasattr(store, "data_vars") else open_sweep(store)
    ds = ds.copy()
    if "error_message" in ds:
        ds["error_message"] = ds["error_message"].astype(object)
    for key, value in list(ds.attrs.items()):
        if isinstance(value, dict | list) and not all(
            isinstance(v, int | float) for v in (value if isinstance(value, list) else [None])
        ):
            ds.attrs[key] = json.dumps(value)
    for var in ds.variables.values():
        var.encoding = {}
    return save_netcdf(ds, path)
