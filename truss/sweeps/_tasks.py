"""The task of a sweep: one block of the grid, computed where the executor runs it.

:func:`run_block` is a top-level function of small, picklable arguments (the definition and
the block's index), so a process pool or a Dask worker receives a few kilobytes per task and
returns the block's arrays; nothing is written by the workers.
"""

from __future__ import annotations

from . import _rod, _truss
from ._blocks import block_slices
from ._definition import SweepDefinition

__all__ = ["family", "run_block"]


def family(d: SweepDefinition):
    """The module computing the points of ``d`` (:mod:`._truss` or :mod:`._rod`)."""
    return _truss if d.model == "truss" else _rod


def run_block(d: SweepDefinition, block: tuple, bshape: tuple, n_threads: int = 1) -> dict:
    """Compute ``block``: ``{"block", "values", "status", "messages"}`` (see
    :func:`truss.sweeps._truss.compute_block`)."""
    sl = block_slices(block, d.shape, bshape)
    out = family(d).compute_block(d, sl, n_threads)
    out["block"] = tuple(block)
    return out
