"""Critical rate: the touching condition, κ by two methods, units, protocols, bad input."""

import numpy as np
import pytest

from truss import ParameterError, load_model
from truss.dynamics import Experiment, available_models, critical_rate, min_f, run_fast

T_OSC = 9.477


@pytest.fixture(scope="module")
def crit():
    return critical_rate(protocol="slow-manifold", mu0=0.35)


def _experiment(rate_natural, protocol="slow-manifold", mu0=0.35):
    return Experiment(
        rate=rate_natural,
        mu0=mu0,
        protocol=protocol,
        time_unit="natural",
        window="to-snap",
        rtol=1e-12,
        atol=1e-14,
    )


def _min_f(rate_natural, protocol="slow-manifold", mu0=0.35):
    return min_f(_experiment(rate_natural, protocol, mu0))[0]


def test_min_f_changes_sign_at_the_critical_rate(crit):
    # min f is ~linear in the rate near r_c with slope O(1) (per natural time); at ±1e-6 relative
    # it is ~±1e-8, far above the integration error (~1e-12 at rtol 1e-12)
    r = crit.rate_natural
    assert _min_f(r * (1 - 1e-6)) < 0 < _min_f(r * (1 + 1e-6))
    assert abs(_min_f(r)) < 1e-10
    # bracket values reported by the solver have opposite signs
    lo, hi = crit.min_f_bracket
    assert lo < 0 < hi


def test_kappa_analytic_vs_finite_differences(crit):
    # f is the antisymmetric stiffness along the trajectory, read here off the generated
    # Jacobian (f = −m_A ∂ψ̈_A/∂ψ_A with m_A = 1/2 from T = ψ̇_S² + ψ̇_A²/4), independently of
    # the coefficients b_i; κ̂ = d²f/dt̂² at t* by finite differences.
    traj = crit.trajectory
    mod = load_model("linear")
    r = crit.rate_natural

    def f(t):
        params = {"mu": 0.35 - r * t, "dalpha": 0.0, "beta": 0.110, "l0c": 0.655}
        jac = mod.jac(t, np.asarray(traj.reduced(t)), *(params[k] for k in mod.PARAMS))
        return -0.5 * np.asarray(jac)[3, 1]

    ts = crit.t_star * T_OSC  # natural time
    # central second difference: truncation (h²/12)·f⁗ ~ 1e-4·|f''|·(h/T)² and rounding
    # 1e-15/h²; with h = 0.02 both are < 1e-6 relative of κ; Richardson removes the h² term.
    fd = []
    for h in (0.04, 0.02):
        fd.append((f(ts + h) - 2 * f(ts) + f(ts - h)) / h**2)
    rich = (4 * fd[1] - fd[0]) / 3
    assert rich == pytest.approx(crit.kappa_natural, rel=1e-6)
    # f(t*) = 0 and f'(t*) = 0 at the critical trajectory
    assert abs(f(ts)) < 1e-10
    assert abs((f(ts + 1e-4) - f(ts - 1e-4)) / 2e-4) < 1e-7


def test_units_and_c(crit):
    # An independent computation in natural time with another time unit, t_osc = 5: the
    # physics in natural time does not depend on t_osc, and the default run's values per t_osc
    # convert to it (rates × 1/t_osc, κ × 1/t_osc², times × t_osc).
    other = critical_rate(
        protocol="slow-manifold", mu0=0.35, t_osc=5.0, time_unit="natural", rtol=1e-11, atol=1e-13
    )
    assert other.rate == pytest.approx(crit.rate / T_OSC, rel=1e-8)
    assert other.kappa == pytest.approx(crit.kappa / T_OSC**2, rel=1e-6)
    assert other.t_star == pytest.approx(crit.t_star * T_OSC, rel=1e-6)
    # c = a0 t_osc/√κ̃ = a0/√κ̂ is unit-free, with the paper's a0 = β/3
    assert other.c == pytest.approx(crit.c, rel=1e-6)
    assert crit.c == pytest.approx(0.110 / 3 / np.sqrt(other.kappa), rel=1e-6)


def test_slow_manifold_start_makes_the_result_insensitive_to_mu0():
    # without a start-up oscillation, r_c and κ depend on μ0 only through the O(r²) residual
    # oscillation: within 2% between μ0 = 0.4 and 0.6, whereas the sudden start ("rest")
    # changes r_c by tens of percent between μ0 = 0.30 and 0.35 (the start-up oscillation's
    # phase at t* depends on μ0).
    a = critical_rate(protocol="slow-manifold", mu0=0.4, rtol=1e-10, atol=1e-12)
    b = critical_rate(protocol="slow-manifold", mu0=0.6, rtol=1e-10, atol=1e-12)
    assert a.rate == pytest.approx(b.rate, rel=0.02)
    assert a.kappa == pytest.approx(b.kappa, rel=0.03)
    r1 = critical_rate(protocol="rest", mu0=0.30, rtol=1e-10, atol=1e-12)
    r2 = critical_rate(protocol="rest", mu0=0.35, rtol=1e-10, atol=1e-12)
    assert abs(r1.rate / r2.rate - 1) > 0.2


def test_paper_kappa_and_c_are_those_of_an_oscillation_free_start(crit):
    # paper: κ = 0.819 and c ≈ 0.385 (in the time t̃ = t̂/t_osc). The slow-manifold start at
    # μ0 = 0.35 gives κ within 2% and c within 1% (the residual start-up oscillation moves κ by
    # ~±1.5% with μ0, see the test above).
    assert crit.kappa_t_osc == pytest.approx(0.819, rel=0.02)
    assert crit.c == pytest.approx(0.385, rel=0.01)


def test_bad_input():
    with pytest.raises(ParameterError, match="mu0"):
        critical_rate(mu0=0.2)
    with pytest.raises(ParameterError, match="protocol"):
        critical_rate(protocol="sudden")
    with pytest.raises(ParameterError, match="bracket"):
        critical_rate(bracket=(0.5, 1.0), rtol=1e-8, atol=1e-10)
    with pytest.raises(ParameterError, match="mu0"):
        critical_rate(mu0=float("nan"))


def test_min_f_agrees_with_the_compiled_path(crit):
    # independent implementation (C++ DOP853 + its own dense-output root finding of df/dt̂)
    assert "linear" in available_models()
    for factor in (0.9, 1.0, 1.1):
        e = _experiment(crit.rate_natural * factor)
        ref, t_ref, _ = min_f(e)
        out = run_fast(e)  # slow-manifold start, window to-snap, rtol 1e-12
        # both at rtol 1e-12: min f (|f| ≲ 0.02) agrees to ~1e-11 absolute
        assert out["f_min"] == pytest.approx(ref, abs=1e-10)
        assert out["t_fmin"] == pytest.approx(t_ref, rel=1e-6)
