"""The writer lock of a sweep store: one process writes a store at a time.

The lock is an operating-system file lock (:class:`filelock.FileLock`, ``flock`` on POSIX) on
``.vmtruss-writer.lock`` inside the store, so it is released by the kernel when its process
ends, however it ends: a killed writer's store is taken over by the next run. Beside it,
``.vmtruss-writer`` names the pid of the process holding the lock (written once the lock is
taken, removed when it is released), for the message that refuses a second writer.
"""

from __future__ import annotations

import os
import pathlib

from ..files import atomic_write_text
from ..validation import ParameterError

__all__ = ["WriterLock", "LOCK_NAME", "OWNER_NAME"]

#: The locked file inside a store (it stays, empty, when the lock is released).
LOCK_NAME = ".vmtruss-writer.lock"
#: The file naming the writing process (present only while a process writes).
OWNER_NAME = ".vmtruss-writer"


def _owner(folder: pathlib.Path) -> int | None:
    try:
        pid = int((folder / OWNER_NAME).read_text().strip())
    except (OSError, ValueError):
        return None
    return pid if pid > 0 else None


class WriterLock:
    """This process's writer lock of the store ``folder``.

    Parameters
    ----------
    folder : path-like
        The store (an existing folder).
    name : str
        How the store is named in messages (``"out"``, ``"--out"``).
    """

    def __init__(self, folder, name: str = "out"):
        self.folder = pathlib.Path(folder)
        self.name = name
        self._lock = None

    def acquire(self) -> WriterLock:
        """Take the lock, or raise :class:`~truss.ParameterError` naming the process holding
        it. Returns ``self``."""
        import filelock  # lazy import of an optional dependency (the sweeps extra)

        lock = filelock.FileLock(self.folder / LOCK_NAME, timeout=0, thread_local=False)
        try:
            lock.acquire()
        except filelock.Timeout:
            pid = _owner(self.folder)
            who = f"process {pid}" if pid is not None else "another process"
            raise ParameterError(
                f"{self.name} {str(self.folder)!r} is being written by {who}; wait for it to "
                "finish or stop it"
            ) from None
        except OSError as exc:
            raise ParameterError(
                f"{self.name} {str(self.folder)!r}: cannot take the writer's lock "
                f"({exc.strerror or exc})"
            ) from None
        self._lock = lock
        try:
            atomic_write_text(self.folder / OWNER_NAME, f"{os.getpid()}\n")
        except BaseException:
            self.release()
            raise
        return self

    def release(self) -> None:
        """Release the lock (and remove the pid file); a no-op if it is not held."""
        if self._lock is None:
            return
        try:
            if _owner(self.folder) == os.getpid():
                (self.folder / OWNER_NAME).unlink(missing_ok=True)
        except OSError:
            pass
        lock, self._lock = self._lock, None
        lock.release()
