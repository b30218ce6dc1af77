"""Sweeps on Dask: a LocalCluster on loopback (2 single-threaded worker processes) gives the
arrays of the local executor, truss and rod; the scheduler option is checked."""

from __future__ import annotations

import socket
import subprocess
import sys

import numpy as np
import pytest

from truss import ParameterError, rod
from truss.sweeps import DaskExecutor, as_executor, phase_grid, rod_sweep, sweep


@pytest.fixture(scope="module")
def cluster():
    ex = DaskExecutor(None, n_workers=2)
    yield ex
    ex.close()


def _assert_same(a, b):
    assert sorted(a.data_vars) == sorted(b.data_vars)
    for k in a.data_vars:
        va, vb = a[k].values, b[k].values
        assert np.array_equal(va, vb, equal_nan=va.dtype.kind == "f"), k


def test_truss_local_and_dask_identical(cluster, capsys):
    kw = dict(phase=phase_grid(3), dalpha=[1e-3, 2e-3], gamma=[0.0, 1.0], chunk=6)
    local = sweep([0.05, 0.2, 1.0], progress=False, **kw)
    dask = sweep([0.05, 0.2, 1.0], scheduler=cluster, progress=True, **kw)
    _assert_same(local, dask)
    info = cluster.describe()
    assert info["executor"] == "dask" and info["n_workers"] == 2
    err = capsys.readouterr().err
    assert "36/36" in err  # the bar advanced to the end as blocks came back


def test_rod_local_and_dask_identical(cluster):
    arch = rod.ArchSpec(n_nodes=21)
    kw = dict(
        rate=[0.5, 2.0],
        dalpha=[0.05],
        force=[0.0, 1.5],
        phase=[0.0, np.pi],
        error_estimate=False,
        progress=False,
        chunk=2,
    )
    local = rod_sweep(arch, rod.Protocol(window="snap"), n_workers=2, **kw)
    dask = rod_sweep(arch, rod.Protocol(window="snap"), scheduler=cluster, **kw)
    _assert_same(local, dask)


@pytest.mark.parametrize("bad", ["foo", "local:0", "local:x", "tcp://", "tcp://host", "http://a:1"])
def test_bad_scheduler_names_the_option(bad, capsys):
    from truss.cli import main

    assert main(["sweep", "--rates", "0.1", "--scheduler", bad, "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--scheduler" in err and "tcp://HOST:PORT" in err
    with pytest.raises(ParameterError, match="scheduler"):
        as_executor(bad)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_is_a_user_error():
    code = "import sys; from truss.cli import main; sys.exit(main())"
    address = f"tcp://127.0.0.1:{_free_port()}"
    # a hang would run into the subprocess timeout (a hang guard, 600 s); the connection
    # itself gives up after 5 s
    res = subprocess.run(
        [sys.executable, "-c", code, "sweep", "--rates", "0.1", "--scheduler", address],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "no Dask scheduler answered" in res.stderr
    assert address in res.stderr
