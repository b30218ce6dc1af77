"""Files the toolkit writes: atomic writes and the provenance record of a result.

A bottom layer: it imports only the standard library and :mod:`truss._version`.

* :func:`atomic_write_text` and :func:`atomic_write_bytes` write a whole file at once;
  :func:`replacing` hands out a temporary path (a file, or a folder with ``directory=True``)
  for a writer that needs a name (``Dataset.to_netcdf``, a zarr store) and renames it onto the
  target when the writer has finished. The temporary is ``.NAME.<pid>-XXXX.tmp`` in the
  target's folder (the same file system, so the rename is atomic); a file's data are flushed
  to disk (``fsync``) before the rename and the folder's entry after it. A reader sees the old
  file or the complete new one, never a half-written one; an error (or Ctrl-C) removes the
  temporary and leaves any previous file intact. Only SIGKILL or a power loss can leave a
  temporary, under that name (its pid says whose it was).
* :func:`provenance` is the one record of what produced a result (toolkit version, git
  revision of the source, date, Python, platform and machine, library versions), written into
  sweep stores, the engine's error models and the rod's validity map.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import pathlib
import platform
import shutil
import subprocess
import tempfile
from collections.abc import Iterator, Sequence
from functools import lru_cache
from importlib import metadata

from ._version import __version__

__all__ = [
    "atomic_write_bytes",
    "atomic_write_text",
    "replacing",
    "temporary_prefix",
    "provenance",
    "library_versions",
    "git_revision",
    "now",
    "CORE_LIBRARIES",
]

#: Default permissions of a written file (``mkstemp`` would leave ``0o600``).
FILE_MODE = 0o644
#: Libraries whose versions every provenance record names at its top level.
CORE_LIBRARIES: tuple[str, ...] = ("numpy", "scipy")


# ---------------------------------------------------------------------------- atomic writes
def temporary_prefix(path: os.PathLike | str) -> str:
    """The prefix ``.NAME.<pid>-`` of this process's temporaries for ``path`` (the suffix is
    ``.tmp``), by which a killed writer's leftovers can be recognised."""
    return f".{pathlib.Path(path).name}.{os.getpid()}-"


def _fsync_folder(folder: pathlib.Path) -> None:
    """Flush a folder's entries to disk (POSIX; a no-op where folders cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _remove(tmp: pathlib.Path, directory: bool) -> None:
    if directory:
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def replacing(
    path: os.PathLike | str, *, directory: bool = False, mode: int = FILE_MODE
) -> Iterator[pathlib.Path]:
    """A temporary path to write ``path`` through, renamed onto ``path`` at the end.

    Parameters
    ----------
    path : path-like
        The target; its folder must exist.
    directory : bool
        Hand out an empty folder instead of an empty file. A folder can only replace a target
        that does not exist (or an empty folder).
    mode : int
        Permissions of a file (default ``0o644``).

    Yields
    ------
    pathlib.Path
        ``.NAME.<pid>-XXXX.tmp`` beside ``path``. When the ``with`` block ends normally the
        file is flushed to disk and renamed onto ``path`` (``os.replace``); when it raises the
        temporary is removed and the exception propagates.
    """
    path = pathlib.Path(path)
    parent = path.parent if str(path.parent) else pathlib.Path(".")
    prefix = temporary_prefix(path)
    if directory:
        tmp = pathlib.Path(tempfile.mkdtemp(prefix=prefix, suffix=".tmp", dir=parent))
    else:
        fd, name = tempfile.mkstemp(prefix=prefix, suffix=".tmp", dir=parent)
        os.close(fd)
        tmp = pathlib.Path(name)
    try:
        yield tmp
        if not directory:
            os.chmod(tmp, mode)
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        _remove(tmp, directory)
        raise
    _fsync_folder(parent)


def atomic_write_bytes(path: os.PathLike | str, data: bytes, *, mode: int = FILE_MODE):
    """Write ``data`` to ``path`` atomically (see :func:`replacing`); returns the path."""
    path = pathlib.Path(path)
    with replacing(path, mode=mode) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
    return path


def atomic_write_text(
    path: os.PathLike | str, text: str, *, encoding: str = "utf-8", mode: int = FILE_MODE
):
    """Write ``text`` to ``path`` atomically (encoded with ``encoding``, newlines as given:
    no translation); returns the path."""
    return atomic_write_bytes(path, text.encode(encoding), mode=mode)


# ---------------------------------------------------------------------------- provenance
def now() -> str:
    """The current UTC time, ISO 8601 to the second (``2026-01-31T12:00:00+00:00``)."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def library_versions(names: Sequence[str]) -> dict:
    """Installed versions of the distributions ``names`` (``"not installed"`` if missing)."""
    out = {}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _git(*args: str) -> str | None:
    here = pathlib.Path(__file__).resolve().parent
    try:
        res = subprocess.run(
            ["git", "-C", str(here), *args],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    text = res.stdout.strip()
    return text if res.returncode == 0 and text else None


@lru_cache(maxsize=1)
def git_revision() -> str | None:
    """``git describe --always --dirty --abbrev=40`` of the toolkit's source tree (the commit,
    with ``-dirty`` if the tree has changes), or None for an installed copy (no checkout whose
    top folder holds this package)."""
    top = _git("rev-parse", "--show-toplevel")
    if top is None or pathlib.Path(top).resolve() != pathlib.Path(__file__).resolve().parents[1]:
        return None
    return _git("describe", "--always", "--dirty", "--abbrev=40")


def provenance(libraries: Sequence[str] = ()) -> dict:
    """What produced a result, as a JSON-able dict.

    Parameters
    ----------
    libraries : sequence of str
        Distributions whose versions are recorded under ``libraries`` (besides
        :data:`CORE_LIBRARIES`, recorded at the top level).

    Returns
    -------
    dict
        ``vmtruss_version``; ``git_commit`` (:func:`git_revision`, None for an installed
        copy); ``date`` (UTC, ISO 8601); ``python``; ``platform``; ``machine``; ``processor``;
        ``cpu_count``; ``numpy`` and ``scipy`` (versions); ``libraries`` (``{name: version}``
        of ``libraries``).
    """
    return {
        "vmtruss_version": __version__,
        "git_commit": git_revision(),
        "date": now(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        **library_versions(CORE_LIBRARIES),
        "libraries": library_versions(libraries),
    }
