"""Processes behind files on disk: whether the writer of a leftover is still alive.

The results folder of ``vmtruss run`` (:mod:`truss.job`) and the NetCDF files of sweeps
(:mod:`truss.sweeps`) are written under names that carry the writer's pid; a leftover whose
writer is dead was left by a killed run and may be removed.
"""

from __future__ import annotations

import os

__all__ = ["pid_alive"]


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists (POSIX; elsewhere only this process counts as alive)."""
    if pid == os.getpid():
        return True
    if os.name != "posix" or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, owned by another user
        return True
    return True
