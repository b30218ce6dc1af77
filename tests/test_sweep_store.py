"""Resumable sweep stores: kill and resume, nothing computed twice, definitions checked,
failures recorded, NetCDF export, blocks independent of the chunking."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from truss import ParameterError
from truss.sweeps import (
    export_netcdf,
    load_netcdf,
    open_sweep,
    phase_grid,
    run_sweep,
    sweep,
    truss_definition,
)

KILL_ARGS = ["--rates", "0.05:1:12", "--gamma", "0,1", "--nphase", "2", "--chunk", "4"]

#: Hang guard of each subprocess and wait (seconds): far above what a correct run takes even on
#: a busy machine; only a hang reaches it. No test measures how long a command takes.
TIMEOUT = 600


def _vmtruss(*args):
    return [sys.executable, "-c", "import sys; from truss.cli import main; sys.exit(main())", *args]


def _assert_same(a: xr.Dataset, b: xr.Dataset, skip=()):
    assert sorted(a.data_vars) == sorted(b.data_vars)
    for k in a.data_vars:
        if k in skip:
            continue
        va, vb = a[k].values, b[k].values
        nan = va.dtype.kind == "f"
        assert np.array_equal(va, vb, equal_nan=nan), k


def _done_count(store) -> int:
    g = xr.open_zarr(store, chunks=None)
    return int(g["block_done"].values.sum())


def test_killed_sweep_resumes_to_the_uninterrupted_result(tmp_path):
    store = tmp_path / "s.zarr"
    env = dict(os.environ, VMTRUSS_SWEEP_HOLD_AFTER_BLOCKS="5")
    cmd = _vmtruss("sweep", *KILL_ARGS, "--out", str(store), "--no-progress", "--json")
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + TIMEOUT  # a hang guard: ends at 5 blocks
        while time.monotonic() < deadline and proc.poll() is None:
            if store.exists() and _done_count(store) >= 5:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()[1].decode()
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=TIMEOUT)
    # the killed store is readable: 5 of the 12 blocks done, the rest pending (NaN, status 0)
    half = xr.open_zarr(store).load()
    assert int(half["block_done"].sum()) == 5
    assert int((half["status"] == 1).sum()) == 5 * 4
    assert int((half["status"] == 0).sum()) == 48 - 5 * 4
    assert np.isnan(half["max_abs_psi_a"].values[half["status"].values == 0]).all()
    # resuming computes exactly the missing points
    res = subprocess.run(
        _vmtruss("sweep", *KILL_ARGS, "--out", str(store), "--no-progress", "--json"),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert (summary["computed"], summary["reused"], summary["failed"]) == (28, 20, 0)
    # a finished sweep computes nothing
    again = run_sweep(_kill_definition(), out=store, progress=False)
    assert (again.computed, again.reused) == (0, 48)
    # the result equals an uninterrupted run (in memory, other chunking)
    whole = sweep(
        np.linspace(0.05, 1, 12), phase=phase_grid(2), gamma=[0.0, 1.0], progress=False, chunk=48
    )
    done = open_sweep(store)
    _assert_same(done.drop_vars("error_message"), whole)
    assert len(json.loads(done.attrs["invocations"])) == 2  # the killed one left no record


def _kill_definition():
    return truss_definition(
        None, np.linspace(0.05, 1, 12), phase_grid(2), 1e-3, [0.0, 1.0], None, {}
    )


def test_changed_definition_is_refused(tmp_path):
    store = tmp_path / "s.zarr"
    d = truss_definition(None, [0.1, 0.2], [0.0], 1e-3, [0.0], None, {})
    run_sweep(d, out=store, progress=False)
    other = truss_definition(None, [0.1, 0.2], [0.0], 1e-3, [0.0], None, {"rtol": 1e-9})
    with pytest.raises(ParameterError, match=r"different sweep.*template\.rtol"):
        run_sweep(other, out=store, progress=False)
    not_a_store = tmp_path / "x.zarr"
    not_a_store.mkdir()
    (not_a_store / "junk").write_text("")
    with pytest.raises(ParameterError, match="not a vmtruss sweep store"):
        run_sweep(d, out=not_a_store, progress=False)


def test_blocks_do_not_depend_on_the_chunking():
    # per point the same compiled run whatever the block it is in (and its threads)
    kw = dict(phase=phase_grid(3), dalpha=[1e-3, -2e-3], gamma=[0.5, 2.0], progress=False)
    a = sweep([0.05, 0.3, 1.0], chunk=1, n_workers=1, **kw)
    b = sweep([0.05, 0.3, 1.0], chunk=36, n_workers=2, **kw)
    _assert_same(a, b)


def test_netcdf_export_round_trip(tmp_path):
    d = truss_definition(None, [0.1, 0.4], phase_grid(2), 1e-3, [1.0], None, {})
    run_sweep(d, out=tmp_path / "e.zarr", progress=False)
    path = export_netcdf(tmp_path / "e.zarr", tmp_path / "e.nc")
    back = load_netcdf(path)
    zarr_ds = open_sweep(tmp_path / "e.zarr")
    for k in ("max_abs_psi_a", "max_abs_psi_a_error", "amplification", "status", "t_snap"):
        np.testing.assert_array_equal(back[k].values, zarr_ds[k].values)
        assert back[k].attrs == zarr_ds[k].attrs
    assert back.attrs["sweep_definition_sha256"] == d.digest
    prov = json.loads(back.attrs["provenance"])
    assert prov["vmtruss_version"] and "zarr" in prov["libraries"]


def test_local_sweep_does_not_import_distributed():
    code = (
        "import sys, truss.sweeps as s; s.sweep([0.1], progress=False); "
        "print('distributed' in sys.modules)"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=TIMEOUT
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "False"


def test_a_store_being_written_is_refused(tmp_path):
    store = tmp_path / "s.zarr"
    d = truss_definition(None, [0.1], [0.0], 1e-3, [0.0], None, {})
    run_sweep(d, out=store, progress=False)
    assert not (store / ".vmtruss-writer").exists()  # released when the sweep ended
    # another process takes the store's writer lock and is killed while holding it
    code = (
        "import sys, time; from truss.sweeps._lock import WriterLock; "
        f"lock = WriterLock({str(store)!r}).acquire(); print('locked', flush=True); time.sleep(60)"
    )
    other = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert other.stdout.readline().strip() == "locked"
        assert (store / ".vmtruss-writer").read_text().strip() == str(other.pid)
        with pytest.raises(ParameterError, match=f"being written by process {other.pid}"):
            run_sweep(d, out=store, progress=False)
    finally:
        other.kill()  # alive until here, however slow the machine
        other.wait()
    # the writer is gone (SIGKILL: no cleanup, its pid file is left): its lock is taken over
    assert (store / ".vmtruss-writer").exists()
    assert run_sweep(d, out=store, progress=False).reused == 1
    assert not (store / ".vmtruss-writer").exists()
