"""Closed forms of the critical equation ψ'' = c − τ²ψ against independent routes.

Independent routes: mpmath's Taylor ODE integrator (``odefun``), SciPy DOP853, numerical
differentiation (ODE residual), the real ₀F₁/Bessel basis against the parabolic-cylinder basis,
quadrature of the variation-of-parameters integrals, and the large-|τ| series.
"""

import mpmath as mp
import numpy as np
import pytest

from asymptotics import (
    CONVENTIONS,
    CriticalSolution,
    _basis,
    osc_coefficients,
    paper_osc_coefficients,
    slow_series,
    slow_series_coefficients,
    solve_dop853,
    solve_mpmath,
)
from truss import ParameterError

C = 0.385  # any positive forcing; the equation is linear in c, the value is immaterial


@pytest.mark.parametrize("tau", [-25.0, -3.0, -0.4, 0.0, 1.7, 12.0])
def test_wronskian_of_d_basis_is_sqrt2(tau):
    # W{u1,u2} = 2π/(Γ(1/4)Γ(3/4)) = √2 exactly; at 40 digits the numerical Wronskian from
    # pcfd values must agree to rounding (1e-35 leaves 5 digits for the products' rounding).
    with mp.workdps(40 + int(tau * tau / 2.3)):
        u1, u2, du1, du2 = _basis.d_basis(tau)
        w = u1 * du2 - du1 * u2
        assert abs(w - mp.sqrt(2)) < mp.mpf(10) ** -35
        assert abs(_basis.wronskian_d() - mp.sqrt(2)) < mp.mpf(10) ** -38


@pytest.mark.parametrize("tau", [-2.5, 0.3, 4.0])
def test_d_basis_derivative_and_ode(tau):
    # The recurrence derivative equals numerical differentiation; u'' = −τ²u (residual).
    with mp.workdps(40):
        _, _, du1, du2 = _basis.d_basis(tau)
        for k, du in ((0, du1), (1, du2)):
            f = lambda t, k=k: _basis.d_basis(t)[k]  # noqa: E731
            assert abs(mp.diff(f, tau) - du) < mp.mpf(10) ** -30
            assert abs(mp.diff(f, tau, 2) + mp.mpf(tau) ** 2 * f(tau)) < mp.mpf(10) ** -28


@pytest.mark.parametrize("tau_i", [1.0, 3.0, 7.0, 20.0])
def test_paper_A_B_equal_simplest_form(tau_i):
    # The printed A, B (Appendix A) equal u2'(−τ_i)/√2 and −u1'(−τ_i)/√2; the printed
    # denominator is the constant (1−i)√2. 30 digits requested, 1e-25 accepted.
    with mp.workdps(40 + int(tau_i**2 / 2.3)):
        a, b = osc_coefficients(tau_i)
        pa, pb, den = paper_osc_coefficients(tau_i)
        assert abs(den - mp.mpc(1, -1) * mp.sqrt(2)) < mp.mpf(10) ** -30
        assert abs(pa - a) < mp.mpf(10) ** -25 * abs(a)
        assert abs(pb - b) < mp.mpf(10) ** -25 * abs(b)
        # and they solve the initial-value problem
        u1, u2, du1, du2 = _basis.d_basis(-tau_i)
        assert abs(a * u1 + b * u2 - 1) < mp.mpf(10) ** -30
        assert abs(a * du1 + b * du2) < mp.mpf(10) ** -30


@pytest.mark.parametrize("tau", [-6.0, -1.3, 0.0, 0.8, 5.5])
def test_real_basis_equals_bessel_and_d_connection(tau):
    # e, o from ₀F₁ equal the Bessel forms, and u1 = D0 e + (1+i) D0' o.
    with mp.workdps(40):
        e, o, _, _ = _basis.real_basis(tau)
        eb, ob = _basis.bessel_basis(tau)
        assert abs(e - eb) < mp.mpf(10) ** -30 and abs(o - ob) < mp.mpf(10) ** -30
        d0, d0p = _basis.d_at_zero()
        u1, u2, _, _ = _basis.d_basis(tau)
        assert abs(u1 - (d0 * e + mp.mpc(1, 1) * d0p * o)) < mp.mpf(10) ** -30
        assert abs(u2 - (d0 * e + mp.mpc(-1, 1) * d0p * o)) < mp.mpf(10) ** -30


def test_particular_solution_is_variation_of_parameters_on_d_basis():
    # P(τ) = [u2(τ)∫_0^τ u1 − u1(τ)∫_0^τ u2]/W by quadrature, against the ₁F₂ closed form.
    tau = mp.mpf("1.3")
    with mp.workdps(30):
        i1 = mp.quad(lambda s: _basis.d_basis(s)[0], [0, tau])
        i2 = mp.quad(lambda s: _basis.d_basis(s)[1], [0, tau])
        u1, u2, _, _ = _basis.d_basis(tau)
        vp = (u2 * i1 - u1 * i2) / _basis.wronskian_d()
        p, _ = _basis.particular(tau)
        assert abs(vp - p) < mp.mpf(10) ** -25


@pytest.mark.parametrize("tau", [-9.0, -12.0, -15.0])
def test_slow_solution_matches_large_tau_series(tau):
    # The exact slow solution (closed form) against the optimally truncated series: they
    # agree to the series' own error estimate (first omitted term), ~exp(−τ²/2).
    with mp.workdps(60):
        s, ds = _basis.slow(tau)
        v, dv, err = slow_series(tau)
        assert abs(s - v) < 2 * err
        assert abs(ds - dv) < 10 * abs(tau) * err  # derivative terms are larger by (4k+2)/|τ|


def test_series_coefficients():
    # c_{k+1} = −(4k+2)(4k+3) c_k: c/τ² − 6c/τ⁶ + 252c/τ¹⁰ − 27720c/τ¹⁴
    assert slow_series_coefficients(4) == [1, -6, 252, -27720]


@pytest.mark.parametrize(
    "convention, tau_i",
    [(c, t) for c in CONVENTIONS for t in (1.0, 5.0)] + [("consistent", 30.0)],
)
def test_closed_form_vs_mpmath_ode(convention, tau_i):
    # mpmath Taylor integration at 34 digits vs closed forms at 30 digits: 1e-25 (issue 4).
    sol = CriticalSolution(C, tau_i, convention=convention, digits=30)
    pts = [-0.5 * tau_i, 0.0, 1.4, 3.0]
    for which, (y0, dy0, c) in {
        "phi_da": (sol.y0, sol.dy0, C),
        "phi_osc": (1, 0, 0),
    }.items():
        if which == "phi_osc" and convention != "consistent":
            continue  # φ_osc does not depend on the convention
        f = solve_mpmath(c, sol.tau0, y0, dy0, dps=34)
        for t in pts:
            y, dy = f(t)
            assert abs(y - sol.value(which, t)) < 1e-25
            assert abs(dy - sol.value(which, t, derivative=True)) < 1e-25


@pytest.mark.parametrize("tau_i", [1.0, 3.0, 10.0, 30.0])
def test_closed_form_vs_dop853(tau_i):
    # DOP853 at rtol=1e-12, atol=1e-14: the global error over the ~τ_i²/(2π) oscillations stays
    # below 1000·rtol for these windows (measured ~1e-12); ψ̃ = φ_δα̂ + γφ_osc, γ = 0.7.
    sol = CriticalSolution(C, tau_i, digits=20)
    g = 0.7
    res = solve_dop853(C, float(sol.tau0), float(sol.y0) + g, float(sol.dy0), 4.0)
    taus = np.linspace(-tau_i, 4.0, 7)
    exact = sol.evaluate(taus, "psi", gamma=g)
    assert np.max(np.abs(res.sol(taus)[0] - exact)) < 1e-9


@pytest.mark.parametrize("basis", ["d", "real"])
@pytest.mark.parametrize("which", ["phi_da", "phi_osc", "psi"])
def test_ode_residual_of_closed_forms(which, basis):
    # ψ'' + τ²ψ − c from mpmath's numerical second derivative at raised precision: vanishes
    # to far below the target 1e-25.
    sol = CriticalSolution(C, 4.0, digits=30, basis=basis)
    for t in (-3.5, -0.2, 1.1, 2.9):
        assert abs(sol.residual(which, t, gamma=0.6)) < 1e-25


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_initial_data_and_bases_agree(convention):
    # Initial data hold; D-basis and real-basis closed forms agree (independent homogeneous parts).
    tau_i = 6.0
    d = CriticalSolution(C, tau_i, convention=convention, digits=30, basis="d")
    r = CriticalSolution(C, tau_i, convention=convention, digits=30, basis="real")
    assert abs(d.phi_da(-tau_i) - d.y0) < 1e-28
    assert abs(d.phi_da(-tau_i, True) - d.dy0) < 1e-28
    assert abs(d.phi_osc(-tau_i) - 1) < 1e-28 and abs(d.phi_osc(-tau_i, True)) < 1e-28
    for t in (-5.0, 0.0, 1.41, 4.0):
        assert abs(d.psi(t, 0.3) - r.psi(t, 0.3)) < 1e-27


def test_conventions_initial_slopes():
    # consistent: +2c/τ_i³ = d/dτ(c/τ²) at −τ_i; printed: −2c/τ_i³.
    tau_i = 3.0
    cons = CriticalSolution(C, tau_i, convention="consistent", digits=20)
    prin = CriticalSolution(C, tau_i, convention="printed", digits=20)
    with mp.workdps(30):
        eq = lambda t: mp.mpf(C) / t**2  # noqa: E731
        t0 = -mp.mpf(tau_i)
        assert abs(cons.dy0 - mp.diff(eq, t0)) < 1e-20
        assert abs(prin.dy0 + mp.diff(eq, t0)) < 1e-20
        assert abs(cons.y0 - eq(t0)) < 1e-20


def test_two_precisions_agree():
    # 20 and 45 target digits: the difference is below 1e-20.
    lo = CriticalSolution(C, 12.0, digits=20)
    hi = CriticalSolution(C, 12.0, digits=45)
    for t in (-11.0, -2.0, 0.5, 1.4):
        assert abs(lo.psi(t, 0.4) - hi.psi(t, 0.4)) < 1e-20


def test_psi_exactly_linear_in_gamma():
    # ψ̃(γ) = φ_δα̂ + γφ_osc: second differences in γ vanish to rounding at 30 digits, and the
    # γ-slope is φ_osc from its own ODE (mpmath odefun).
    sol = CriticalSolution(C, 5.0, digits=30)
    f = solve_mpmath(0, sol.tau0, 1, 0, dps=34)
    for t in (-2.0, 0.7, 1.3):
        p0, p1, p2 = (sol.psi(t, g) for g in (0.0, 0.5, 1.0))
        with mp.workdps(40):  # the combination itself at 40 digits
            assert abs(p0 - 2 * p1 + p2) < 1e-28
            assert abs((p2 - p0) - f(t)[0]) < 1e-25


def test_free_oscillation_left_by_each_convention():
    # Residual data at −τ_i against the slow solution: consistent δψ ≈ −(−6c/τ_i⁶) (series
    # remainder), printed δψ' = −4c/τ_i³. A free oscillation φ'' = −τ²φ has the WKB invariant
    # amplitude √|τ|·hypot(φ, φ'/τ) = const·(1 + O(τ⁻²)), hence at τ = −4 the scaled amplitude is
    # 6c·τ_i^{-5.5} (consistent) and 4c·τ_i^{-3.5} (printed), to the WKB error (~τ⁻²/2 ≈ 3%) and
    # the next series term (O(τ_i⁻⁴)); 10 % tolerance.
    slow = CriticalSolution(C, 16.0, convention="slow", digits=20)
    t = -4.0
    expected = {"consistent": lambda ti: 6 * C * ti**-5.5, "printed": lambda ti: 4 * C * ti**-3.5}
    for conv, law in expected.items():
        for ti in (8.0, 16.0):
            s = CriticalSolution(C, ti, convention=conv, digits=20)
            with mp.workdps(30):
                f = s.phi_da(t) - slow.phi_da(t)
                df = s.phi_da(t, True) - slow.phi_da(t, True)
                amp = float(mp.sqrt(abs(t)) * mp.hypot(f, df / t))
            assert abs(amp / law(ti) - 1) < 0.1, (conv, ti, amp, law(ti))


def test_bad_input():
    with pytest.raises(ParameterError, match="tau_i"):
        CriticalSolution(C, 0.0)
    with pytest.raises(ParameterError, match="tau_i"):
        CriticalSolution(C, -1.0)
    with pytest.raises(ParameterError, match="digits"):
        CriticalSolution(C, 1.0, digits=14)
    with pytest.raises(ParameterError, match="gamma"):
        CriticalSolution(C, 1.0).psi(0.0, float("nan"))
    with pytest.raises(ParameterError, match="convention"):
        CriticalSolution(C, 1.0, convention="other")
    with pytest.raises(ParameterError, match="c "):
        CriticalSolution(-1.0, 1.0)


def test_grid_evaluation_methods_agree():
    # The per-point closed form and the single Taylor-ODE pass (method="ode") on one grid:
    # both carry ≥ 16 digits, so float64 results agree to a few ulps of O(1) values.
    sol = CriticalSolution(C, 6.0, digits=16, basis="real")
    grid = np.linspace(-6.0, 3.0, 40)
    a = sol.evaluate(grid, "psi", gamma=0.4)
    b = sol.evaluate(grid, "psi", gamma=0.4, method="ode")
    assert np.max(np.abs(a - b)) < 1e-14
    with pytest.raises(ParameterError, match="tau_i"):
        sol.evaluate([-7.0], method="ode")


def test_slow_solution_from_series_matching():
    # Independent construction of the τ_i → ∞ limit: start the exact solution at τ = −12 from the
    # optimally truncated series (error ~1e-31) and compare with the closed-form slow solution
    # S = P + c(s0 e + s1 o) near the peak; the free oscillation left by the series error
    # grows at most like √(12/|τ|), so 1e-28 is safe.
    with mp.workdps(50):
        v, dv, err = slow_series(-12, C)
    assert err < 1e-30
    matched = CriticalSolution(C, 12.0, digits=32, initial=(v, dv))
    slow = CriticalSolution(C, 12.0, digits=32, convention="slow")
    for t in (-3.0, 0.0, 1.4035, 3.0):
        with mp.workdps(40):
            assert abs(matched.phi_da(t) - slow.phi_da(t)) < 1e-28


def _fingerprint(sol, taus):
    """Exact representations (mantissa, exponent) of everything the solution computes."""
    out = [sol.tau0, sol.y0, sol.dy0]
    for part in ("phi_da", "phi_osc"):
        out += [x for x in sol.coefficients[part]]
    for t in taus:
        for which in ("phi_da", "phi_osc", "psi"):
            out.append(sol.value(which, t, gamma=0.3))
            out.append(sol.value(which, t, gamma=0.3, derivative=True))
    out.append(sol.residual("psi", taus[1], gamma=0.3))
    parts = []
    for x in out:
        parts += [x.real, x.imag] if isinstance(x, mp.mpc) else [x]
    return [p._mpf_ for p in parts], sol.evaluate(taus, "psi", gamma=0.3)


@pytest.mark.parametrize("basis", ["d", "real"])
def test_results_do_not_depend_on_the_ambient_precision(basis):
    # Each computation carries its own precision (digits, eval_dps): built and evaluated with
    # the ambient mpmath precision at 15 or at 50 digits (above the working precision of
    # 16 + 10 + τ²/ln 10 digits at these τ), every number is bit-for-bit the same.
    from asymptotics import temporal_max

    taus = (-2.0, -0.5, 0.0, 1.41)
    results = []
    for ambient in (15, 50):
        with mp.workdps(ambient):
            sol = CriticalSolution(C, 2.0, digits=16, basis=basis)
            fp, grid = _fingerprint(sol, taus)
            m = temporal_max(sol, "psi", gamma=0.3, tau_end=2.0)
        results.append((fp, grid, m))
    (fp15, grid15, m15), (fp50, grid50, m50) = results
    assert fp15 == fp50
    np.testing.assert_array_equal(grid15, grid50)
    assert m15 == m50
