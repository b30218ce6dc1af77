"""Rectangular blocks of a sweep's grid: the unit of work, of storage and of resumption.

A block takes whole trailing dimensions (phase, then amplitude, ...) until it holds about the
requested number of points, so that a block is one zarr chunk of every variable and a task of
the executor. Blocks are numbered in C order of the block grid.
"""

from __future__ import annotations

import itertools
import math

__all__ = ["block_shape", "block_grid", "block_ids", "block_slices"]


def block_shape(shape: tuple[int, ...], target: int) -> tuple[int, ...]:
    """The block of at most ``max(target, 1)`` points (whole trailing dimensions first)."""
    out = [1] * len(shape)
    room = max(int(target), 1)
    for d in reversed(range(len(shape))):
        if room >= shape[d]:
            out[d] = shape[d]
            room //= shape[d]
        else:
            out[d] = max(room, 1)
            break
    return tuple(out)


def block_grid(shape, bshape) -> tuple[int, ...]:
    """Number of blocks along each dimension."""
    return tuple(math.ceil(n / b) for n, b in zip(shape, bshape, strict=True))


def block_ids(shape, bshape) -> list[tuple[int, ...]]:
    """Every block's index in the block grid, in C order."""
    return list(itertools.product(*(range(n) for n in block_grid(shape, bshape))))


def block_slices(block, shape, bshape) -> tuple[slice, ...]:
    """The grid slices covered by ``block`` (the last block of a dimension may be short)."""
    return tuple(
        slice(i * b, min((i + 1) * b, n)) for i, b, n in zip(block, bshape, shape, strict=True)
    )
