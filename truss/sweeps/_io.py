"""NetCDF input/output of sweep datasets (h5netcdf engine, atomic writes)."""

from __future__ import annotations

import os
import pathlib
import tempfile

__all__ = ["save_netcdf", "load_netcdf"]


def save_netcdf(ds, path) -> pathlib.Path:
    """Write ``ds`` to ``path`` (NetCDF4/HDF5 via h5netcdf) atomically.

    The data are written to a temporary file in the same directory, which is then renamed onto
    ``path`` (``os.replace``): a reader never sees a half-written file, and an interrupted write
    leaves any previous file intact.

    Returns
    -------
    pathlib.Path
        The written path.
    """
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="h5netcdf")
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def load_netcdf(path):
    """Load a dataset written by :func:`save_netcdf` fully into memory (the file is closed)."""
    import xarray as xr

    return xr.load_dataset(pathlib.Path(path), engine="h5netcdf")
