"""Provenance of a sweep store: toolkit version, git revision, library and platform versions."""

from __future__ import annotations

import datetime as _dt
import pathlib
import platform
import subprocess
import sys
from functools import lru_cache
from importlib import metadata

from .._version import __version__

__all__ = ["provenance", "now", "library_versions"]

_LIBRARIES = ("numpy", "scipy", "xarray", "zarr", "tqdm", "sympy")


def now() -> str:
    """The current UTC time, ISO 8601 to the second."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def library_versions(names=_LIBRARIES) -> dict:
    """Installed versions of ``names`` (``"not installed"`` for a missing one)."""
    out = {}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@lru_cache(maxsize=1)
def git_revision() -> str:
    """``git describe --always --dirty`` of the source tree of the toolkit, or ``"unknown"``
    (an installed wheel, no git, or not a repository)."""
    here = pathlib.Path(__file__).resolve().parent
    try:
        res = subprocess.run(
            ["git", "-C", str(here), "describe", "--always", "--dirty", "--abbrev=12"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    text = res.stdout.strip()
    return text if res.returncode == 0 and text else "unknown"


def provenance() -> dict:
    """What produced a store: versions of the toolkit, its git revision, the libraries, Python
    and the platform, and the creation time."""
    return {
        "vmtruss_version": __version__,
        "git_revision": git_revision(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "libraries": library_versions(),
        "created": now(),
    }
