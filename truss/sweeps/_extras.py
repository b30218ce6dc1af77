"""The optional libraries of the ``sweeps`` extra, checked before a sweep needs them.

``pip install vmtruss`` runs sweeps in memory (xarray datasets, local executors). Stores and
clusters need the extra ``pip install "vmtruss[sweeps]"``:

* a zarr store (``out=``, ``--out STORE.zarr``, :func:`~truss.sweeps.open_sweep`): ``zarr``
  and ``filelock`` (the store's writer lock);
* NetCDF files (``--out FILE.nc``, ``--export``, :func:`~truss.sweeps.save_netcdf`):
  ``h5netcdf`` and ``h5py``;
* Dask executors (``scheduler="local:N"`` or ``"tcp://HOST:PORT"``): ``dask`` and
  ``distributed``.

Each check imports the libraries (they are about to be used) and raises
:class:`MissingExtraError`, one line naming what the user asked for and the extra to install,
before anything is computed or written.
"""

from __future__ import annotations

import importlib

from ..validation import ParameterError

__all__ = [
    "MissingExtraError",
    "INSTALL",
    "require",
    "require_store",
    "require_netcdf",
    "require_dask",
]

#: The command that installs the optional libraries.
INSTALL = 'pip install "vmtruss[sweeps]"'
STORE_LIBRARIES = ("zarr", "filelock")
NETCDF_LIBRARIES = ("h5netcdf", "h5py")
DASK_LIBRARIES = ("dask", "distributed")


class MissingExtraError(ParameterError, ImportError):
    """An optional library of the ``sweeps`` extra is not installed (a
    :class:`~truss.ParameterError` and an :class:`ImportError`; the message names what was
    asked for and :data:`INSTALL`)."""


def _missing(names) -> list[str]:
    out = []
    for name in names:
        try:
            importlib.import_module(name)  # lazy import of an optional heavy dependency
        except ImportError:
            out.append(name)
    return out


def require(names, what: str, kind: str) -> None:
    """Raise :class:`MissingExtraError` if one of the modules ``names`` cannot be imported.

    Parameters
    ----------
    names : sequence of str
        Top-level modules.
    what : str
        What the user asked for, as written (``"--out 's.zarr'"``), first in the message.
    kind : str
        What the libraries are (``"store"``, ``"NetCDF"``, ``"Dask"``).
    """
    missing = _missing(names)
    if missing:
        verb = "is" if len(missing) == 1 else "are"
        raise MissingExtraError(
            f"{what} needs the optional {kind} libraries ({', '.join(missing)} {verb} not "
            f"installed): {INSTALL}"
        )


def require_store(what: str) -> None:
    """The libraries of a zarr sweep store (:data:`STORE_LIBRARIES`)."""
    require(STORE_LIBRARIES, what, "store")


def require_netcdf(what: str) -> None:
    """The libraries of NetCDF files (:data:`NETCDF_LIBRARIES`)."""
    require(NETCDF_LIBRARIES, what, "NetCDF")


def require_dask(what: str) -> None:
    """The libraries of the Dask executors (:data:`DASK_LIBRARIES`)."""
    require(DASK_LIBRARIES, what, "Dask")
