"""Executors of a sweep: where the blocks are computed.

* :class:`LocalExecutor` (the default): embedded, nothing to start. The compiled truss batch
  runs one block at a time on ``n_workers`` C++ threads; rod blocks run on ``n_workers``
  Python threads (the rod's time loop releases the GIL); the SciPy reference path runs in a
  pool of ``n_workers`` processes (which die with the sweep, even after SIGKILL, on Linux).
* :class:`DaskExecutor`: a Dask ``distributed`` cluster, either one already running
  (``tcp://HOST:PORT``) or a :class:`distributed.LocalCluster` of ``n_workers`` single-threaded
  worker processes started for the sweep and closed after it. Dask is imported only here.

Both yield ``(block, result, error)`` as blocks finish, in whatever order; the caller writes
them. The numbers of a block do not depend on the executor, the order or the worker.
"""

from __future__ import annotations

import ctypes
import logging
import multiprocessing as mp
import os
import re
import signal
import sys
import threading
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed

from ..processes import sigint_blocked
from ..validation import ParameterError, as_int_in_range
from ._extras import require_dask
from ._tasks import run_block

__all__ = ["LocalExecutor", "DaskExecutor", "as_executor", "parse_scheduler", "SCHEDULER_FORMS"]

SCHEDULER_FORMS = "'local' (embedded), 'local:N' (a Dask LocalCluster of N workers, 1..256) or "
SCHEDULER_FORMS += "'tcp://HOST:PORT' (a running Dask scheduler)"
#: Seconds to wait for a Dask scheduler before giving up.
CONNECT_TIMEOUT: float = 5.0


def _die_with_parent(parent_pid: int) -> None:
    """Initializer of the local worker processes: make each worker die with the process that
    started it, even when that one is killed with SIGKILL (which runs no cleanup and would
    otherwise leave the workers blocked on their queue forever).

    On Linux the kernel sends the worker SIGKILL when its parent exits
    (``prctl(PR_SET_PDEATHSIG, SIGKILL)``; strictly, when the parent *thread* that started the
    worker exits, which is the thread running the sweep, alive as long as the pool). Elsewhere
    this is a no-op.
    """
    if not sys.platform.startswith("linux"):
        return
    try:
        pr_set_pdeathsig = 1  # <linux/prctl.h>
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):  # no libc prctl: keep the default behaviour
        return
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


#: Points per block by default: thousands for the compiled truss batch (scheduling overhead
#: small against the runs), a few for the SciPy reference and the rod (balanced tasks).
DEFAULT_BLOCK = {"fast": 2048, "reference": 4, "rod": 4}
#: Smallest default block of the compiled batch (a task of about 10 ms or more).
MIN_FAST_BLOCK = 256
#: Blocks of a local compiled sweep by default (the progress bar's steps).
LOCAL_BLOCKS = 16


def _kind(definition) -> str:
    return "rod" if definition.model == "rod" else definition.template.method


class LocalExecutor:
    """Blocks on this machine.

    Parameters
    ----------
    n_workers : int, optional
        Threads or processes (default ``os.cpu_count()``).
    """

    name = "local"

    def __init__(self, n_workers: int | None = None):
        n = (os.cpu_count() or 1) if n_workers is None else n_workers
        self.n_workers = as_int_in_range("n_workers", n, 1, 1024)

    def describe(self) -> dict:
        return {"executor": "local", "n_workers": self.n_workers}

    def default_chunk(self, definition) -> int:
        """Points per block of a new store: for the compiled truss batch (whose blocks run one
        after the other, each on all ``n_workers`` threads) about :data:`LOCAL_BLOCKS` blocks,
        so that the progress bar moves, of :data:`MIN_FAST_BLOCK` to 2048 points;
        :data:`DEFAULT_BLOCK` otherwise."""
        kind = _kind(definition)
        if kind != "fast":
            return DEFAULT_BLOCK[kind]
        per = -(-definition.n_points // LOCAL_BLOCKS)
        return max(MIN_FAST_BLOCK, min(DEFAULT_BLOCK["fast"], per))

    def plan(self, definition) -> tuple[str, int, int]:
        """``(kind, concurrent blocks, threads per block)`` for ``definition``."""
        if definition.model == "truss" and definition.template.method == "fast":
            return "serial", 1, self.n_workers
        if definition.model == "truss":
            return "processes", self.n_workers, 1
        return "threads", self.n_workers, 1

    def run(self, definition, blocks, bshape):
        kind, n_conc, n_threads = self.plan(definition)
        if kind == "serial" or n_conc == 1 or len(blocks) == 1:
            for b in blocks:
                try:
                    yield b, run_block(definition, b, bshape, n_threads), None
                except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
                    yield b, None, exc
            return
        with sigint_blocked():  # the workers (spawned at submit) never see a Ctrl-C
            pool = _pool(kind, n_conc)
            futures = {pool.submit(run_block, definition, b, bshape, n_threads): b for b in blocks}
        try:
            for fut in as_completed(futures):
                exc = fut.exception()
                yield futures[fut], (None if exc else fut.result()), exc
        except BaseException:  # interrupted, or the caller stopped: end the workers now
            _stop_pool(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    def close(self) -> None:
        pass


def _pool(kind: str, n: int):
    """A pool of ``n`` threads, or of ``n`` spawned processes that die with this one."""
    if kind != "processes":
        return ThreadPoolExecutor(max_workers=n)
    return ProcessPoolExecutor(
        max_workers=n,
        mp_context=mp.get_context("spawn"),
        initializer=_die_with_parent,
        initargs=(os.getpid(),),
    )


def _stop_pool(pool) -> None:
    """Cancel what has not started and end a process pool's workers without waiting for their
    blocks (threads cannot be ended: a thread pool finishes its running blocks)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())  # shutdown forgets them
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        proc.terminate()
    for proc in procs:
        proc.join()


class DaskExecutor:
    """Blocks on a Dask ``distributed`` cluster.

    Parameters
    ----------
    address : str, optional
        ``tcp://HOST:PORT`` of a running scheduler (its workers need the toolkit installed, at
        the same version); None starts a :class:`distributed.LocalCluster`.
    n_workers : int
        Worker processes of the LocalCluster (one thread each).
    name : str
        How the scheduler is named in messages (``"--scheduler"`` on the command line).

    Raises
    ------
    ParameterError
        If no scheduler answers, or (:class:`~truss.sweeps._extras.MissingExtraError`) Dask is
        not installed (the ``sweeps`` extra).
    """

    name = "dask"

    def __init__(self, address: str | None = None, n_workers: int = 2, *, name="scheduler"):
        spec = address if address is not None else f"local:{n_workers}"
        require_dask(f"{name} {spec!r}")
        import distributed  # lazy import of an optional heavy dependency (the sweeps extra)

        self.address = address
        self.n_workers = n_workers
        self._cluster = None
        self.client = None
        try:
            self._cluster, self.client = _start_in_thread(distributed, address, n_workers)
        except (OSError, TimeoutError) as exc:
            raise ParameterError(
                f"{name} {address!r}: no Dask scheduler answered within {CONNECT_TIMEOUT:g} s "
                f"({type(exc).__name__}); start one with `dask scheduler` and workers with "
                f"`dask worker {address}`"
            ) from None

    def describe(self) -> dict:
        import dask  # lazy import of an optional heavy dependency (the sweeps extra)
        import distributed  # lazy import of an optional heavy dependency (the sweeps extra)

        info = self.client.scheduler_info()
        workers = info.get("workers", {})
        return {
            "executor": "dask",
            "scheduler": self.address or f"LocalCluster({self.n_workers} workers)",
            "n_workers": len(workers),
            "threads": int(sum(w.get("nthreads", 1) for w in workers.values())),
            "dask": dask.__version__,
            "distributed": distributed.__version__,
        }

    def default_chunk(self, definition) -> int:
        """Points per block of a new store: for the compiled truss batch about four blocks per
        worker thread (between :data:`MIN_FAST_BLOCK` and 2048 points), so the workers share
        the grid; :data:`DEFAULT_BLOCK` otherwise."""
        kind = _kind(definition)
        if kind != "fast":
            return DEFAULT_BLOCK[kind]
        threads = max(1, self.describe()["threads"])
        per = -(-definition.n_points // (4 * threads))
        return max(MIN_FAST_BLOCK, min(DEFAULT_BLOCK["fast"], per))

    def run(self, definition, blocks, bshape):
        import distributed  # lazy import of an optional heavy dependency (the sweeps extra)

        futs = [self.client.submit(run_block, definition, b, bshape, 1, pure=False) for b in blocks]
        where = {f.key: b for f, b in zip(futs, blocks, strict=True)}
        done = distributed.as_completed(futs)
        del futs  # each result is released once written
        try:
            for fut in done:
                b = where[fut.key]
                try:
                    yield b, fut.result(), None
                except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
                    yield b, None, exc
                fut.release()
        finally:
            for fut in list(done.futures):
                fut.cancel()

    def close(self) -> None:
        """Close the client and (a LocalCluster) the cluster, waiting for its workers."""
        _close(self._cluster, self.client)
        self._cluster = self.client = None


def _close(cluster, client) -> None:
    try:
        if client is not None:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


def _connect(distributed, address, n_workers):
    """``(cluster, client)``: a new LocalCluster and its client (``address`` None) or
    ``(None, client)`` of the scheduler at ``address``; nothing left open on error."""
    cluster = client = None
    try:
        if address is None:
            cluster = distributed.LocalCluster(
                n_workers=n_workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.CRITICAL,  # task errors come back as results
            )
        client = distributed.Client(cluster or address, timeout=f"{CONNECT_TIMEOUT}s")
    except BaseException:
        _close(cluster, client)
        raise
    return cluster, client


def _start_in_thread(distributed, address, n_workers):
    """:func:`_connect` in a thread started with SIGINT blocked, so that Dask's event loop and
    the worker processes it spawns never see a Ctrl-C; the calling (main) thread waits and
    stays interruptible. Interrupted, it waits for the start to end, closes what it started
    and raises :class:`KeyboardInterrupt`."""
    box: dict = {}

    def target():
        try:
            box["value"] = _connect(distributed, address, n_workers)
        except BaseException as exc:  # noqa: BLE001 - re-raised by the caller's thread
            box["error"] = exc

    with sigint_blocked():
        thread = threading.Thread(target=target, name="dask-start", daemon=True)
        thread.start()
    try:
        while thread.is_alive():
            thread.join(0.1)
    except KeyboardInterrupt:
        thread.join()
        if "value" in box:
            _close(*box["value"])
        raise
    if "error" in box:
        raise box["error"]
    return box["value"]


def parse_scheduler(spec, *, name: str = "scheduler") -> tuple[str, object]:
    """``("local", None)``, ``("local-cluster", N)`` or ``("tcp", address)`` of a scheduler
    text, without starting anything.

    Raises
    ------
    ParameterError
        Naming ``name`` and the accepted forms.
    """
    text = "local" if spec is None else str(spec).strip()
    if text == "local":
        return "local", None
    m = re.fullmatch(r"local:(\d+)", text)
    if m:
        n = int(m.group(1))
        if not 1 <= n <= 256:
            raise ParameterError(f"{name} must be {SCHEDULER_FORMS} (got {text!r}: N out of range)")
        return "local-cluster", n
    m = re.fullmatch(r"tcp://([A-Za-z0-9.\-_]+|\[[0-9A-Fa-f:]+\]):(\d{1,5})", text)
    if m and 0 < int(m.group(2)) < 65536:
        return "tcp", text
    raise ParameterError(f"{name} must be {SCHEDULER_FORMS} (got {text!r})")


def as_executor(spec=None, *, n_workers: int | None = None, name: str = "scheduler"):
    """The executor named by ``spec``: an executor object (returned as is), None or
    ``"local"`` (:class:`LocalExecutor` with ``n_workers``), ``"local:N"`` (a Dask
    LocalCluster of N workers) or ``"tcp://HOST:PORT"`` (see :func:`parse_scheduler`).
    """
    if isinstance(spec, LocalExecutor | DaskExecutor):
        return spec
    kind, arg = parse_scheduler(spec, name=name)
    if kind == "local":
        return LocalExecutor(n_workers)
    if kind == "local-cluster":
        return DaskExecutor(None, arg, name=name)
    return DaskExecutor(arg, name=name)
