"""Maxima, envelope and phase-optimal maximum of the critical equation; precision policy."""

import math

import mpmath as mp
import numpy as np
import pytest

from asymptotics import (
    CriticalSolution,
    _basis,
    cancellation_digits,
    confirm,
    envelope,
    phase_optimal_max,
    temporal_max,
    working_dps,
)
from asymptotics._precision import GUARD_DIGITS

C = 0.385


@pytest.mark.parametrize("which, gamma", [("phi_da", 0.0), ("phi_osc", 0.0), ("psi", 0.8)])
def test_temporal_max_is_a_critical_point_and_the_grid_max(which, gamma):
    # Independent of the DOP853 candidate search: the closed form on a dense grid never exceeds
    # the refined maximum (grid spacing 0.02 < a tenth of the local half period π/|τ| for
    # |τ| ≤ 5), and the derivative vanishes there (refined at 16 digits).
    sol = CriticalSolution(C, 5.0, digits=16)
    m = temporal_max(sol, which, gamma=gamma, tau_end=4.0)
    grid = np.linspace(-5.0, 4.0, 451)
    vals = sol.evaluate(grid, which, gamma=gamma)
    assert vals.max() <= m.value + 1e-12
    assert m.interior
    assert abs(float(sol.value(which, m.tau, gamma=gamma, derivative=True))) < 1e-12


def test_slow_solution_argmax_independent_of_start():
    # The slow solution does not depend on τ_i (no free oscillation): identical maxima.
    a = temporal_max(CriticalSolution(C, 6.0, convention="slow", digits=20), "phi_da")
    b = temporal_max(CriticalSolution(C, 11.0, convention="slow", digits=20), "phi_da")
    assert abs(a.tau - b.tau) < 1e-12 and abs(a.value - b.value) < 1e-12


def test_envelope_bounds_phi_osc():
    # φ_osc = 2 Re(C± u_{1,2}) exactly, hence |φ_osc| ≤ 2|C±||u| everywhere (up to rounding),
    # with near-equality at the crests for τ > 2 (outgoing wave; WKB error O(τ⁻²)).
    sol = CriticalSolution(C, 4.0, digits=16)
    taus = np.linspace(-4.0, 6.0, 301)
    em, ep = envelope(sol, taus)
    phi = np.abs(sol.evaluate(taus, "phi_osc"))
    assert np.all(phi <= ep + 1e-12) and np.all(phi <= em + 1e-12)
    late = taus > 3
    assert np.max(phi[late] / ep[late]) > 0.97


def test_phase_optimal_is_a_maximum_over_tau_i():
    # The returned τ_i beats its neighbours ±0.01 on the closed form.
    g = 0.6
    ti, ext = phase_optimal_max(C, g, 4.0, digits=16, nscan=24)
    assert 4.0 <= ti <= math.sqrt(16 + 4 * math.pi)
    for d in (-0.01, 0.01):
        other = temporal_max(CriticalSolution(C, ti + d, digits=16), "psi", gamma=g)
        assert other.value <= ext.value + 1e-9


def test_phase_optimal_phi_osc_peak_tends_to_max_of_abs_u2():
    # For large τ_i the incoming free wave is 2Re(C₋ u2) with u2 = D_{-1/2}((−1+i)τ); maximising
    # over the phase puts the crest at the maximum of |u2(τ)| (closed form, located with
    # mpmath's findroot). Large γ makes ψ̃ ≈ γφ_osc; the residual shift is O(1/γ) and O(τ_i^-2).
    with mp.workdps(30):
        f = lambda t: abs(_basis.d_basis(t)[1])  # noqa: E731
        t_star = mp.findroot(lambda t: mp.diff(f, t), 1.1)
    _, ext = phase_optimal_max(C, 1e6, 10.0, digits=16, nscan=32)
    assert abs(ext.tau - float(t_star)) < 0.02


def _kummer_sum(a, b, z):
    """₁F₁(a; b; z) summed term by term at the current precision, with no safeguard against
    cancellation; returns (sum, largest |term|)."""
    term = total = mp.mpc(1)
    biggest = mp.mpf(1)
    tiny = mp.mpf(10) ** (-mp.mp.dps - 5)
    k = 0
    while k < 4 * abs(z) + 20 or abs(term) > tiny:
        term *= (a + k) / ((b + k) * (k + 1)) * z
        total += term
        biggest = max(biggest, abs(term))
        k += 1
    return total, biggest


@pytest.mark.parametrize("tau", [3.0, 5.0, 7.0])
def test_precision_policy_against_the_cancellation_it_estimates(tau):
    # D_{-1/2}((1+i)τ) contains ₁F₁(1/4; 1/2; iτ²), whose terms grow to ~e^{τ²} while the sum
    # is O(1). Measured on the series itself (against mpmath's hyp1f1 at 40 extra digits): the
    # digits lost are at most the policy's estimate (and within 3 of it); summing at
    # working_dps(d, τ) gives d correct digits, summing without the cancellation allowance does
    # not once the loss exceeds the guard digits.
    d = 20
    a, b, z = mp.mpf(1) / 4, mp.mpf(1) / 2, mp.mpc(0, tau * tau)
    with mp.workdps(working_dps(d, tau) + 40):
        ref = mp.hyp1f1(a, b, z)
        total, biggest = _kummer_sum(a, b, z)
        lost = float(mp.log10(biggest / abs(total)))
    assert cancellation_digits(tau) - 3 <= lost <= cancellation_digits(tau)
    scale = max(1.0, float(abs(ref)))
    with mp.workdps(working_dps(d, tau)):
        err = float(abs(_kummer_sum(a, b, z)[0] - ref)) / scale
    assert err < 10.0**-d
    if lost > GUARD_DIGITS + 2:
        with mp.workdps(d + GUARD_DIGITS):
            err = float(abs(_kummer_sum(a, b, z)[0] - ref)) / scale
        assert err > 10.0**-d


def test_confirm():
    def compute(d):
        with mp.workdps(working_dps(d, 20.0)):
            return _basis.d_basis(-20.0)[0]

    _, diff = confirm(compute, 25)
    assert diff < 1e-25
    with pytest.raises(ArithmeticError):
        confirm(lambda d: mp.mpf(d), 20)  # results that depend on the precision are caught
