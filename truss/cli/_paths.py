"""Output paths, checked before anything is computed.

A file option (``sweep --out FILE.nc``, ``--export``, ``bench --plot``) must end in one of its
suffixes, must not end in ``/`` (that names a folder), must not be a folder, and its folder must
exist and be writable; a zarr store (``sweep --out STORE.zarr``) is a folder whose parent must
exist. Each refusal is one line naming the option and what it accepts.
"""

from __future__ import annotations

import os
import pathlib

from ._args import UserError

__all__ = ["NETCDF_SUFFIXES", "ZARR_SUFFIX", "check_out_file", "check_file", "add_out"]

NETCDF_SUFFIXES: tuple[str, ...] = (".nc", ".nc4", ".h5")
ZARR_SUFFIX = ".zarr"


def _check_folder(text: str, option: str) -> None:
    parent = pathlib.Path(text).parent
    parent = parent if str(parent) else pathlib.Path(".")
    if not parent.exists():
        raise UserError(f"{option} {text!r}: the folder {str(parent)!r} does not exist")
    if not parent.is_dir():
        raise UserError(f"{option} {text!r}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(f"{option} {text!r}: the folder {str(parent)!r} is not writable")


def _check_file(text: str, option: str, suffixes, what: str) -> None:
    if not text.endswith(tuple(suffixes)) or text.endswith("/"):
        raise UserError(f"{option} must name {what} (got {text!r})")
    if pathlib.Path(text).is_dir():
        raise UserError(
            f"{option} {text!r} is a directory; name a file in it, e.g. "
            f"{text.rstrip('/')}/out{suffixes[0]}"
        )
    _check_folder(text, option)


def check_out_file(out, option: str = "--out", *, zarr_ok: bool = True) -> str:
    """Check that ``out`` names a NetCDF file or (``zarr_ok``) a zarr store that can be written:
    the right suffix, in an existing writable folder; a NetCDF file must not be a directory nor
    end in ``/``, a store must be a folder if it exists. Returns ``"netcdf"`` or ``"zarr"``.

    Raises
    ------
    UserError
        One line naming ``option`` and what it accepts.
    """
    text = str(out)
    store = text.rstrip("/")
    if zarr_ok and store.endswith(ZARR_SUFFIX):
        if pathlib.Path(store).exists() and not pathlib.Path(store).is_dir():
            raise UserError(f"{option} {store!r} exists and is not a zarr store (a folder)")
        _check_folder(store, option)
        return "zarr"
    forms = "a zarr store ending in .zarr or " if zarr_ok else ""
    _check_file(text, option, NETCDF_SUFFIXES, f"{forms}a NetCDF file ending in .nc")
    return "netcdf"


def check_file(out, option: str, suffixes, what: str | None = None) -> pathlib.Path:
    """Check that ``out`` names a file ending in one of ``suffixes`` that can be written (not a
    folder, not ending in ``/``, in an existing writable folder); returns it as a path.

    Raises
    ------
    UserError
        One line naming ``option`` and the accepted suffixes.
    """
    suffixes = tuple(suffixes)
    text = str(out)
    _check_file(text, option, suffixes, what or f"a file ending in {', '.join(suffixes)}")
    return pathlib.Path(text)


def add_out(p, help: str, *, metavar: str | None = None, type=None) -> None:
    """``--out``: where a command writes its results (checked before anything is computed)."""
    p.add_argument("--out", type=type, default=None, metavar=metavar, help=help)
