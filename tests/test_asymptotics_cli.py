"""The ``vmtruss asymptotics`` command, the report section, and the comparison with the truss."""

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from truss import ParameterError, critical_rate
from truss.cli import main


def _dop853_max(c, tau_i, y0, dy0, tau_end, n=90001):
    """Grid maximum (and its τ) of the solution of ψ'' = c − τ²ψ from τ = −τ_i (SciPy DOP853,
    independent of the closed forms)."""
    sol = solve_ivp(
        lambda t, y: [y[1], c - t * t * y[0]],
        (-tau_i, tau_end),
        [y0, dy0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        dense_output=True,
    )
    tau = np.linspace(-tau_i, tau_end, n)
    y = sol.sol(tau)[0]
    return tau, y


def _run(capsys, *args):
    status = main(["asymptotics", *args])
    out = capsys.readouterr()
    return status, out.out, out.err


def test_cli_json_keys_and_values(capsys):
    status, out, _ = _run(capsys, "--tau-i", "4", "--gamma", "0.5", "--c", "0.385", "--json")
    assert status == 0
    data = json.loads(out)
    assert data["c"] == 0.385 and data["c_source"] == "explicit"
    # the maxima against DOP853 on a dense grid over [−4, tau_end = 5], with the consistent
    # data φ_δα̂(−4) = c/16, φ_δα̂'(−4) = 2c/64 and φ_osc(−4) = 1, φ_osc'(−4) = 0; grid
    # spacing 1e-4: values to ~1e-7, locations to ~1e-3
    c, ti, g = 0.385, 4.0, 0.5
    cases = {
        "phi_da": (c, c / ti**2, 2 * c / ti**3, False),
        "phi_osc": (0.0, 1.0, 0.0, True),
        "psi": (c, c / ti**2 + g, 2 * c / ti**3, False),
    }
    for which, (force, y0, dy0, absolute) in cases.items():
        tau, y = _dop853_max(force, ti, y0, dy0, data["tau_end"])
        y = np.abs(y) if absolute else y
        i = int(np.argmax(y))
        key = "max_abs_phi_osc" if absolute else f"max_{which}"
        assert data[key] == pytest.approx(y[i], abs=1e-6), which
        assert data[key] >= y[i] - 1e-9  # the refined maximum is not below the grid's
        assert data[f"argmax_{which}"] == pytest.approx(tau[i], abs=1e-3), which


def test_cli_c_from_paper_and_truss(capsys):
    status, out, _ = _run(capsys, "--tau-i", "3", "--source", "paper", "--json")
    assert status == 0 and json.loads(out)["c"] == 0.385
    status, out, _ = _run(capsys, "--tau-i", "3", "--json")
    data = json.loads(out)
    assert status == 0 and data["c_source"] == "truss"
    # c = a0 t_osc/√κ from the truss's adiabatic critical trajectory (the default), with the
    # printed a0 = β/3: the paper's 0.385 to its printed digits (0.38551)
    crit = critical_rate()
    assert crit.experiment.protocol == "adiabatic" and data["c_error"] == crit.errors["c"]
    assert data["c"] == pytest.approx(0.110 / 3 * 9.477 / np.sqrt(crit.kappa), rel=1e-9)
    assert data["c"] == pytest.approx(0.385, abs=6e-4)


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
    from truss.sections import SECTIONS

    validate_scene_section = SECTIONS["asymptotics"].validate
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


def test_study_and_its_report_section(tmp_path):
    from truss.report import write_section
    from truss.sections import SECTIONS, Context

    section = SECTIONS["asymptotics"]

    cfg = section.validate(
        {
            "c_source": "paper",
            "compare_truss": False,
            "n_tau_i": 3,
            "gammas": [0.0, 0.5],
            "tau_i": 3.0,
            "tau_i_max": 4.0,
        },
        "asymptotics",
    )
    result = section.study(cfg, Context.of({"beta": 0.11, "l0c": 0.655, "t_osc": 9.477}))
    summary = write_section("asymptotics", result, tmp_path)
    json.dumps(summary, allow_nan=False)
    for f in summary["files"]:
        assert (tmp_path / f).stat().st_size > 0
    rows = (tmp_path / "asymptotics_gamma.csv").read_text().strip().splitlines()
    assert len(rows) == 3
    # the phase-optimal maxima against DOP853 from their own start times, and not below the
    # maxima at the fixed start
    c = 0.385
    mg = result.gamma_scan.maxima
    for g, ti, m, m_fixed in zip(
        mg["gamma"], mg["tau_i_opt"], mg["max_psi"], mg["max_psi_fixed_phase"], strict=True
    ):
        _, y = _dop853_max(c, ti, c / ti**2 + g, 2 * c / ti**3, cfg["tau_end"])
        assert m == pytest.approx(y.max(), abs=1e-6)
        assert m >= m_fixed - 1e-12
    # the slow solution (no free oscillation) peaks at the paper's τ = 1.41
    assert summary["argmax_slow"] == pytest.approx(1.41, abs=0.01)


def test_local_quadratic_approximation_of_f_is_tangent_at_t_star():
    # Independent check of D1's κ and t* against the trajectory itself: Q(τ) = 2f/√κ̂ must
    # behave as τ² + O(τ³) near τ = 0 (f(t*) = f'(t*) = 0, f''(t*) = κ̂).
    from asymptotics._compare import quadratic_f_error

    cr = critical_rate()
    q = quadratic_f_error(cr, n=4001)
    near = (np.abs(q["tau"]) > 0.02) & (np.abs(q["tau"]) < 0.2)
    assert near.sum() > 10
    ratio = np.abs(q["error"][near]) / np.abs(q["tau"][near]) ** 3
    assert np.max(ratio) < 10  # bounded third-order remainder
    assert np.min(np.abs(q["q_exact"])) < 1e-5


def test_critical_equation_from_truss_units_agree():
    # The same physical instant maps to the same τ whether D1 reports times per t_osc or per
    # natural time; c = a0 t_osc/√κ (t_osc units) is unit-independent.
    from asymptotics import CriticalEquation

    a = CriticalEquation.from_truss(protocol="slow-manifold", time_unit="t_osc")
    b = CriticalEquation.from_truss(protocol="slow-manifold", time_unit="natural")
    assert a.source == "truss" and abs(a.c - b.c) < 1e-12
    t_tosc = a.t_star + 0.3
    assert abs(a.tau_of_time(t_tosc) - b.tau_of_time(t_tosc * a.t_osc)) < 1e-9
    assert abs(a.c_from_a0(0.11 / 3) - a.c) < 1e-12 and abs(b.c_from_a0(0.11 / 3) - b.c) < 1e-12
