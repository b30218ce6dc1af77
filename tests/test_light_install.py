"""The light install: ``import truss`` loads no heavy library, in-memory sweeps need no optional
library, and stores, NetCDF files and Dask executors without the ``sweeps`` extra fail with one
line naming the extra, before anything is computed or written."""

from __future__ import annotations

import importlib
import json
import re
import subprocess
import sys
import tomllib

import numpy as np
import pytest
import xarray as xr

from truss import ParameterError, sweeps
from truss.cli import main
from truss.sweeps import MissingExtraError

#: Libraries that `import truss` must not load.
HEAVY = ("sympy", "matplotlib", "dask", "distributed", "zarr", "xarray", "h5py")
#: The optional libraries of the sweeps extra.
OPTIONAL = ("zarr", "filelock", "dask", "distributed", "h5py", "h5netcdf")
EXTRA = 'pip install "vmtruss[sweeps]"'


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)


def test_import_truss_loads_no_heavy_library():
    code = (
        "import sys, json\nimport truss\n"
        f"heavy = {HEAVY!r}\n"
        "first = [m for m in heavy if m in sys.modules]\n"
        "import truss.sweeps, truss.cli, truss.files\n"
        "then = [m for m in heavy if m in sys.modules]\n"
        "print(json.dumps([first, then]))\n"
    )
    res = _python(code)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout) == [[], []]


def test_in_memory_sweeps_need_no_optional_library(tmp_path):
    # every optional library made unimportable: the in-memory API and CLI still work
    code = (
        f"import sys\nfor m in {OPTIONAL!r}:\n    sys.modules[m] = None\n"
        "import json\nfrom truss import sweeps\nfrom truss.cli import main\n"
        "ds = sweeps.sweep([0.1, 0.5], phase=sweeps.phase_grid(2), gamma=[0, 1], "
        "progress=False)\n"
        "assert ds['max_abs_psi_a'].shape == (2, 1, 2, 2) and (ds['status'] == 1).all()\n"
        "status = main(['sweep', '--rates', '0.1,0.5', '--nphase', '2', '--json'])\n"
        f"print(json.dumps([status, [m for m in {OPTIONAL!r} if sys.modules.get(m)]]))\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path
    )
    assert res.returncode == 0, res.stderr
    last = res.stdout.strip().splitlines()[-1]
    assert json.loads(last) == [0, []]
    assert list(tmp_path.iterdir()) == []


def _no_computing(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a block was computed")

    monkeypatch.setattr("truss.sweeps._executors.run_block", refuse)


@pytest.fixture
def block(monkeypatch):
    """``block(name)``: make the optional library ``name`` unimportable for one test. Every
    optional library is imported first (they are test dependencies: a missing one fails
    here), so that one imported while another is blocked keeps no broken state afterwards."""
    for name in OPTIONAL:
        importlib.import_module(name)

    def hide(name):
        monkeypatch.setitem(sys.modules, name, None)

    return hide


@pytest.mark.parametrize(
    "missing, options, named",
    [
        ("zarr", ["--out", "s.zarr"], "--out 's.zarr' needs the optional store libraries (zarr"),
        ("filelock", ["--out", "s.zarr"], "--out 's.zarr' needs the optional store libraries"),
        ("h5netcdf", ["--out", "s.nc"], "--out 's.nc' needs the optional NetCDF libraries"),
        ("h5py", ["--export", "e.nc"], "--export 'e.nc' needs the optional NetCDF libraries"),
        (
            "distributed",
            ["--scheduler", "local:2"],
            "--scheduler 'local:2' needs the optional Dask libraries (distributed",
        ),
    ],
)
def test_cli_without_the_extra_is_one_line_and_writes_nothing(
    tmp_path, monkeypatch, capsys, block, missing, options, named
):
    monkeypatch.chdir(tmp_path)
    block(missing)
    _no_computing(monkeypatch)
    status = main(["sweep", "--rates", "0.1,0.5", "--nphase", "2", *options])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and named in err and err.rstrip().endswith(EXTRA), err
    assert list(tmp_path.iterdir()) == []


def test_api_without_the_extra_raises_before_computing(tmp_path, monkeypatch, block):
    _no_computing(monkeypatch)
    block("zarr")
    with pytest.raises(MissingExtraError, match=r"out '.*s\.zarr' needs .*zarr is not installed"):
        sweeps.sweep([0.1], out=tmp_path / "s.zarr", progress=False)
    with pytest.raises(ParameterError, match="vmtruss\\[sweeps\\]"):
        sweeps.open_sweep(tmp_path / "s.zarr")
    block("distributed")
    with pytest.raises(ImportError, match=r"scheduler 'local:2' needs the optional Dask"):
        sweeps.sweep([0.1], scheduler="local:2", progress=False)
    block("h5netcdf")
    ds = xr.Dataset({"v": ("x", np.arange(3.0))})
    with pytest.raises(MissingExtraError, match=r"NetCDF file .*x\.nc' needs"):
        sweeps.save_netcdf(ds, tmp_path / "x.nc")
    assert list(tmp_path.iterdir()) == []


def test_in_memory_dataset_equals_the_stores(tmp_path):
    # one layout: the in-memory sweep is the dataset a zarr store of the same sweep gives
    kw = dict(phase=sweeps.phase_grid(3), dalpha=[1e-3, -2e-3], gamma=[0.5, 2.0], progress=False)
    mem = sweeps.sweep([0.05, 0.3], chunk=5, **kw)
    store = sweeps.sweep([0.05, 0.3], chunk=5, out=tmp_path / "s.zarr", **kw)
    assert list(mem.variables) == list(store.variables)
    for ds in (mem, store):
        assert json.loads(ds.attrs.pop("provenance"))["vmtruss_version"]
        (record,) = json.loads(ds.attrs.pop("invocations"))
        assert record["computed"] == 24 and record["recomputed"] == 0
    xr.testing.assert_identical(mem, store)
    for name in mem.variables:
        assert mem[name].dtype == store[name].dtype, name


def test_the_core_dependencies_name_no_optional_library(source_root):
    project = tomllib.loads((source_root / "pyproject.toml").read_text())["project"]

    def names(requirements):
        return {re.split(r"[\[<>=~!; ]", r, maxsplit=1)[0].lower() for r in requirements}

    core = names(project["dependencies"])
    extras = project["optional-dependencies"]
    assert core.isdisjoint({"dask", "distributed", "zarr", "h5py", "h5netcdf", "filelock"})
    assert {"xarray", "numpy", "scipy", "matplotlib"} <= core
    assert {"dask", "zarr", "h5py", "h5netcdf", "filelock"} <= names(extras["sweeps"])
    assert any("distributed" in r for r in extras["sweeps"])
    assert "vmtruss[sweeps]" in extras["test"] and "vmtruss[docs]" in extras["test"]
