"""The lowest antisymmetric mode of the inverted state, against the closed form of the
linearised shallow clamped arch; the θ_osc window uses it; rod quantities converge smoothly in
the nodes.

Closed form (derived here, independently of the code). Shallow inextensible arch, ξ = x/L − 1/2,
clamps w'(∓1/2) = ±α, compression P = τ² B/L²: the symmetric equilibria of w'''' + τ² w'' = 0
are w = α (cos τξ − cos(τ/2)) / (τ sin(τ/2)), whose end-shortening ΔL = ½∫w'² gives
μ(τ) = ΔL/(α² L) = (1 − sin τ / τ) / (4 sin²(τ/2)); the stable inverted state at μ0 > 1/4 has
τ ∈ (2π, τ_c), tan(τ_c/2) = τ_c/2. A small antisymmetric (odd) perturbation v leaves the length
constraint unchanged at first order (∫ w0' v' dξ = 0: w0' is odd, v' even), so the tension stays
at τ² and v obeys the compressed clamped beam v'''' + τ² v'' = ω² v (time in L²√(ρA/B)),
v(±1/2) = v'(±1/2) = 0. The odd solutions are v = A sin(k1 ξ) + C sinh(k2 ξ) with
k1² = (τ² + s)/2, k2² = (s − τ²)/2, s = √(τ⁴ + 4ω²), and the clamps give
k2 sin(k1/2) cosh(k2/2) − k1 cos(k1/2) sinh(k2/2) = 0. Its lowest root ω_A gives the period
T_A = 2π/ω_A. Corrections: −O(α²) from the shallow-arch approximation and +O(ε/α⁴) from the
extensibility ε (both checked below by their order).
"""

from __future__ import annotations

import dataclasses
import itertools

import mpmath as mp
import numpy as np
import pytest

from truss.rod import (
    T_STAR,
    ArchSpec,
    Protocol,
    antisymmetric_mode,
    antisymmetric_period,
    arch_equilibrium,
    modes,
    run,
)

MU0 = 0.35


def _closed_form_period(mu0: float) -> float:
    """T_A (t* units) of the shallow inextensible arch at μ0 (module docstring)."""
    with mp.workdps(30):

        def mu(t):
            return (1 - mp.sin(t) / t) / (4 * mp.sin(t / 2) ** 2)

        tau_c = 2 * mp.findroot(lambda u: mp.tan(u) - u, 4.49)
        tau = mp.findroot(lambda t: mu(t) - mu0, (2 * mp.pi + mp.mpf("1e-3"), tau_c), "anderson")

        def det(om):
            s = mp.sqrt(tau**4 + 4 * om**2)
            k1, k2 = mp.sqrt((tau**2 + s) / 2), mp.sqrt((s - tau**2) / 2)
            return k2 * mp.sin(k1 / 2) * mp.cosh(k2 / 2) - k1 * mp.cos(k1 / 2) * mp.sinh(k2 / 2)

        # the lowest root: scan upwards from ω = 0.5 (det changes sign once per mode)
        grid = [mp.mpf("0.5") * 1.02**i for i in range(300)]
        om = next(
            mp.findroot(det, (a, b), solver="illinois")
            for a, b in itertools.pairwise(grid)
            if det(a) * det(b) < 0
        )
        return float(2 * mp.pi / om / T_STAR)


T_A = _closed_form_period(MU0)


def test_closed_form_is_the_antisymmetric_root_between_known_limits():
    # the mode softens to zero frequency at μ_c = 1/4 and stiffens with μ0
    assert _closed_form_period(0.26) > _closed_form_period(0.3) > T_A > _closed_form_period(0.6)


NODES = (11, 21, 31, 41, 61, 71, 81, 101, 121, 151, 201, 301)


@pytest.mark.parametrize("alpha", [0.1, 0.3])
@pytest.mark.parametrize("n", NODES)
def test_antisymmetric_period_is_the_lowest_antisymmetric_mode(n, alpha):
    arch = ArchSpec(n_nodes=n, alpha=alpha)
    got = antisymmetric_period(arch, MU0)
    # mesh error O(ℓ²) (about 25 ℓ² relative, 42 ℓ² at 11 nodes), shallow-arch O(α²) (0.17 α²)
    # and extensibility O(ε/α⁴) (1.4 ε/α⁴) corrections, each bounded with a margin
    ell = 1.0 / (n - 1)
    tol = 50 * ell**2 + 0.25 * alpha**2 + 2 * arch.extensibility / alpha**4
    assert abs(got / T_A - 1) <= tol, (got, T_A)
    # it is the lowest of the antisymmetric modes among the lowest six, and purely antisymmetric
    md = modes(arch, arch_equilibrium(arch, MU0)["hessian_band"], k=6)
    anti = np.nonzero(md["antisymmetric_fraction"] > 1 - 1e-9)[0]
    assert anti.size >= 2
    assert got == pytest.approx(md["period"][anti].max(), rel=1e-12)
    # the second antisymmetric mode (the one an argmin over the mirror scores could return) is
    # at least five times faster, far outside the tolerance above
    second = np.sort(md["period"][anti])[-2]
    assert second < got / 5


def test_antisymmetric_period_converges_to_the_closed_form_at_second_order():
    # nearly inextensible (ε/α⁴ = 1e-5): in ℓ at second order (mesh ratio ≈ 4), in α at second
    # order (deviation ratio ≈ 4 when α halves) towards the closed form
    devs = []
    for alpha in (0.1, 0.05):
        eps = 1e-5 * alpha**4
        p = [
            antisymmetric_period(ArchSpec(n_nodes=n, alpha=alpha, extensibility=eps), MU0)
            for n in (61, 121, 241)
        ]
        ratio = (p[0] - p[1]) / (p[1] - p[2])
        assert 3.6 < ratio < 4.4, ratio
        extrapolated = p[2] + (p[2] - p[1]) / 3
        devs.append(extrapolated / T_A - 1)
    assert devs[0] < 0 and devs[1] < 0  # the finite-angle correction lowers the period
    assert 3.3 < devs[0] / devs[1] < 4.7, devs
    assert abs(devs[1]) < 1e-3


def test_imperfect_arch_takes_the_mostly_antisymmetric_member_of_the_mixed_pair():
    # δα̂ = 0.1 at μ0 = 0.35: the lowest symmetric and antisymmetric modes mix (no score is ±1),
    # the θ_osc window is the period of the mostly antisymmetric one, continuous in δα̂
    perfect = antisymmetric_period(ArchSpec(n_nodes=41), MU0)
    previous = perfect
    for d in (1e-3, 0.01, 0.03, 0.1):
        m = antisymmetric_mode(ArchSpec(n_nodes=41, dalpha=d), MU0)
        assert 0.5 <= m["antisymmetric_fraction"] < 1 and m["index"] <= 1
        assert previous <= m["period"] < 1.25 * perfect  # softened by the imperfection
        previous = m["period"]


def test_theta_osc_window_is_the_reported_antisymmetric_period():
    # the default `vmtruss rod` mesh (101 nodes), a pulse: the window is one antisymmetric period
    r = run(ArchSpec(n_nodes=101), Protocol(force=2.0, window="snap"))
    assert r.antisymmetric_period == pytest.approx(antisymmetric_period(r.arch, MU0), rel=1e-12)
    assert abs(r.antisymmetric_period / T_A - 1) < 0.01
    t_p = r.protocol.pulse_end
    assert r.osc_window == pytest.approx((t_p, min(t_p + r.antisymmetric_period, r.t_snap)))
    s = r.summary()
    assert s["antisymmetric_period"] == r.antisymmetric_period and s["time_unit"] == "t_star"
    given = run(r.arch, dataclasses.replace(r.protocol, theta_osc_window=0.5))
    assert given.osc_window == pytest.approx((t_p, t_p + 0.5))
    assert given.antisymmetric_period == r.antisymmetric_period  # reported all the same
