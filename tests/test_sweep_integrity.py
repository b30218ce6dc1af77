"""Stores that check themselves: a finished store damaged on disk (a data or status chunk
deleted, a chunk truncated, a checksum lost), then resumed, is repaired to the uninterrupted
result bit for bit, and the damaged blocks are reported as recomputed; metadata that cannot be
read is one line naming the store."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from truss import ParameterError
from truss.cli import main
from truss.sweeps import open_sweep, phase_grid, run_sweep, sweep, truss_definition

ARGS = ["sweep", "--rates", "0.05,0.3,1", "--gamma", "0,2", "--nphase", "2", "--chunk", "4"]
#: 12 points in blocks of (1, 1, 2, 2): blocks (0|1|2, 0, 0, 0), chunk files c/<i>/0/0/0.
N_POINTS, BLOCK = 12, 4


@pytest.fixture(scope="module")
def uninterrupted():
    """The sweep in memory in one block (another chunking than the store's)."""
    ds = sweep([0.05, 0.3, 1.0], phase=phase_grid(2), gamma=[0.0, 2.0], chunk=12, progress=False)
    assert (ds["status"] == 1).all()
    return ds


def _assert_same(a, b):
    assert sorted(a.data_vars) == sorted(b.data_vars)
    for k in a.data_vars:
        va, vb = a[k].values, b[k].values
        assert np.array_equal(va, vb, equal_nan=va.dtype.kind == "f"), k


def _sweep(store, capsys) -> tuple[int, dict | str]:
    status = main([*ARGS, "--out", str(store), "--json", "--no-progress"])
    cap = capsys.readouterr()
    return status, (json.loads(cap.out) if status == 0 else cap.err)


def _delete(rel):
    def damage(store: pathlib.Path):
        (store / rel).unlink()

    return damage


def _truncate(rel):
    def damage(store: pathlib.Path):
        chunk = store / rel
        chunk.write_bytes(chunk.read_bytes()[:7])

    return damage


@pytest.mark.parametrize(
    "damage",
    [
        _delete("max_abs_psi_a/c/1/0/0/0"),  # read back as the fill value NaN
        _delete("status/c/2/0/0/0"),  # read back as 0 (not computed)
        _truncate("t_snap/c/0/0/0/0"),  # cannot be decompressed
        _truncate("status/c/1/0/0/0"),
        _delete("block_checksum/c/1/0/0/0"),  # the block cannot be checked
    ],
    ids=[
        "data-chunk-deleted",
        "status-chunk-deleted",
        "data-truncated",
        "status-truncated",
        "checksum-deleted",
    ],
)
def test_a_damaged_block_is_recomputed(tmp_path, capsys, uninterrupted, damage):
    store = tmp_path / "s.zarr"
    status, first = _sweep(store, capsys)
    assert status == 0 and (first["computed"], first["reused"], first["recomputed"]) == (12, 0, 0)
    damage(store)
    status, again = _sweep(store, capsys)
    assert status == 0, again
    assert (again["computed"], again["reused"], again["recomputed"]) == (BLOCK, 8, BLOCK)
    assert again["failed"] == 0
    _assert_same(open_sweep(store).drop_vars("error_message"), uninterrupted)
    # repaired: the next run reuses everything
    status, third = _sweep(store, capsys)
    assert (third["computed"], third["reused"], third["recomputed"]) == (0, N_POINTS, 0)


def test_a_lost_coordinate_chunk_is_rewritten(tmp_path, capsys, uninterrupted):
    store = tmp_path / "s.zarr"
    assert _sweep(store, capsys)[0] == 0
    (store / "rate" / "c" / "0").unlink()
    status, again = _sweep(store, capsys)
    assert status == 0 and (again["reused"], again["recomputed"]) == (N_POINTS, 0)
    done = open_sweep(store)
    np.testing.assert_array_equal(done["rate"].values, uninterrupted["rate"].values)
    _assert_same(done.drop_vars("error_message"), uninterrupted)


@pytest.mark.parametrize("array", ["max_abs_psi_a", "status", "block_done"])
def test_garbled_metadata_is_one_line_naming_the_store(tmp_path, capsys, array):
    store = tmp_path / "s.zarr"
    assert _sweep(store, capsys)[0] == 0
    meta = store / array / "zarr.json"
    meta.write_text(meta.read_text()[:40])
    status, err = _sweep(store, capsys)
    assert status == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"--out {str(store)!r} is damaged" in err and repr(array) in err
    d = truss_definition(None, [0.05, 0.3, 1.0], phase_grid(2), 1e-3, [0.0, 2.0], None, {})
    with pytest.raises(ParameterError, match=f"the metadata of {array!r} cannot be read"):
        run_sweep(d, out=store, progress=False)
    assert not (store / ".vmtruss-writer").exists()  # the refused run released its lock
