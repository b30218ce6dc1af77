"""The critical equation in float64 (:class:`asymptotics.Float64Solution`) against the closed form
at 30-40 digits: the fundamental system, solutions, temporal and phase-optimal maxima, each
within its own error estimate; and the engine's choice between float64 and the closed form."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest

from asymptotics import (
    FLOAT64_FLOOR,
    CriticalSolution,
    Float64Solution,
    _basis,
    envelope,
    phase_optimal_max,
    temporal_max,
)
from asymptotics._float64 import basis, homogeneous
from truss.engine import Request, answer
from truss.sections import CRITICAL_EQUATION

C = 0.3855
TAUS = np.array([-29.5, -12.0, -7.3, -2.1, -0.49, -0.3, 0.0, 0.2, 0.51, 1.7, 5.5, 12.0, 30.1])


def _mp(values):
    return np.array([float(v) for v in values])


def test_homogeneous_basis_is_the_real_basis_with_unit_wronskian():
    e, de, o, do = homogeneous(TAUS)
    with mp.workdps(40):
        ref = np.array([_mp(_basis.real_basis(mp.mpf(float(t)))) for t in TAUS])  # e, o, e', o'
    scale = np.maximum(1.0, np.abs(TAUS))
    assert np.all(np.abs(e - ref[:, 0]) <= 128 * np.finfo(float).eps)
    assert np.all(np.abs(o - ref[:, 1]) <= 128 * np.finfo(float).eps)
    assert np.all(np.abs(de - ref[:, 2]) <= 128 * np.finfo(float).eps * scale)
    assert np.all(np.abs(do - ref[:, 3]) <= 128 * np.finfo(float).eps * scale)
    assert np.allclose(e * do - o * de, 1.0, rtol=0, atol=1e-12)  # the Wronskian
    # parity: E even, O odd
    assert np.array_equal(homogeneous(-TAUS)[0], e) and np.array_equal(homogeneous(-TAUS)[2], -o)


def test_particular_solution_is_the_hypergeometric_one_within_its_bound():
    _, _, _, _, p, dp, err = basis(TAUS, 31.0)
    with mp.workdps(40):
        ref = np.array([_mp(_basis.particular(mp.mpf(float(t)))[:2]) for t in TAUS])
    assert np.all(np.abs(p - ref[:, 0]) <= err)
    assert np.all(np.abs(dp - ref[:, 1]) <= err)
    assert err.max() < 1e-10  # the bound is not vacuous


@pytest.mark.parametrize("convention", ["consistent", "printed", "slow"])
@pytest.mark.parametrize("tau_i", [1.5, 4.0, 8.0, 21.0, 30.0])
def test_solutions_agree_with_the_closed_form_within_their_estimate(convention, tau_i):
    f = Float64Solution(C, tau_i, convention=convention)
    s = CriticalSolution(C, tau_i, convention=convention, digits=30, basis="real")
    taus = np.linspace(-tau_i, 5.0, 17)
    for which, gamma in (("phi_da", 0.0), ("phi_osc", 0.0), ("psi", 0.7), ("psi", -3.0)):
        for derivative in (False, True):
            v, err = f.evaluate_with_error(taus, which, gamma=gamma, derivative=derivative)
            ref = np.array(
                [float(s.value(which, t, gamma=gamma, derivative=derivative)) for t in taus]
            )
            assert np.all(np.abs(v - ref) <= err), (which, derivative)
            assert np.all(err <= FLOAT64_FLOOR * max(1.0, np.abs(ref).max()))


def test_custom_initial_data():
    f = Float64Solution(C, 5.0, initial=(0.3, -0.2))
    s = CriticalSolution(C, 5.0, digits=30, basis="real", initial=(0.3, -0.2))
    assert f.convention == "custom"
    for t in (-5.0, -1.0, 2.0):
        assert abs(f.value("phi_da", t) - float(s.value("phi_da", t))) <= f.value_error("phi_da", t)


@pytest.mark.parametrize("tau_i", [1.5, 4.0, 12.0, 25.0])
def test_temporal_maxima_agree_with_the_closed_form_within_their_estimates(tau_i):
    f = Float64Solution(C, tau_i)
    s = CriticalSolution(C, tau_i, digits=30, basis="real")
    for which, absolute, gamma in (("phi_da", False, 0), ("phi_osc", True, 0), ("psi", False, 0.7)):
        a = temporal_max(s, which, absolute=absolute, gamma=gamma)
        b = temporal_max(f, which, absolute=absolute, gamma=gamma)
        assert abs(a.value - b.value) <= b.value_error + a.value_error
        assert abs(a.tau - b.tau) <= b.tau_error + a.tau_error
        assert b.value_error < 1e-12 * max(1.0, abs(b.value)) * 1e3


def test_phase_optimal_maximum_and_envelope_agree_with_the_closed_form():
    ti_f, ext_f = phase_optimal_max(C, 0.5, 4.0, method="float64")
    ti_c, ext_c = phase_optimal_max(C, 0.5, 4.0, digits=20, basis="real")
    assert abs(ext_f.value - ext_c.value) <= ext_f.value_error + ext_c.value_error + 1e-13
    # τ_i at a maximum is located to about sqrt(value error / curvature)
    assert abs(ti_f - ti_c) < 1e-5
    taus = np.array([-3.0, -1.5, 2.0, 4.0])
    f, s = Float64Solution(C, 4.0), CriticalSolution(C, 4.0, digits=30)
    for a, b in zip(envelope(f, taus), envelope(s, taus), strict=True):
        assert np.allclose(a, b, rtol=1e-11, atol=0)


def test_the_engine_takes_float64_unless_the_target_needs_the_closed_form():
    def compute(attempt, subset):
        from truss.engine import Outcome

        sol = (
            Float64Solution(C, 4.0)
            if attempt.method == "float64"
            else CriticalSolution(C, 4.0, digits=max(16, -int(math.log10(attempt.rtol)) + 2))
        )
        ext = temporal_max(sol, "phi_da")
        return Outcome(np.array([ext.value]), np.array([ext.value_error]), payload=attempt)

    out, choice = answer(Request(CRITICAL_EQUATION), compute)
    assert choice.method == "float64" and choice.error_estimate <= FLOAT64_FLOOR
    out, choice = answer(Request(CRITICAL_EQUATION, target=1e-3), compute)
    assert choice.method == "float64" and choice.meets_target
    out, choice = answer(Request(CRITICAL_EQUATION, target=1e-14, rtol=1e-16), compute)
    assert choice.method == "closed-form" and choice.error_estimate <= 1e-14
