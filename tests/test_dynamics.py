"""Reference dynamics: symmetry, linearity, protocols, the located maximum, α → 0, bad input."""

import numpy as np
import pytest
from scipy.integrate import quad

from truss import ParameterError, codegen, statics
from truss.dynamics import _protocols as P
from truss.dynamics import available_models, initial_state, phase_envelope, simulate

TIGHT = dict(rtol=1e-12, atol=1e-15)


def test_perfect_truss_keeps_psi_a_identically_zero():
    for model in ("linear", "quartic"):
        r = simulate(0.1, dalpha=0.0, psi_a0=0.0, model=model)
        # ψ_A = 0 is invariant: the generated right-hand side is odd in ψ_A (exactly 0)
        assert r.max_abs_psi_a == 0.0
        assert np.all(r.psi[1] == 0.0)


@pytest.mark.parametrize("model", ["linear", "quartic"])
def test_flipping_dalpha_flips_psi_a(model):
    a = simulate(0.2, dalpha=2e-3, model=model, **TIGHT)
    b = simulate(0.2, dalpha=-2e-3, model=model, **TIGHT)
    t = np.linspace(0, a.t_snap_natural, 200)
    za, zb = a.trajectory.reduced(t), b.trajectory.reduced(t)
    # mirror symmetry ψ_A → −ψ_A, δα̂ → −δα̂: identical steps, so equal to rounding
    assert np.max(np.abs(za[1] + zb[1])) < 1e-12 * np.max(np.abs(za[1]))
    assert np.max(np.abs(za[0] - zb[0])) < 1e-12
    assert a.max_abs_psi_a == pytest.approx(b.max_abs_psi_a, rel=1e-12)


def test_linearity_in_dalpha_and_in_precursor_linear_model():
    # linear model: ψ_S does not see ψ_A and ψ_A solves a linear ODE forced by a0 δα̂, so
    # max|ψ_A| ∝ δα̂ (ψ_A⁰ = 0) and ∝ ψ_A⁰ (δα̂ = 0); with rtol 1e-12 the ratios hold to 1e-9.
    for rate in (0.05, 0.5):
        m1 = simulate(rate, dalpha=1e-4, **TIGHT).max_abs_psi_a
        m2 = simulate(rate, dalpha=3e-4, **TIGHT).max_abs_psi_a
        assert m2 / m1 == pytest.approx(3.0, rel=1e-9)
        p1 = simulate(rate, psi_a0=1e-4, phase=0.7, **TIGHT).max_abs_psi_a
        p2 = simulate(rate, psi_a0=5e-3, phase=0.7, **TIGHT).max_abs_psi_a
        assert p2 / p1 == pytest.approx(50.0, rel=1e-9)


def test_initial_state_precursor_and_slow_manifold():
    kw = dict(mu0=0.35, dalpha=1e-3, psi_a0=2e-3, model="linear")
    eq = statics.equilibrium(0.35, dalpha=1e-3, model="linear")
    w_a = eq.mode("antisymmetric").omega
    phases = np.array([0.0, 0.5, np.pi / 2])
    y = initial_state(0.2, phase=phases, protocol="rest", **kw)
    assert y.shape == (3, 4)
    np.testing.assert_allclose(y[:, 1], eq.q[1] + 2e-3 * np.cos(phases), rtol=0, atol=1e-16)
    np.testing.assert_allclose(y[:, 3], -2e-3 * w_a * np.sin(phases), rtol=0, atol=1e-16)
    assert np.all(y[:, 2] == 0)
    # slow manifold: dψ/dt̂ = −r dψ_eq/dμ; compare with a finite difference of the
    # equilibrium (central, h = 1e-5: error ~h² ψ''' ~ 1e-10)
    h = 1e-5
    dq = (
        statics.equilibrium(0.35 + h, dalpha=1e-3, model="linear").q
        - statics.equilibrium(0.35 - h, dalpha=1e-3, model="linear").q
    ) / (2 * h)
    rate_t_osc = np.array([0.1, 0.4])
    ys = initial_state(rate_t_osc, protocol="slow-manifold", **kw)
    r_nat = rate_t_osc / 9.477
    np.testing.assert_allclose(ys[:, 2], -r_nat * dq[0], rtol=1e-8)


def _startup_amplitude(rate, protocol):
    """Max |ψ_S − ψ_S,eq(μ(t))| over three symmetric periods after the start (natural time)."""
    r = simulate(
        rate,
        protocol=protocol,
        window=(0.0, 9.0),
        rtol=1e-12,
        atol=1e-14,
        time_unit="natural",
        mu0=0.5,
    )
    t = np.linspace(0, 9 * 0.999, 300)
    z = r.trajectory.reduced(t)
    mu = P.mu_of_t(t, 0.5, rate, protocol)
    coef = codegen.coefficient_values()
    eq = np.array([statics.symmetric_equilibria(m, coef)["inverted"] for m in mu])
    return np.max(np.abs(z[0] - eq))


def test_start_protocols_orders_of_the_startup_oscillation():
    # sudden start from rest: start-up oscillation O(r); slow manifold to first order: O(r²)
    # (the adiabatic lag itself is O(r²) too). Halving r divides them by ~2 and ~4.
    r1, r2 = 4e-3, 2e-3
    rest = _startup_amplitude(r1, "rest") / _startup_amplitude(r2, "rest")
    slow = _startup_amplitude(r1, "slow-manifold") / _startup_amplitude(r2, "slow-manifold")
    assert rest == pytest.approx(2.0, rel=0.05)
    assert slow == pytest.approx(4.0, rel=0.1)


def test_ramp_protocol_mu_law():
    t = np.linspace(0, 30, 301)
    mu = P.mu_of_t(t, 0.4, 0.01, "ramp", 10.0)
    mud = P.mudot_of_t(t, 0.4, 0.01, "ramp", 10.0)
    # μ̇ is the derivative of μ (central differences, error O(h²) = 1e-4 · |μ'''| ~ 1e-8)
    np.testing.assert_allclose(np.gradient(mu, t)[1:-1], mud[1:-1], atol=2e-6)
    assert mud[0] == 0 and mud[-1] == -0.01

    # and μ is μ0 plus the integral of μ̇ (adaptive quadrature, through the end of the ramp)
    def mudot(u):
        return P.mudot_of_t(u, 0.4, 0.01, "ramp", 10.0)

    for tk in (3.0, 10.0, 17.5, 30.0):
        integral = sum(quad(mudot, a, b)[0] for a, b in ((0.0, min(tk, 10.0)), (10.0, tk)) if b > a)
        assert P.mu_of_t(tk, 0.4, 0.01, "ramp", 10.0) == pytest.approx(0.4 + integral, abs=1e-13)


def test_precursor_is_the_free_antisymmetric_oscillation():
    # Unloading very slowly (μ moves by 2e-4 over the window), the precursor alone
    # (δα̂ = 0) is the free oscillation ψ_A⁰ cos(ω_A t̂ + φ), with ω_A² = f/m_A from the paper's
    # coefficients (f = b1 − b2 μ + b3 ψ_S², ψ_S the inverted root of the cubic, m_A = 1/2).
    b, lc, mu = 0.110, 0.655, 0.35
    a1, a2, a3, a4 = 2 * b / 3, 4 * b / 3, 2 * (lc + 2) / 3, 2 / 3
    b1, b2, b3 = (
        b * (lc**2 + 2 * lc + 2) / (3 * lc**2),
        (lc + 2) ** 2 / (6 * lc),
        (lc + 2) / (6 * lc),
    )
    psi_s = min(np.roots([a4, 0.0, a2 - a3 * mu, -a1]).real)
    omega = np.sqrt((b1 - b2 * mu + b3 * psi_s**2) / 0.5)
    period = 2 * np.pi / omega
    for phase in (0.0, 1.0, np.pi / 2):
        r = simulate(
            1e-4, psi_a0=1e-3, phase=phase, window=(0.0, period / 9.477), rtol=1e-12, atol=1e-15
        )
        t = np.linspace(0.0, period, 401)
        psi_a = r.trajectory.reduced(t)[1]
        np.testing.assert_allclose(psi_a, 1e-3 * np.cos(omega * t + phase), rtol=0, atol=2e-6)


def test_max_is_located_on_the_dense_output():
    r = simulate(0.08, dalpha=1e-3, psi_a0=1e-3, phase=1.3)
    traj = r.trajectory
    w0, w1 = (x * 9.477 for x in r.window)
    t = np.linspace(w0, w1, 200001)
    sampled = np.max(np.abs(traj.reduced(t)[1]))
    # the located maximum is at least the finely sampled one and exceeds it by at most
    # the sampling error (½ ψ_A'' Δt² ≲ 1e-9 relative here)
    assert r.max_abs_psi_a >= sampled * (1 - 1e-13)
    assert r.max_abs_psi_a <= sampled * (1 + 1e-7)
    steps = np.max(np.abs(r.psi[1]))
    assert r.max_abs_psi_a >= steps


def test_phase_envelope_against_superposition():
    # Linear model: ψ_S sees neither ψ_A nor δα̂, and ψ_A solves a linear ODE, so
    # ψ_A(t; φ) = a(t) + b(t) cos φ + c(t) sin φ with a the run with δα̂ alone and b, c the runs
    # with the precursor alone at φ = 0, π/2 (all with the same snap and window). Hence every
    # grid value is max_t |a + b cos φ + c sin φ| and the envelope over all phases is
    # max_t (|a| + √(b² + c²)), which the refined maximum must reach.
    kw = dict(rtol=1e-10, atol=1e-13)
    runs = [
        simulate(0.08, dalpha=1e-3, **kw),
        simulate(0.08, psi_a0=1e-3, phase=0.0, **kw),
        simulate(0.08, psi_a0=1e-3, phase=np.pi / 2, **kw),
    ]
    for r in runs[1:]:
        assert r.t_snap == pytest.approx(runs[0].t_snap, rel=1e-9)
    t_end = min(r.trajectory.t_end for r in runs)
    t = np.linspace(0.0, t_end, 200001)
    a, b, c = (r.trajectory.reduced(t)[1] for r in runs)
    env = phase_envelope(0.08, nphase=6, dalpha=1e-3, psi_a0=1e-3, **kw)
    for phase, value in zip(env.phases, env.max_abs_psi_a, strict=True):
        want = np.max(np.abs(a + b * np.cos(phase) + c * np.sin(phase)))
        assert value == pytest.approx(want, rel=1e-8)
    exact = np.max(np.abs(a) + np.hypot(b, c))
    assert env.envelope == pytest.approx(exact, rel=1e-8)
    best = np.max(np.abs(a + b * np.cos(env.best_phase) + c * np.sin(env.best_phase)))
    assert best == pytest.approx(exact, rel=1e-8)
    assert env.amplification * 1e-3 == pytest.approx(exact, rel=1e-8)
    assert env.growth * 1e-3 == pytest.approx(exact, rel=1e-8)


def test_reduced_converges_to_exact_truss():
    # t_snap and max|ψ_A| of the exact truss at finite α vs the quartic reduced model: the
    # expansion neglects O(α²) relative terms, so the differences scale like α².
    kw = dict(
        mu0=0.3,
        dalpha=0.02,
        psi_a0=0.0,
        protocol="slow-manifold",
        rtol=1e-10,
        atol=1e-13,
        window="to-snap",
    )
    ref = simulate(0.3, model="quartic", **kw)
    alphas = np.array([0.08, 0.04, 0.02])
    dt, dm = [], []
    for a in alphas:
        ex = simulate(0.3, model="exact", alpha=a, **kw)
        dt.append(abs(ex.t_snap - ref.t_snap))
        dm.append(abs(ex.max_abs_psi_a - ref.max_abs_psi_a))
    for err in (dt, dm):
        order = np.polyfit(np.log(alphas), np.log(err), 1)[0]
        assert order == pytest.approx(2.0, abs=0.3)


def test_fast_and_reference_agree():
    assert "linear" in available_models()
    for rate, da, g in ((0.02, 1e-3, 0.0), (0.3, 1e-6, 10.0), (2.0, 0.1, 1.0)):
        kw = dict(dalpha=da, psi_a0=g * da, phase=0.4, rtol=1e-11, atol=1e-14)
        ref = simulate(rate, **kw)
        fast = simulate(rate, method="fast", **kw)
        # both at rtol 1e-11 (same DOP853 scheme): agreement well inside 1e-8
        assert fast.max_abs_psi_a == pytest.approx(ref.max_abs_psi_a, rel=1e-8)
        assert fast.t_snap == pytest.approx(ref.t_snap, rel=1e-9)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(rate=0.0), "rate"),
        (dict(rate=-0.1), "rate"),
        (dict(rate=float("nan")), "rate"),
        (dict(rate=0.1, mu0=0.24), "mu0"),
        (dict(rate=0.1, mu0=0.2493), "mu0"),
        (dict(rate=0.1, dalpha=float("inf")), "dalpha"),
        (dict(rate=0.1, psi_a0=-1e-3), "psi_a0"),
        (dict(rate=0.1, window=(2.0, 1.0)), "window"),
        (dict(rate=0.1, window=(1.0, 1.0)), "window"),
        (dict(rate=0.1, window="later"), "window"),
        (dict(rate=0.1, protocol="jump"), "protocol"),
        (dict(rate=0.1, model="exact"), "alpha"),
        (dict(rate=0.1, alpha=0.1), "alpha"),
        (dict(rate=0.1, time_unit="s"), "time_unit"),
    ],
)
def test_bad_input(kwargs, match):
    rate = kwargs.pop("rate")
    with pytest.raises(ParameterError, match=match):
        simulate(rate, **kwargs)


def test_imperfect_start_beyond_its_fold_is_refused():
    mu_f = float(statics.imperfect_fold(0.05))
    assert mu_f > statics.critical_points().mu_c + 1e-3
    with pytest.raises(ParameterError, match="mu0|equilibrium"):
        simulate(0.1, mu0=0.5 * (mu_f + 0.2494), dalpha=0.05, model="quartic")


def test_trajectory_refuses_times_outside_the_integration():
    r = simulate(0.5, dalpha=1e-3)
    t_end = r.window[1] * 9.477  # natural time
    assert r.trajectory(t_end).shape == (4,)
    with pytest.raises(ValueError, match="integrated interval"):
        r.trajectory(1.01 * t_end)
    with pytest.raises(ValueError, match="integrated interval"):
        r.trajectory([-1.0, 0.0])
