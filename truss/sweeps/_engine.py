"""Running a sweep definition into a store: only the blocks not yet done, on any executor."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from ..files import now
from ..validation import as_int_in_range
from ._blocks import block_ids, block_shape, block_slices
from ._budget import check_size
from ._definition import SweepDefinition
from ._executors import as_executor
from ._extras import require_store
from ._store import SweepStore
from ._tasks import family

__all__ = ["run_sweep", "SweepRun"]


@dataclass
class SweepRun:
    """What one invocation of :func:`run_sweep` did.

    Attributes
    ----------
    store : SweepStore or MemoryStore
        The store (``store.path`` is None for an in-memory sweep).
    n_points : int
        Points of the grid.
    computed : int
        Points computed by this invocation (failed ones included).
    reused : int
        Points found already done in the store, their checksums verified (not computed again).
    recomputed : int
        Points of blocks marked done whose data failed their checksum (a chunk missing,
        truncated or changed) and were computed again (included in ``computed``).
    failed : int
        Points of this invocation that failed (their message is in ``error_message``), plus
        the points of blocks whose task itself failed (left not done, so a rerun retries them).
    failed_total : int
        Points recorded as failed in the whole store.
    seconds : float
        Wall time of the invocation.
    executor : dict
        The executor's description.
    task_errors : list of str
        Messages of the tasks that failed as a whole (a lost worker, ...).
    """

    store: SweepStore
    n_points: int
    computed: int = 0
    reused: int = 0
    recomputed: int = 0
    failed: int = 0
    failed_total: int = 0
    seconds: float = 0.0
    executor: dict = field(default_factory=dict)
    task_errors: list = field(default_factory=list)
    first_failure: str | None = None

    def dataset(self):
        """The sweep's :class:`xarray.Dataset`, in memory."""
        return self.store.dataset()

    def summary(self) -> dict:
        """JSON-able counts, store, executor and timing."""
        return {
            "store": None if self.store.path is None else str(self.store.path),
            "n_points": self.n_points,
            "computed": self.computed,
            "reused": self.reused,
            "recomputed": self.recomputed,
            "failed": self.failed,
            "failed_total": self.failed_total,
            "seconds": self.seconds,
            "throughput_runs_per_s": (self.computed / self.seconds) if self.seconds > 0 else None,
            "block_shape": list(self.store.block_shape),
            "executor": self.executor,
            "task_errors": self.task_errors,
            "first_failure": self.first_failure,
        }


def run_sweep(
    definition: SweepDefinition,
    *,
    out=None,
    executor=None,
    n_workers: int | None = None,
    chunk: int | None = None,
    progress: bool = True,
    name: str = "out",
    max_points: int | None = None,
) -> SweepRun:
    """Compute the points of ``definition`` that the store at ``out`` does not hold yet.

    Parameters
    ----------
    definition : SweepDefinition
    out : str or path-like, optional
        The zarr store (a folder; needs the ``sweeps`` extra). A new one is created; an
        existing one must hold the same definition (else :class:`~truss.ParameterError`) and
        only its missing blocks are computed: a block marked done is read back and compared
        with its checksum first, and computed again if its data are missing, truncated or
        changed (counted in ``recomputed``). None: in memory.
    executor : LocalExecutor, DaskExecutor or str, optional
        Where to compute (:func:`truss.sweeps.as_executor`: ``"local"``, ``"local:N"``,
        ``"tcp://HOST:PORT"``); default local. An executor given as a string is closed at the
        end; an executor object is left open for the caller.
    n_workers : int, optional
        Local threads/processes (default ``os.cpu_count()``).
    chunk : int, optional
        Points per block (task and storage chunk) of a new store; default the executor's
        (:meth:`LocalExecutor.default_chunk`: for the compiled truss batch 256 to 2048 points,
        about 16 blocks locally and four per worker thread on Dask; 4 for the SciPy reference
        and the rod). An existing store keeps its own.
    progress : bool
        A tqdm progress bar over the points to compute (advances as blocks finish).
    name : str
        How ``out`` is named in error messages (``"--out"`` on the command line).
    max_points : int, optional
        The size budget (:func:`truss.sweeps._budget.check_size`; default 10⁷ truss points,
        10⁵ rod points).

    Raises
    ------
    ParameterError
        A sweep over the budget, a different sweep in ``out``, a damaged store's metadata, or
        a missing optional library (:class:`~truss.sweeps._extras.MissingExtraError`), before
        anything is computed.
    """
    t0 = time.perf_counter()
    d = definition
    check_size(d.model, dict(zip(d.dims, d.shape, strict=True)), max_points)
    if out is not None:
        require_store(f"{name} {str(out)!r}")
    own = not hasattr(executor, "run")
    ex = as_executor(executor, n_workers=n_workers, name="scheduler") if own else executor
    try:
        chunk = ex.default_chunk(d) if chunk is None else chunk
        chunk = as_int_in_range("chunk", chunk, 1, 10_000_000)
        store = SweepStore.open(out, d, block_shape(d.shape, chunk), name=name)
    except BaseException:
        if own:
            ex.close()
        raise
    started = now()
    try:
        run = SweepRun(store, d.n_points)
        todo = _plan(run, store)
        run.executor = ex.describe()
        if todo:
            _compute(run, ex, todo, progress)
        run.failed_total = store.n_failed()
        run.seconds = time.perf_counter() - t0
        store.record_invocation(
            {
                "started": started,
                "finished": now(),
                "seconds": run.seconds,
                "computed": run.computed,
                "reused": run.reused,
                "recomputed": run.recomputed,
                "failed": run.failed,
                **{f"executor_{k}": v for k, v in run.executor.items()},
            }
        )
    finally:
        store.release()
        if own:
            ex.close()
    return run


def _plan(run: SweepRun, store) -> list:
    """The blocks to compute: those not done, and those done whose data fail their checksum
    (their done mark is cleared first); sets ``run.reused`` and ``run.recomputed``."""
    d = store.definition
    done = store.done_blocks()
    blocks = block_ids(d.shape, store.block_shape)
    damaged = set(store.verify([b for b in blocks if done[b]]))
    if damaged:
        store.mark_pending(sorted(damaged))
    run.reused = int(sum(store.n_points(b) for b in blocks if done[b] and b not in damaged))
    run.recomputed = int(sum(store.n_points(b) for b in damaged))
    return [b for b in blocks if not done[b] or b in damaged]


def _compute(run: SweepRun, ex, todo: list, progress: bool) -> None:
    """Compute ``todo`` on ``ex`` and write each block as it arrives."""
    from tqdm.auto import tqdm  # lazy: tqdm.auto loads IPython's widgets where installed

    store, d = run.store, run.store.definition
    bshape = store.block_shape
    written = 0
    n_todo = int(sum(store.n_points(b) for b in todo))
    desc = f"sweep ({d.model}, {run.executor['executor']})"
    with tqdm(total=n_todo, disable=not progress, desc=desc, unit="run") as bar:
        for b, result, exc in ex.run(d, todo, bshape):
            n = store.n_points(b)
            if exc is not None:
                run.failed += n
                run.task_errors.append(f"block {list(b)}: {type(exc).__name__}: {exc}")
            else:
                store.write_block(result)
                written += 1
                _hold_if_asked(written)
                run.computed += n
                bad = np.asarray(result["status"]) == 2
                run.failed += int(bad.sum())
                if bad.any() and run.first_failure is None:
                    run.first_failure = _first_failure(d, bshape, result)
            bar.update(n)


#: Testing hook: after writing this many blocks the sweep stops and waits to be killed, so a
#: test can kill it at a known point (a store with exactly these blocks done).
HOLD_ENV = "VMTRUSS_SWEEP_HOLD_AFTER_BLOCKS"


def _hold_if_asked(written: int) -> None:
    text = os.environ.get(HOLD_ENV)
    if text and written == int(text):
        while True:  # until killed
            time.sleep(3600)


def _first_failure(d, bshape, result) -> str:
    i, msg = min(result["messages"].items())
    sl = block_slices(result["block"], d.shape, bshape)
    local = np.unravel_index(int(i), tuple(s.stop - s.start for s in sl))
    index = tuple(int(s.start + k) for s, k in zip(sl, local, strict=True))
    return f"{family(d).locate(d, index)}: {msg}"
