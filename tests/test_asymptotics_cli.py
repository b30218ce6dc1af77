"""The ``vmtruss asymptotics`` command, the report section, and the comparison with the truss."""

import json

import numpy as np
import pytest

from truss import ParameterError
from truss.cli import main


def _run(capsys, *args):
    status = main(["asymptotics", *args])
    out = capsys.readouterr()
    return status, out.out, out.err


def test_cli_json_keys_and_values(capsys):
    status, out, _ = _run(capsys, "--tau-i", "4", "--gamma", "0.5", "--c", "0.385", "--json")
    assert status == 0
    data = json.loads(out)
    for key in ("argmax_phi_da", "max_phi_da", "argmax_phi_osc", "max_psi", "argmax_psi"):
        assert isinstance(data[key], float)
    # ψ̃ = φ_δα̂ + γφ_osc: max ψ̃ ≥ ψ̃ at the argmax of φ_δα̂, which is ≥ φ_δα̂ max − γ max|φ_osc|
    assert data["max_psi"] >= data["max_phi_da"] - 0.5 * data["max_abs_phi_osc"]
    assert data["c"] == 0.385 and data["c_source"] == "explicit"


def test_cli_c_from_paper_and_truss(capsys):
    status, out, _ = _run(capsys, "--tau-i", "3", "--source", "paper", "--json")
    assert status == 0 and json.loads(out)["c"] == 0.385
    pytest.importorskip("truss.dynamics")
    status, out, _ = _run(capsys, "--tau-i", "3", "--json")
    data = json.loads(out)
    assert status == 0 and data["c_source"] == "truss" and data["c"] > 0


@pytest.mark.parametrize(
    "args, word",
    [
        (["--tau-i", "0", "--c", "1"], "--tau-i"),
        (["--tau-i", "-2", "--c", "1"], "--tau-i"),
        (["--tau-i", "2", "--gamma", "inf", "--c", "1"], "--gamma"),
        (["--tau-i", "2", "--gamma", "nan", "--c", "1"], "--gamma"),
        (["--tau-i", "2", "--digits", "12", "--c", "1"], "--digits"),
        (["--tau-i", "2", "--tau-end", "-3", "--c", "1"], "--tau-end"),
    ],
)
def test_cli_bad_input_one_line(capsys, args, word):
    try:  # argparse type errors exit, UserError/ParameterError make main return 2
        code = main(["asymptotics", *args])
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert word in err and len(err.strip().splitlines()) == 1


def test_validate_scene_section():
    from asymptotics import validate_scene_section

    out = validate_scene_section({}, "asymptotics")
    assert out["convention"] == "consistent" and out["c_source"] == "truss"
    with pytest.raises(ParameterError, match="asymptotics.bogus"):
        validate_scene_section({"bogus": 1}, "asymptotics")
    with pytest.raises(ParameterError, match=r"asymptotics.tau_i"):
        validate_scene_section({"tau_i": -1}, "asymptotics")
    with pytest.raises(ParameterError, match=r"asymptotics.gammas\[1\]"):
        validate_scene_section({"gammas": [0, "x"]}, "asymptotics")
    with pytest.raises(ParameterError, match="asymptotics.compare_truss"):
        validate_scene_section({"compare_truss": 1}, "asymptotics")


def test_write_report_section(tmp_path):
    from truss._job import run_section

    cfg = {
        "c_source": "paper",
        "compare_truss": False,
        "n_tau_i": 3,
        "gammas": [0.0, 0.5],
        "tau_i": 3.0,
        "tau_i_max": 4.0,
    }
    model = {"beta": 0.11, "l0c": 0.655, "t_osc": 9.477}
    summary = run_section("asymptotics", cfg, model, tmp_path)
    json.dumps(summary, allow_nan=False)
    for f in summary["files"]:
        assert (tmp_path / f).stat().st_size > 0
    rows = (tmp_path / "asymptotics_gamma.csv").read_text().strip().splitlines()
    assert len(rows) == 3


def test_local_quadratic_approximation_of_f_is_tangent_at_t_star():
    # Independent check of D1's κ and t* against the trajectory itself: Q(τ) = 2f/√κ̂ must
    # behave as τ² + O(τ³) near τ = 0 (f(t*) = f'(t*) = 0, f''(t*) = κ̂).
    dyn = pytest.importorskip("truss.dynamics")
    from asymptotics._compare import quadratic_f_error

    cr = dyn.critical_rate()
    q = quadratic_f_error(cr, n=4001)
    near = (np.abs(q["tau"]) > 0.02) & (np.abs(q["tau"]) < 0.2)
    assert near.sum() > 10
    ratio = np.abs(q["error"][near]) / np.abs(q["tau"][near]) ** 3
    assert np.max(ratio) < 10  # bounded third-order remainder
    assert np.min(np.abs(q["q_exact"])) < 1e-5


def test_critical_equation_from_truss_units_agree():
    # The same physical instant maps to the same τ whether D1 reports times per t_osc or per
    # natural time; c = a0 t_osc/√κ (t_osc units) is unit-independent.
    pytest.importorskip("truss.dynamics")
    from asymptotics import CriticalEquation

    a = CriticalEquation.from_truss(protocol="slow-manifold", time_unit="t_osc")
    b = CriticalEquation.from_truss(protocol="slow-manifold", time_unit="natural")
    assert a.source == "truss" and abs(a.c - b.c) < 1e-12
    t_tosc = a.t_star + 0.3
    assert abs(a.tau_of_time(t_tosc) - b.tau_of_time(t_tosc * a.t_osc)) < 1e-9
    assert abs(a.c_from_a0(0.11 / 3) - a.c) < 1e-12 and abs(b.c_from_a0(0.11 / 3) - b.c) < 1e-12
