"""Size budgets of sweeps: a grid of more points than ``--max-points`` (``max_points=``) is
refused with one line before anything is allocated or written; the budget can be raised."""

from __future__ import annotations

import json
import tracemalloc

import numpy as np
import pytest

from truss import ParameterError, sweeps
from truss.cli import build_parser, main

#: Far below the 80 MB the 10^7 rates alone would take.
MAX_ALLOCATED = 20_000_000


def _no_computing(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a block was computed")

    monkeypatch.setattr("truss.sweeps._executors.run_block", refuse)


@pytest.mark.parametrize(
    "argv, count",
    [
        (
            ["--rates", "0.01:1:10000000", "--nphase", "100000", "--out", "huge.zarr"],
            "1,000,000,000,000 points (10000000 rates x 1 dalpha x 1 gamma x 100000 phases",
        ),
        (
            ["--model", "rod", "--rates", "0.1:1:10000", "--dalpha", "0.01:0.1:100"]
            + ["--force", "0:1:100", "--out", "rod.zarr"],
            "100,000,000 points (10000 rates x 100 dalpha x 100 force x 1 phases",
        ),
    ],
    ids=["truss-1e12", "rod-1e8"],
)
def test_a_huge_sweep_is_refused_before_anything_is_allocated(
    tmp_path, monkeypatch, capsys, argv, count
):
    monkeypatch.chdir(tmp_path)
    _no_computing(monkeypatch)
    build_parser()  # the command modules imported before the allocations are traced
    tracemalloc.start()
    try:
        status = main(["sweep", *argv])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and count in err, err
    assert "more than --max-points" in err and "pass --max-points" in err
    assert peak < MAX_ALLOCATED, peak
    assert list(tmp_path.iterdir()) == []  # no store, no temporary folder


def test_max_points_sets_the_budget(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "--rates", "0.1,0.5,1", "--gamma", "0,1", "--nphase", "2", "--json"]
    assert main([*argv, "--max-points", "11", "--out", "s.zarr"]) == 2
    err = capsys.readouterr().err
    assert "the sweep has 12 points" in err and "--max-points = 11" in err
    assert list(tmp_path.iterdir()) == []
    assert main([*argv, "--max-points", "12"]) == 0
    assert json.loads(capsys.readouterr().out)["computed"] == 12
    with pytest.raises(SystemExit) as exc:  # an argparse error
        main([*argv, "--max-points", "0"])
    assert exc.value.code == 2
    assert "--max-points must be an integer in [1, 1e+15]" in capsys.readouterr().err


def test_api_budgets(tmp_path, monkeypatch):
    _no_computing(monkeypatch)
    rates = np.linspace(0.1, 1.0, 1000)
    with pytest.raises(ParameterError, match=r"20,000,000 points .* more than max_points"):
        sweeps.sweep(rates, phase=sweeps.phase_grid(20_000), progress=False)
    with pytest.raises(ParameterError, match=r"more than max_points = 100 allows"):
        sweeps.sweep(rates, out=tmp_path / "s.zarr", max_points=100, progress=False)
    with pytest.raises(ParameterError, match=r"1,000,000 points .* more than max_points = 100,000"):
        sweeps.rod_sweep(rate=rates, force=np.linspace(0, 1, 1000), progress=False)
    d = sweeps.truss_definition(None, rates, [0.0], 1e-3, [0.0], None, {})
    with pytest.raises(ParameterError, match=r"1,000 points .* more than max_points = 10 "):
        sweeps.run_sweep(d, out=tmp_path / "d.zarr", max_points=10, progress=False)
    assert list(tmp_path.iterdir()) == []
