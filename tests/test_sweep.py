"""Sweeps: labelled datasets, physics checks on the grid, NetCDF round trip, the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

import truss
from truss import ParameterError
from truss.dynamics import simulate
from truss.sweeps import (
    growth_surface,
    load_netcdf,
    max_over_phase,
    parse_grid,
    phase_grid,
    save_netcdf,
    sweep,
)

RATES = np.array([0.05, 0.2, 1.0])  # per t_osc
DALPHAS = np.array([1e-3, 2e-3])
GAMMAS = np.array([0.0, 1.0])


@pytest.fixture(scope="module")
def ds():
    return sweep(
        RATES,
        phase=phase_grid(4),
        dalpha=DALPHAS,
        gamma=GAMMAS,
        rtol=1e-10,
        atol=1e-13,
        progress=False,
    )


def test_dims_coords_and_units(ds):
    assert dict(ds.sizes) == {"rate": 3, "dalpha": 2, "gamma": 2, "phase": 4}
    np.testing.assert_array_equal(ds["rate"], RATES)
    np.testing.assert_allclose(ds["rate_natural"], RATES / 9.477, rtol=1e-15)
    np.testing.assert_array_equal(ds["phase"], np.arange(4) * math.pi / 2)
    np.testing.assert_allclose(ds["psi_a0"], np.abs(DALPHAS)[:, None] * GAMMAS[None, :])
    assert ds["rate"].attrs["units"] == "1/(t_osc)"
    assert ds["phase"].attrs["units"] == "rad"
    assert ds["t_snap"].attrs["units"] == "t_osc"
    for name in ("max_abs_psi_a", "t_snap", "mu_snap", "t_max", "f_min", "growth"):
        assert ds[name].dims == ("rate", "dalpha", "gamma", "phase")
        assert np.all(np.isfinite(ds[name]))
    assert "amplification" not in ds  # gamma = 0 has psi_a0 = 0: no amplification defined
    assert ds.attrs["time_unit"] == "t_osc" and ds.attrs["protocol"] == "rest"


def test_grid_points_equal_single_simulations(ds):
    # Each grid point is the experiment of simulate(method="fast") with the same inputs; the
    # initial state is computed vectorised in the sweep, so allow round-off (1e-12 relative).
    for i, j, k, m in [(0, 0, 1, 3), (2, 1, 0, 0), (1, 1, 1, 2)]:
        d = float(ds["dalpha"][j])
        r = simulate(
            float(ds["rate"][i]),
            dalpha=d,
            psi_a0=float(ds["gamma"][k]) * d,
            phase=float(ds["phase"][m]),
            rtol=1e-10,
            atol=1e-13,
            method="fast",
        )
        pt = ds.isel(rate=i, dalpha=j, gamma=k, phase=m)
        assert float(pt["max_abs_psi_a"]) == pytest.approx(r.max_abs_psi_a, rel=1e-12)
        assert float(pt["t_snap"]) == pytest.approx(r.t_snap, rel=1e-12)


def test_growth_is_independent_of_dalpha_at_fixed_gamma(ds):
    # The linear model is linear in (psi_A, delta alpha): at fixed gamma, max|psi_A| is
    # proportional to delta alpha, so G = max|psi_A|/delta alpha does not depend on it.
    # (Same steps for both delta alpha up to the error norm's |y| scaling: agreement to the
    # integration tolerance, 1e-8 relative at rtol 1e-10.)
    g = ds["growth"]
    np.testing.assert_allclose(g.isel(dalpha=0), g.isel(dalpha=1), rtol=1e-8)


def test_phase_does_not_matter_without_precursor(ds):
    # gamma = 0: the initial state does not depend on the phase, so neither does the result.
    v = ds["max_abs_psi_a"].sel(gamma=0.0).values
    np.testing.assert_array_equal(v, np.broadcast_to(v[..., :1], v.shape))


def test_max_over_phase(ds):
    # against the envelope of the dynamics API (one simulation per phase, not the batch)
    env = max_over_phase(ds)
    assert env["max_abs_psi_a"].dims == ("rate", "dalpha", "gamma")
    for i, rate in enumerate(RATES):
        for j, d in enumerate(DALPHAS):
            for k, g in enumerate(GAMMAS):
                one = truss.phase_envelope(
                    rate,
                    nphase=4,
                    refine=False,
                    dalpha=d,
                    psi_a0=g * d,
                    rtol=1e-10,
                    atol=1e-13,
                    method="fast",
                )
                pt = env.isel(rate=i, dalpha=j, gamma=k)
                assert float(pt["max_abs_psi_a"]) == pytest.approx(one.envelope, rel=1e-12)
                if g:
                    assert float(pt["best_phase"]) == one.best_phase


def test_growth_surface_matches_sweep_envelope():
    g = growth_surface([0.05, 0.3], [0.0, 2.0], dalpha=0.01, nphase=3, progress=False)
    assert g.dims == ("rate", "gamma") and g.name == "G"
    ds = sweep([0.05, 0.3], phase=phase_grid(3), dalpha=0.01, gamma=[0.0, 2.0], progress=False)
    np.testing.assert_array_equal(g.values, max_over_phase(ds)["growth"].values[:, 0, :])


def test_netcdf_round_trip_and_atomic_write(ds, tmp_path, monkeypatch):
    path = tmp_path / "sub" / "sweep.nc"
    save_netcdf(ds, path)
    back = load_netcdf(path)
    xr.testing.assert_identical(back, ds)
    assert [p.name for p in path.parent.iterdir()] == ["sweep.nc"]  # no temporary left
    # A failing write leaves the previous file intact and no temporary behind.
    before = path.read_bytes()

    def boom(self, *a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", boom)
    with pytest.raises(OSError, match="disk full"):
        save_netcdf(ds.isel(rate=[0]), path)
    assert path.read_bytes() == before
    assert [p.name for p in path.parent.iterdir()] == ["sweep.nc"]


def test_reference_sweep_agrees_with_fast_sweep():
    # The process-pool reference path on a small grid vs the compiled path: tolerance-
    # normalised difference below 50 (see tests/test_fast.py for the budget).
    kw = dict(phase=[0.0, 2.0], dalpha=1e-3, gamma=1.0, rtol=1e-10, atol=1e-13, progress=False)
    fast = sweep([0.1, 0.6], method="fast", **kw)
    ref = sweep([0.1, 0.6], method="reference", n_workers=2, **kw)
    a, b = fast["max_abs_psi_a"].values, ref["max_abs_psi_a"].values
    assert np.all(np.abs(a - b) / (1e-13 + 1e-10 * np.abs(b)) < 50)
    np.testing.assert_allclose(fast["t_snap"], ref["t_snap"], rtol=1e-8)


def test_psi_a0_axis_and_bad_input():
    ds = sweep([0.3], psi_a0=[1e-3, 2e-3], dalpha=0.0, progress=False)
    assert "psi_a0" in ds.dims and "amplification" in ds and "growth" not in ds
    with pytest.raises(ParameterError, match="rate"):
        sweep([0.1, -1.0], progress=False)
    with pytest.raises(ParameterError, match="gamma"):
        sweep([0.1], dalpha=0.0, gamma=1.0, progress=False)
    with pytest.raises(ParameterError, match="not both"):
        sweep([0.1], gamma=1.0, psi_a0=1e-3, progress=False)
    with pytest.raises(ParameterError, match="mu0"):
        sweep([0.1], mu0=0.2, progress=False)


@pytest.mark.parametrize(
    ("text", "want"),
    [("0.1,0.5,1", [0.1, 0.5, 1.0]), ("0:1:3", [0.0, 0.5, 1.0]), ("1:100:3:log", [1, 10, 100])],
)
def test_parse_grid(text, want):
    np.testing.assert_allclose(parse_grid(text, "--rates"), want, rtol=1e-15)


@pytest.mark.parametrize("text", ["", "1:2", "1:2:x", "0:1:3:log", "a,b", "1:2:3:cubic"])
def test_parse_grid_errors_name_the_option(text):
    with pytest.raises(ParameterError, match="--rates"):
        parse_grid(text, "--rates")


def _cli(args, capsys):
    from truss.cli import main

    status = main(args)
    return status, capsys.readouterr()


def test_cli_json_and_netcdf(tmp_path, capsys):
    out = tmp_path / "s.nc"
    status, cap = _cli(
        [
            "sweep",
            "--rates",
            "0.1,0.5",
            "--nphase",
            "2",
            "--gamma",
            "0,1",
            "--envelope",
            "--json",
            "--out",
            str(out),
        ],
        capsys,
    )
    assert status == 0
    summary = json.loads(cap.out)
    assert summary["n_cases"] == 8
    assert summary["dims"] == {"rate": 2, "dalpha": 1, "gamma": 2, "phase": 2}
    assert summary["rate_unit"] == "1/t_osc"
    back = load_netcdf(out)
    assert float(back["max_abs_psi_a"].max()) == summary["max_abs_psi_a_max"]
    assert "envelope_max_abs_psi_a" in back


@pytest.mark.parametrize(
    "args",
    [
        ["--rates", "0,1"],
        ["--rates", "1:2:x"],
        ["--rates", "0.1", "--gamma", "1", "--psi-a0", "1"],
        ["--rates", "0.1", "--mu0", "0.2"],
        ["--rates", "0.1", "--window", "sideways"],
        ["--rates", "0.1", "--out", "x.txt"],
    ],
)
def test_cli_bad_input_is_one_line_exit_2(args, capsys):
    from truss.cli import main

    try:
        status = main(["sweep", *args, "--no-progress"])
    except SystemExit as exc:  # argparse errors exit from inside the parser
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err and err


def test_time_unit_conversion_is_consistent():
    # The same experiments with rates per natural time (R / t_osc) and per t_osc (R): identical
    # physics; times differ by the factor t_osc (exact up to the rounding of R / t_osc).
    kw = dict(phase=[0.0, 1.0], dalpha=1e-3, gamma=2.0, progress=False)
    a = sweep([0.1, 0.4], **kw)
    b = sweep(np.array([0.1, 0.4]) / 9.477, time_unit="natural", **kw)
    np.testing.assert_allclose(b["max_abs_psi_a"], a["max_abs_psi_a"], rtol=1e-12)
    np.testing.assert_allclose(b["t_snap"], a["t_snap"] * 9.477, rtol=1e-12)
    assert b["rate"].attrs["units"] == "1/(natural time)"
    assert b["t_snap"].attrs["units"] == "natural time"


def test_cli_zarr_store_resume_and_export(tmp_path, capsys):
    store, nc = tmp_path / "s.zarr", tmp_path / "s.nc"
    argv = ["sweep", "--rates", "0.1,0.5,1", "--gamma", "0,1", "--chunk", "2", "--json"]
    status, cap = _cli([*argv, "--out", str(store), "--export", str(nc)], capsys)
    assert status == 0
    first = json.loads(cap.out)
    assert (first["computed"], first["reused"], first["failed"]) == (6, 0, 0)
    assert first["block_shape"] == [1, 1, 2, 1] and first["store"] == str(store)
    assert first["provenance"]["vmtruss_version"] == truss.__version__
    zarr_ds = xr.open_zarr(store).load()
    assert (zarr_ds["status"] == 1).all() and "max_abs_psi_a_error" in zarr_ds
    np.testing.assert_array_equal(load_netcdf(nc)["max_abs_psi_a"], zarr_ds["max_abs_psi_a"])
    assert float(zarr_ds["max_abs_psi_a"].max()) == first["max_abs_psi_a_max"]
    status, cap = _cli([*argv, "--out", str(store)], capsys)
    again = json.loads(cap.out)
    assert (again["computed"], again["reused"]) == (0, 6)


def test_cli_rod_sweep(tmp_path, capsys):
    store = tmp_path / "r.zarr"
    argv = ["sweep", "--model", "rod", "--rates", "1", "--dalpha", "0.05", "--force", "0,1"]
    status, cap = _cli([*argv, "--nodes", "21", "--out", str(store), "--json"], capsys)
    assert status == 0
    s = json.loads(cap.out)
    assert s["sweep_model"] == "rod" and s["rate_unit"] == "1/t*" and s["computed"] == 2
    ds = xr.open_zarr(store).load()
    assert ds["theta_max"].dims == ("rate", "dalpha", "force", "phase")
    assert np.all(ds["theta_max_error"] < 0.1 * ds["theta_max"])
    assert float(ds["theta_max"].max()) == s["theta_max_max"]


@pytest.mark.parametrize(
    "args",
    [
        ["--rates", "0.1", "--force", "1"],
        ["--rates", "0.1", "--model", "rod", "--psi-a0", "1"],
        ["--rates", "0.1", "--model", "rod", "--dalpha", "0.1", "--gamma", "1", "--force", "1"],
        ["--rates", "0.1", "--model", "rod", "--window", "first-stroke"],
        ["--rates", "0.1", "--model", "rod", "--nodes", "20"],
        ["--rates", "0.1", "--out", "x.zarr/"],
        ["--rates", "0.1", "--export", "x.zarr"],
    ],
)
def test_cli_sweep_option_errors_are_one_line(args, tmp_path, capsys, monkeypatch):
    from truss.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.zarr").write_text("")  # a file where a store would be
    try:
        status = main(["sweep", *args, "--no-progress"])
    except SystemExit as exc:
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err
    options = ("--force", "--psi-a0", "--gamma", "--window", "--nodes", "--out", "--export")
    assert any(opt in err for opt in options)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.zarr"]
