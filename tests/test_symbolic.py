"""The symbolic derivation against the paper's printed formulas and against itself.

Exact comparisons are made on DIFFERENCES (``cancel``/``simplify`` of a - b == 0); where the
derivation and the print differ, the test asserts the derived form and that the printed one is
different, as documented in docs/reproduction/derivation.rst.
"""

import math

import numpy as np
import pytest
import sympy as sp

from truss import symbolic as S
from truss.symbolic import _expansion as X
from truss.symbolic import _paper as P
from truss.symbolic._geometry import exact_energy, theta_L, theta_R, w_L, w_R
from truss.symbolic._symbols import (
    L0C,
    W_A,
    W_S,
    B,
    alpha,
    beta,
    dalpha,
    dl,
    dpsi_A,
    dpsi_S,
    k,
    l0,
    l0c,
    mu,
    psi_A,
    psi_S,
)


def is_zero(expr):
    return sp.simplify(sp.cancel(sp.expand(expr))) == 0


@pytest.fixture(scope="module")
def coefs():
    return S.coefficients()


@pytest.mark.parametrize("name", ["a0", "a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4"])
def test_coefficients_equal_printed(coefs, name):
    # b1 is printed with L_{0c}: equal only when read as L_{0C} (the transcription does that).
    assert is_zero(coefs[name] - P.coefficients()[name])


def test_coefficients_positive_at_paper_parameters(coefs):
    # "the signs of terms ... have been chosen so that all of the above constants are positive"
    for name in ("a0", "a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4"):
        assert float(coefs[name].subs({beta: 0.11, L0C: 0.655})) > 0


def test_u0_has_the_imperfection_constant(coefs):
    # Derived U0 = printed U0 + beta*dalpha^2/12 (a constant: irrelevant for the dynamics).
    assert is_zero(coefs["U0"] - P.coefficients()["U0"] - beta * dalpha**2 / 12)
    assert not is_zero(coefs["U0"] - P.coefficients()["U0"])


def test_widths_equal_printed():
    w = S.slaved_widths()
    pw = P.slaved_widths()
    assert is_zero(w["W_S"] - pw["W_S"])
    assert is_zero(w["W_A"] - pw["W_A"])


@pytest.mark.parametrize("convention", ["code", "paper"])
def test_energy_W_part_equals_printed(convention):
    # 192 U minus the printed W-dependent part must not depend on W_S, W_A (it is g_U).
    e = X.expanded_energy(convention)
    g_u = sp.expand(192 * e - P.energy_W_known_part())
    assert sp.diff(g_u, W_S) == 0 and sp.diff(g_u, W_A) == 0


def test_paper_convention_reproduces_printed_energy():
    # With the paper's eq. (rescalings) literally (theta_L = alpha(psi_S - psi_A/2)) the reduced
    # energy is the printed one up to the constant beta*dalpha^2/12.
    red = X.reduced_energy(convention="paper")
    assert is_zero(red - P.reduced_energy() - beta * dalpha**2 / 12)


def test_code_convention_flips_the_imperfection_term():
    red = S.reduced_energy()
    paper = P.reduced_energy() + beta * dalpha**2 / 12
    assert is_zero(red - paper.subs(psi_A, -psi_A))
    assert not is_zero(red - paper)
    # The code's psi_A is (theta_L - theta_R)/alpha:
    v = X.rescaled_variables("code")
    assert sp.expand(v["psi_L"] - v["psi_R"]) == psi_A


def test_expansion_lower_orders_vanish():
    ser = X._energy_series("code", 4)
    assert all(sp.cancel(c) == 0 for c in ser[:4])


def test_linear_equations_are_dyn1B_dyn2B_in_code_convention():
    # dyn1B/dyn2B are printed for d^2/dt~^2 / t_osc^2 = d^2/dt^^2 (natural time).
    eom = S.equations_of_motion("linear")
    assert is_zero(eom["rhs"][2] - P.dyn1B())
    assert is_zero(eom["rhs"][3] - P.dyn2B())


def test_paper_convention_euler_lagrange_contradicts_dyn2B():
    # Euler-Lagrange of the printed energy (paper convention) has -a0*dalpha, not +a0*dalpha.
    u = P.reduced_energy()
    acc_a = sp.expand(-sp.diff(u, psi_A) / sp.Rational(1, 2)).subs(psi_A, 0)
    assert is_zero(acc_a + beta * dalpha / 3)
    assert not is_zero(acc_a - P.dyn2B().subs(psi_A, 0))


def test_quartic_equations_are_euler_lagrange_of_reduced_energy():
    eom = S.equations_of_motion("quartic")
    u = S.reduced_energy()
    assert is_zero(eom["rhs"][2] + sp.diff(u, psi_S) / 2)
    assert is_zero(eom["rhs"][3] + 2 * sp.diff(u, psi_A))
    # and they reduce to the linear ones to first order in psi_A
    lin = S.equations_of_motion("linear")
    eps = sp.Symbol("eps")
    diff_s = sp.expand((eom["rhs"][2] - lin["rhs"][2]).subs(psi_A, eps * psi_A))
    diff_a = sp.expand((eom["rhs"][3] - lin["rhs"][3]).subs(psi_A, eps * psi_A))
    assert diff_s.coeff(eps, 0) == 0 and diff_s.coeff(eps, 1) == 0
    assert diff_a.coeff(eps, 0) == 0 and diff_a.coeff(eps, 1) == 0


def test_kinetic_energy_prefactor():
    kin = S.kinetic_energy()
    # natural time: T~ = psi_S'^2 + psi_A'^2/4
    assert sp.expand(kin["leading"] - (dpsi_S**2 + dpsi_A**2 / 4)) == 0
    # In the paper's time t~ = t^/t_osc, d/dt^ = (1/t_osc) d/dt~: the prefactor is 1/t_osc^2,
    # not the printed 1/t_osc.
    t = P.t_osc
    in_paper_time = kin["leading"].subs({dpsi_S: dpsi_S / t, dpsi_A: dpsi_A / t})
    assert is_zero(in_paper_time - P.kinetic_energy() / t)
    assert not is_zero(in_paper_time - P.kinetic_energy())


def test_inertial_correction_is_higher_order():
    corr = S.kinetic_energy()["inertial_correction"]
    eps = X.EPSILON
    assert sp.expand(corr).subs(eps, 0) == 0  # no O(1) term: O(alpha^2) relative
    assert sp.expand(corr / eps**2).subs(eps, 0) != 0


def test_printed_total_energy_is_the_geometry():
    # eq. (totalenergy) with arctan(x, y) = atan2(y, x) equals U_springs + U_B from the
    # geometric relations; the other argument order does not.
    rng = np.random.default_rng(7)
    ours = exact_energy()
    printed = P.total_energy()
    swapped = P.total_energy(lambda x, y: sp.atan2(x, y))
    for _ in range(5):
        vals = {
            k: 1.0,
            l0: 1.0,
            l0c: 0.655,
            B: 0.01,
            alpha: 0.2,
            dalpha: rng.uniform(-0.3, 0.3),
            dl: 0.01,
            w_L: rng.uniform(0.9, 1.0),
            w_R: rng.uniform(0.9, 1.0),
            theta_L: rng.uniform(-0.3, 0.3),
            theta_R: rng.uniform(-0.3, 0.3),
        }
        a, b, c = (float(e.evalf(30, subs=vals)) for e in (ours, printed, swapped))
        assert math.isclose(a, b, rel_tol=1e-14)
        assert not math.isclose(a, c, rel_tol=1e-3)


def test_mu_definition_reference_length():
    # U0's mu^2 term (2 + L0C)^2 mu^2 / 6 is the energy of the flat truss compressed by dl
    # (three equal springs in series: k dl^2/6) only with dl = alpha^2 mu (2 l0 + l0c).
    flat = sp.Rational(1, 6) * ((2 + L0C) * mu) ** 2
    assert is_zero(S.coefficients()["U0"].subs(dalpha, 0) - beta / 3 - flat)


def test_mu_relative_to_l0_contradicts_print():
    # With mu = dl/(alpha^2 l0) instead, a3 and b2 lose a factor (2 + L0C).
    e = X.expanded_energy("code", mu_length="l0")
    t = X.coefficient_table(X.reduced_energy(e, X.slaved_widths(e)))
    assert t["a3"] == sp.Rational(2, 3)
    assert is_zero(t["b2"] * (2 + L0C) - P.coefficients()["b2"])
    assert not is_zero(t["a3"] - P.coefficients()["a3"])


def test_symbolic_api_is_consistent_with_derivation():
    red = S.reduced_energy()
    w = S.slaved_widths()
    e = S.expanded_energy()
    assert is_zero(e.subs({W_S: w["W_S"], W_A: w["W_A"]}) - red)
    # widths minimise the energy (its W-Hessian is positive definite)
    h = sp.hessian(e, (W_S, W_A))
    assert all(ev > 0 for ev in h.eigenvals())
