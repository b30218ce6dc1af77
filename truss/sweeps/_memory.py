"""The in-memory store of a sweep without ``out=``: numpy arrays, no optional library.

It has the layout and the methods of the zarr store (:class:`~truss.sweeps.SweepStore`), and
its :meth:`MemoryStore.dataset` equals the dataset loaded from a zarr store of the same sweep
(same variables, coordinates, dtypes and attributes), so a sweep computed in memory is the one
a store would give.
"""

from __future__ import annotations

import json

import numpy as np

from ._blocks import block_slices
from ._definition import SweepDefinition
from ._layout import (
    BOOKKEEPING,
    STATUS,
    bookkeeping,
    coordinates,
    grid_arrays,
    json_round_trip,
    store_attrs,
)

__all__ = ["MemoryStore"]


class MemoryStore:
    """A sweep's arrays in memory (``path`` is None).

    Parameters
    ----------
    definition : SweepDefinition
    bshape : tuple of int
        The block shape.
    """

    path = None

    def __init__(self, definition: SweepDefinition, bshape):
        self.definition = definition
        self.block_shape = tuple(int(b) for b in bshape)
        self._coords = coordinates(definition)
        self._specs = grid_arrays(definition, self.block_shape) + bookkeeping(
            definition, self.block_shape
        )
        self._arrays = {
            s.name: np.full(s.shape, s.fill, dtype=object if s.dtype is str else s.dtype)
            for s in self._specs
        }
        self.attrs = store_attrs(definition, self.block_shape)

    def release(self) -> None:
        """Nothing to release (the zarr store's writer lock has no in-memory counterpart)."""

    def verify(self, blocks) -> list:
        """Blocks whose data do not match their checksum: none in memory."""
        return []

    def mark_pending(self, blocks) -> None:
        for b in blocks:
            self._arrays["block_done"][b] = 0

    def done_blocks(self) -> np.ndarray:
        """``block_done`` as a bool array over the block grid."""
        return self._arrays["block_done"] == 1

    def n_points(self, block) -> int:
        """Points of ``block``."""
        sl = block_slices(block, self.definition.shape, self.block_shape)
        return int(np.prod([s.stop - s.start for s in sl]))

    def n_failed(self) -> int:
        """Points recorded as failed."""
        return int(np.sum(self._arrays["status"] == STATUS["failed"]))

    def write_block(self, result: dict) -> None:
        """Store a computed block: variables, status and messages, then its done mark."""
        block = tuple(result["block"])
        sl = block_slices(block, self.definition.shape, self.block_shape)
        for key, value in result["values"].items():
            self._arrays[key][sl] = value
        self._arrays["status"][sl] = result["status"]
        messages = self._arrays["error_message"][sl]
        messages[...] = ""
        for i, msg in result["messages"].items():
            messages[np.unravel_index(int(i), messages.shape)] = str(msg)
        self._arrays["block_done"][block] = 1

    def record_invocation(self, record: dict) -> None:
        """Append ``record`` (JSON-able) to the ``invocations`` attribute."""
        self.attrs["invocations"] = [*self.attrs["invocations"], record]

    def dataset(self, *, keep_bookkeeping: bool = False):
        """The sweep as an :class:`xarray.Dataset` (as :meth:`SweepStore.dataset` gives it)."""
        import xarray as xr  # lazy import of a heavy dependency (xarray loads pandas)

        coords, data = {}, {}
        for s in self._coords:
            var = xr.Variable(s.dims, s.values.copy(), json_round_trip(s.attrs))
            (coords if s.dims == (s.name,) else data)[s.name] = var
        for s in self._specs:
            if s.name in BOOKKEEPING and not keep_bookkeeping:
                continue
            data[s.name] = xr.Variable(
                s.dims, self._arrays[s.name].copy(), json_round_trip(s.attrs)
            )
        attrs = json_round_trip(self.attrs)
        for key in ("invocations", "provenance"):
            attrs[key] = json.dumps(attrs[key])
        # in name order, as the zarr store lists its arrays
        coords = {k: coords[k] for k in sorted(coords)}
        return xr.Dataset({k: data[k] for k in sorted(data)}, coords=coords, attrs=attrs)
