"""CLI: ``vmtruss statics``, ``simulate``, ``critical-rate`` (JSON keys, units, errors)."""

import json
import math

import pytest

from truss import statics
from truss.cli import main


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_statics_json(capsys):
    out = _json(capsys, ["statics", "--json"])
    cp = statics.critical_points()
    assert {"mu_c", "mu_star", "t_osc"} <= set(out)
    assert out["mu_c"] == cp.mu_c and out["mu_star"] == cp.mu_star
    # the continuation in the CLI agrees with the closed forms (see tests/test_statics.py)
    assert out["mu_c_continuation"] == pytest.approx(out["mu_c"], abs=1e-10)
    assert out["t_osc"] == pytest.approx(9.477, rel=3e-4)


def test_simulate_json(capsys):
    out = _json(capsys, ["simulate", "--rate", "0.2", "--dalpha", "1e-3", "--gamma", "2", "--json"])
    assert {"max_abs_psi_a", "amplification", "growth", "t_snap"} <= set(out)
    assert out["amplification"] == pytest.approx(out["max_abs_psi_a"] / 2e-3, rel=1e-14)
    assert out["growth"] == pytest.approx(out["max_abs_psi_a"] / 1e-3, rel=1e-14)
    assert out["time_unit"] == "t_osc" and out["rate_natural"] == pytest.approx(0.2 / 9.477)
    assert all(not (isinstance(v, float) and math.isnan(v)) for v in out.values())


def test_critical_rate_json(capsys):
    out = _json(
        capsys, ["critical-rate", "--protocol", "slow-manifold", "--rtol", "1e-9", "--json"]
    )
    assert {"rate_c", "kappa", "c", "protocol", "time_unit"} <= set(out)
    assert out["protocol"] == "slow-manifold" and out["time_unit"] == "t_osc"
    assert out["rate_c"] == pytest.approx(out["rate_natural"] * 9.477, rel=1e-14)
    nat = _json(
        capsys,
        [
            "critical-rate",
            "--protocol",
            "slow-manifold",
            "--rtol",
            "1e-9",
            "--time-unit",
            "natural",
            "--json",
        ],
    )
    assert nat["rate_c"] == pytest.approx(out["rate_natural"], rel=1e-8)
    assert nat["kappa"] == pytest.approx(out["kappa_natural"], rel=1e-6)


@pytest.mark.parametrize(
    "argv, word",
    [
        (["simulate", "--rate", "0"], "--rate"),
        (["simulate", "--rate", "-1"], "--rate"),
        (["simulate", "--rate", "nan"], "--rate"),
        (["simulate", "--rate", "abc"], "--rate"),
        (["simulate", "--rate", "0.1", "--mu0", "0.24"], "mu0"),
        (["critical-rate", "--mu0", "inf"], "--mu0"),
        (["statics", "--beta", "0"], "--beta"),
        (["simulate", "--rate", "0.1", "--gamma", "1"], "--gamma"),
    ],
)
def test_errors_are_one_line(capsys, argv, word):
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse errors
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and word in err and "Traceback" not in err


@pytest.mark.parametrize("cmd", ["simulate", "critical-rate"])
def test_help_states_time_units(capsys, cmd):
    with pytest.raises(SystemExit):
        main([cmd, "--help"])
    text = " ".join(capsys.readouterr().out.split())  # undo argparse line wrapping
    assert "per t_osc" in text and "natural" in text


def test_simulate_window_option_and_window_end_warning(capsys):
    # Slow unloading: through-snap closes while |psi_A| still grows (at_window_end, a one-line
    # warning on stderr, never in the JSON); the default first-stroke window holds an interior
    # maximum (no warning).
    argv = ["simulate", "--rate", "0.05", "--dalpha", "1e-3", "--psi-a0", "1e-3"]
    argv += ["--protocol", "slow-manifold", "--method", "fast", "--json"]
    assert main([*argv, "--window", "through-snap"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert out["at_window_end"] is True and out["window_name"] == "through-snap"
    assert out["t_max"] == out["window"][1]
    err = cap.err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("warning:") and "through-snap" in err
    assert "warning" not in cap.out
    assert main(argv) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert out["at_window_end"] is False and out["window_name"] == "first-stroke"
    assert out["t_max"] < out["window"][1] and cap.err == ""
    assert out["experiment"]["window"] == "first-stroke"


@pytest.mark.parametrize("window", ["first-stroke", "unstable-region", "to-zero", "to-snap"])
def test_simulate_accepts_every_named_window(capsys, window):
    out = _json(
        capsys,
        [
            "simulate",
            "--rate",
            "0.5",
            "--dalpha",
            "1e-3",
            "--window",
            window,
            "--no-error-estimate",
            "--json",
        ],
    )
    assert out["window_name"] == window and out["window"][0] == 0.0
    assert out["max_abs_psi_a_error"] is None


def test_simulate_text_output_states_the_error_estimates(capsys):
    assert main(["simulate", "--rate", "0.3", "--dalpha", "1e-3", "--method", "fast"]) == 0
    text = capsys.readouterr().out
    assert "+-" in text and "window first-stroke" in text


def test_sweep_warns_once_about_maxima_on_the_window_end(capsys):
    argv = ["sweep", "--rates", "0.05,1", "--psi-a0", "1e-3", "--protocol", "slow-manifold"]
    assert main([*argv, "--window", "through-snap", "--json"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert out["n_at_window_end"] == 1 and out["max_abs_psi_a_error_max"] > 0
    assert len(cap.err.strip().splitlines()) == 1 and "1 of the 2" in cap.err
    assert main([*argv, "--json"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["n_at_window_end"] == 0 and cap.err == ""
