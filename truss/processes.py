"""Processes behind files on disk, and the processes a command starts.

The results folder of ``vmtruss run`` (:mod:`truss.job`) and the NetCDF files of sweeps
(:mod:`truss.sweeps`) are written under names that carry the writer's pid; a leftover whose
writer is dead was left by a killed run and may be removed.

A command's helper processes (a pool's workers, a Dask LocalCluster's workers) are started with
SIGINT blocked (:func:`sigint_blocked`): a Ctrl-C, which the terminal sends to the whole
process group, reaches only the command, which stops and closes them. The multiprocessing
resource tracker, which would otherwise outlive the command by a moment, is stopped and waited
for at its end (:func:`end_child_processes`).
"""

from __future__ import annotations

import contextlib
import gc
import os
import signal
import threading
from multiprocessing import resource_tracker
from multiprocessing import util as mp_util

__all__ = ["pid_alive", "sigint_blocked", "sigint_deferred", "end_child_processes"]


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


@contextlib.contextmanager
def sigint_blocked():
    """Block SIGINT in the calling thread for the ``with`` body (POSIX; elsewhere a no-op).

    Threads started and processes spawned in the body inherit the blocked signal (a child
    process keeps it across ``exec``), so they never see a Ctrl-C meant for the command. A
    SIGINT that arrives meanwhile is not lost: it stays pending and is delivered (as
    :class:`KeyboardInterrupt` in the main thread) when the body ends.

    The multiprocessing resource tracker is started first: starting it inside the body would
    unblock SIGINT in the thread that starts it.
    """
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    resource_tracker.ensure_running()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextlib.contextmanager
def sigint_deferred():
    """Hold a Ctrl-C back until the ``with`` body ends, then raise it (:class:`KeyboardInterrupt`):
    for a short write that would run on in another thread if the main thread were interrupted.
    Only in the main thread with Python's handler in place; elsewhere a no-op."""
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    caught = []
    signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if caught:
        raise KeyboardInterrupt


def end_child_processes() -> None:
    """At the end of a program: end and wait for the multiprocessing children that remain, run
    the finalizers of multiprocessing's locks and queues, then stop the resource tracker and
    wait for it.

    Spawning a process starts the tracker, which otherwise ends only after this process has
    exited (when it reads the end of its pipe), outliving the program for a moment. This is
    what multiprocessing does at exit anyway, done before the interpreter's exit so that the
    tracker can be waited for; a program calls it once, from the main thread, after closing
    its pools and clusters (what uses multiprocessing afterwards starts a new tracker).
    """
    if threading.current_thread() is not threading.main_thread():
        return
    gc.collect()  # the locks and queues of closed pools and clusters: unregistered now
    exit_function = getattr(mp_util, "_exit_function", None)
    if exit_function is not None:
        exit_function()
    tracker = getattr(resource_tracker, "_resource_tracker", None)
    stop = getattr(tracker, "_stop", None)
    if stop is None or getattr(tracker, "_pid", None) is None:
        return
    with contextlib.suppress(OSError, ChildProcessError):
        stop()
