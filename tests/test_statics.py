"""Statics: closed forms vs continuation vs direct eigenvalue computations; folds; α → 0."""

import numpy as np
import pytest
from scipy.optimize import brentq

from truss import ParameterError, codegen, statics
from truss.statics import _closed_form as cf
from truss.statics._equilibrium import accel, accel_jacobian

BETA, L0C = 0.110, 0.655


def _params(mu, dalpha=0.0, model="quartic", alpha=None, beta=BETA, l0c=L0C):
    from truss.codegen import param_vector

    return param_vector(model, mu=mu, dalpha=dalpha, beta=beta, l0c=l0c, alpha=alpha)


@pytest.mark.parametrize("model", ["linear", "quartic"])
def test_closed_form_equilibria_are_zeros_of_generated_rhs(model):
    # The cubic g(ψ) = 0 of the closed forms and the generated equations must agree, which also
    # pins the sign convention of ψ_S (inverted state ψ_S < 0). Residual ~ rounding (1e-15).
    mod = codegen.load_model(model)
    coef = codegen.coefficient_values(BETA, L0C)
    for mu in (0.26, 0.3, 0.5):
        roots = cf.symmetric_equilibria(mu, coef)
        assert roots["inverted"] < roots["saddle"] < 0 < roots["natural"]
        for psi in roots.values():
            a = accel(mod, [psi, 0.0], _params(mu, model=model))
            assert np.max(np.abs(a)) < 1e-14


def test_mu_c_closed_form_vs_continuation_vs_eigenvalue():
    cp = statics.critical_points(beta=BETA, l0c=L0C)
    # continuation: branch point located by a sign change of det[F_X; τ] and Brent's method;
    # the corrector converges to 1e-12, so the point agrees to ~1e-11.
    br = statics.branch(0.35, mu_min=0.2, model="quartic", beta=BETA, l0c=L0C)
    bp = [s.mu for s in br.special if s.kind == "branch-point"]
    assert len(bp) == 1
    assert bp[0] == pytest.approx(cp.mu_c, abs=1e-10)

    # direct: the antisymmetric eigenvalue of the generated Jacobian at the (Newton-solved)
    # inverted equilibrium crosses zero at mu_c.
    def lam_a(mu):
        eq = statics.equilibrium(mu, model="quartic")
        return eq.mode("antisymmetric").eigenvalue

    mu_direct = brentq(lam_a, cp.mu_c - 2e-3, cp.mu_c + 0.05, xtol=1e-14)
    assert mu_direct == pytest.approx(cp.mu_c, abs=1e-11)
    # the paper's value μ_c = 1/4 is reproduced to the two digits it is quoted with
    assert cp.mu_c == pytest.approx(0.25, abs=1e-3)


def test_mu_star_closed_form_vs_continuation_vs_eigenvalue():
    cp = statics.critical_points(beta=BETA, l0c=L0C)
    br = statics.branch(0.35, mu_min=0.2, model="linear")
    folds = [s for s in br.special if s.kind == "fold"]
    assert len(folds) == 1
    # at a fold μ is quadratic in the arclength: the located μ* is accurate to ~1e-13
    assert folds[0].mu == pytest.approx(cp.mu_star, abs=1e-11)
    assert folds[0].q[0] == pytest.approx(cp.psi_star, abs=1e-6)
    # direct: at (ψ*, μ*) the accelerations vanish and the symmetric eigenvalue is zero
    mod = codegen.load_model("quartic")
    p = _params(cp.mu_star)
    assert np.max(np.abs(accel(mod, [cp.psi_star, 0.0], p))) < 1e-14
    lam = np.linalg.eigvals(accel_jacobian(mod, [cp.psi_star, 0.0], p)).real
    assert np.min(np.abs(lam)) < 1e-13
    # paper: μ* ≈ 0.247 (three digits); we get 0.24628
    assert cp.mu_star == pytest.approx(0.247, abs=1e-3)
    assert cp.mu_star < cp.mu_c  # the inverted state is lost to the pitchfork first


def test_periods_closed_form_vs_generated_jacobian_and_t_osc():
    coef = codegen.coefficient_values(BETA, L0C)
    m_s, m_a = cf.modal_masses(codegen.load_model("quartic").kinetic, _params(0.25))
    for state in ("inverted", "natural"):
        eq = statics.equilibrium(0.3, state=state)
        psi = eq.q[0]
        # closed forms use the masses read from the generated kinetic energy and the Hessian
        # from the coefficients; the eigenvalues come from the generated Jacobian (1e-12).
        assert eq.mode("symmetric").omega == pytest.approx(
            cf.omega_symmetric(psi, 0.3, coef, m_s), rel=1e-12
        )
        assert eq.mode("antisymmetric").omega == pytest.approx(
            cf.omega_antisymmetric(psi, 0.3, coef, m_a), rel=1e-12
        )
    # t_osc is the symmetric period of the natural state at μ = 1/4: the paper prints 9.477
    # (four digits); we get 9.4790, i.e. 2e-4 relative.
    cp = statics.critical_points()
    assert cp.t_osc == pytest.approx(9.477, rel=3e-4)
    others = [
        r["period_natural"]
        for r in statics.oscillation_periods(0.25)
        if not (r["state"] == "natural" and r["mode"] == "symmetric")
    ]
    assert all(abs(p - 9.477) > 0.5 for p in others)


def test_imperfect_fold_symmetric_and_two_thirds_law():
    cp = statics.critical_points()
    d = np.array([1e-6, 1e-5, 1e-4])
    mu_f = statics.imperfect_fold(d)
    assert np.allclose(statics.imperfect_fold(-d), mu_f, rtol=0, atol=1e-11)  # ±δα̂ symmetry
    assert np.all(mu_f > cp.mu_c)  # subcritical pitchfork: the imperfect state is lost earlier
    # imperfect subcritical pitchfork: μ_fold − μ_c ∝ |δα̂|^{2/3} to leading order, with a
    # relative correction O(|δα̂|^{1/3}) (≈ 0.05 at 1e-4), so the fitted slope is 2/3 ± 0.005
    slope = np.polyfit(np.log(d), np.log(mu_f - cp.mu_c), 1)[0]
    assert slope == pytest.approx(2 / 3, abs=0.005)
    # direct check of one fold: the equilibrium there has a zero eigenvalue
    br = statics.branch(0.3, mu_min=0.0, dalpha=1e-3, stop_at_fold=True, h_max=5e-3)
    f = [s for s in br.special if s.kind == "fold"][0]
    lam = np.linalg.eigvals(accel_jacobian(codegen.load_model("quartic"), f.q, _params(f.mu, 1e-3)))
    assert np.min(np.abs(lam.real)) < 1e-9


def test_calibration_reproduces_targets_by_continuation():
    b, lc = statics.truss_for_thresholds(0.25, 0.247)
    # independent check by continuation at the calibrated parameters
    br = statics.branch(0.35, mu_min=0.2, model="quartic", beta=b, l0c=lc)
    got = {s.kind: s.mu for s in br.special}
    assert got["branch-point"] == pytest.approx(0.25, abs=1e-10)
    assert got["fold"] == pytest.approx(0.247, abs=1e-10)
    # close to the paper's choice (0.110, 0.655): the paper's values are rounded
    assert b == pytest.approx(0.110, rel=0.01) and lc == pytest.approx(0.655, rel=0.01)


def test_exact_equilibrium_converges_to_reduced_at_order_alpha_squared():
    ref = statics.equilibrium(0.3, dalpha=0.05, model="quartic").q
    alphas = np.array([0.08, 0.04, 0.02])
    err = []
    for a in alphas:
        q = statics.equilibrium(0.3, dalpha=0.05, model="exact", alpha=a).q
        z = statics.to_reduced(
            "exact", np.concatenate([q, np.zeros(4)]), mu=0.3, dalpha=0.05, alpha=a
        )
        err.append(np.max(np.abs(z[:2] - ref)))
    order = np.polyfit(np.log(alphas), np.log(err), 1)[0]
    # the reduced energy is the O(α⁴) term of the exact one, next term O(α⁶): error O(α²)
    assert order == pytest.approx(2.0, abs=0.15)


def test_bad_input():
    with pytest.raises(ParameterError, match="mu"):
        statics.equilibrium(0.2)  # below the fold: no inverted state
    with pytest.raises(ParameterError, match="model"):
        statics.imperfect_fold(1e-3, model="linear")
    with pytest.raises(ParameterError, match="beta"):
        statics.critical_points(beta=-1)
    with pytest.raises(ParameterError, match="mu"):
        statics.equilibrium(float("nan"))
    with pytest.raises(ParameterError, match="alpha"):
        statics.equilibrium(0.3, model="exact")


def test_exact_truss_critical_points_converge_at_order_alpha_squared():
    # continuation of the exact truss (in the chart (ψ_S, ψ_A, W_S, W_A)) locates its own
    # branch point and fold; they tend to the reduced model's closed forms like α²
    cp = statics.critical_points()
    alphas = np.array([0.1, 0.05, 0.025])
    d_bp, d_fold = [], []
    for a in alphas:
        br = statics.branch(0.3, mu_min=0.2, model="exact", alpha=a)
        got = {s.kind: s.mu for s in br.special}
        d_bp.append(abs(got["branch-point"] - cp.mu_c))
        d_fold.append(abs(got["fold"] - cp.mu_star))
    for d in (d_bp, d_fold):
        assert np.polyfit(np.log(alphas), np.log(d), 1)[0] == pytest.approx(2.0, abs=0.1)


def test_closed_forms_in_beta_and_l0c(rng):
    # The elimination cubic degenerates (a3 b3 = a4 b2); by hand / SymPy: ψ_c = -L(L+2)/4,
    # μ_c = L²(L+2)/16 + 2β(L²+2L+2)/(L(L+2)²), ψ* = -(β/2)^{1/3},
    # μ* = (4β + 3·2^{1/3}β^{2/3})/(2(L+2)). The pitchfork is on the inverted branch iff ψ_c < ψ*.
    n_pitch = n_fold = 0
    for beta, lc in zip(rng.uniform(0.05, 0.3, 12), rng.uniform(0.3, 1.5, 12), strict=True):
        coef = codegen.coefficient_values(beta, lc)
        mu_s, psi_s = cf.fold_closed_form(coef)
        assert psi_s == pytest.approx(-((beta / 2) ** (1 / 3)), rel=1e-13)
        assert mu_s == pytest.approx(
            (4 * beta + 3 * 2 ** (1 / 3) * beta ** (2 / 3)) / (2 * (lc + 2)), rel=1e-13
        )
        psi_c = -lc * (lc + 2) / 4
        if psi_c < psi_s:
            n_pitch += 1
            mu_c, psi = cf.pitchfork_closed_form(coef)
            assert psi == pytest.approx(psi_c, rel=1e-13)
            mu_ref = lc**2 * (lc + 2) / 16 + 2 * beta * (lc**2 + 2 * lc + 2) / (lc * (lc + 2) ** 2)
            assert mu_c == pytest.approx(mu_ref, rel=1e-13)
            assert cf.loss_of_inverted_state(coef) == (mu_c, "pitchfork")
        else:
            n_fold += 1
            with pytest.raises(cf.NoAsymmetricInstability):
                cf.pitchfork_closed_form(coef)
            assert cf.loss_of_inverted_state(coef) == (mu_s, "fold")
    assert n_pitch and n_fold  # both regimes were exercised


def test_fold_first_regime_by_continuation():
    # β = 0.25, L0C = 0.36: ψ_c = -0.2124 > ψ* = -0.5, so the inverted branch reaches the fold
    # with f > 0: continuation meets the fold first (a branch point only later, on the saddle)
    cp = statics.critical_points(beta=0.25, l0c=0.36)
    assert cp.mu_c is None and cp.loss == "fold"
    br = statics.branch(cp.mu_star + 0.1, mu_min=0.2, beta=0.25, l0c=0.36)
    assert br.special[0].kind == "fold"
    assert br.special[0].mu == pytest.approx(cp.mu_star, abs=1e-10)
