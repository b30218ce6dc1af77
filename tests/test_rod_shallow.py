"""Shallow clamped arch (α → 0, inextensible) against its closed forms.

The closed forms (truss.rod._shallow, mpmath) are independent of the rod solver: the symmetric
equilibria w'''' + τ²w'' = 0 give μ(τ) = (1 − sin τ/τ)/(4 sin²(τ/2)); the antisymmetric mode
bifurcates at tan(τ/2) = τ/2 (μ_c = 1/4), the inverted branch folds at min μ = 0.24705, and the
natural state at μ = 1/4 is τ = π with h/(αL) = 1/π and lowest period 0.10859 L²√(ρA/B).

The rod differs from the shallow limit by O(h²) (mesh), O(α²) (finite angle) and O(ε/α²)
(extensibility ε = B/(EA L²)); the mesh error is removed by Richardson extrapolation of two
meshes (the order 2 is itself checked), and α = 0.03, ε = 1e-9 make the other two < 1e-4.
"""

import math

import pytest

from truss.rod import (
    ArchSpec,
    arch_equilibrium,
    critical_mu,
    fold_mu,
    modes,
    shallow_bifurcation,
    shallow_fold,
    shallow_natural_height,
    shallow_natural_period,
)

ALPHA, EXT = 0.03, 1e-9


def _richardson(f_coarse, f_fine):
    return f_fine + (f_fine - f_coarse) / 3.0  # h² error, mesh ratio 2


def test_closed_forms_match_the_paper():
    assert shallow_bifurcation()[1] == pytest.approx(0.25, abs=1e-14)
    assert shallow_fold()[1] == pytest.approx(0.24705, abs=5e-6)  # the μ* ≈ 0.24705
    assert shallow_natural_height(0.25) == pytest.approx(1 / math.pi, rel=1e-12)


@pytest.fixture(scope="module")
def thresholds():
    out = {}
    for n in (41, 81, 161):
        a = ArchSpec(alpha=ALPHA, extensibility=EXT, n_nodes=n)
        out[n] = (critical_mu(a), fold_mu(a))
    return out


def test_stability_loss_at_quarter_and_fold(thresholds):
    (c41, f41), (c81, f81), (c161, f161) = thresholds[41], thresholds[81], thresholds[161]
    # measured mesh order of both thresholds: 2 (ratios of successive differences ≈ 4)
    for a, b, c in ((c41, c81, c161), (f41, f81, f161)):
        order = math.log2((a - b) / (b - c))
        assert 1.8 < order < 2.2, order
    mu_c = _richardson(c81, c161)
    mu_star = _richardson(f81, f161)
    # residual errors O(α²) ~ 1e-4 and O(ε/α²) ~ 1e-6 after removing the h² term
    assert mu_c == pytest.approx(0.25, abs=1.5e-4)
    assert mu_star == pytest.approx(shallow_fold()[1], abs=1.5e-4)
    assert mu_star < mu_c


def test_inextensible_limit_converges_linearly_in_extensibility():
    # μ_c(ε) − μ_c(0) = O(ε/α²): differences shrink tenfold per decade of ε
    vals = [
        critical_mu(ArchSpec(alpha=0.1, extensibility=e, n_nodes=41)) for e in (1e-6, 1e-7, 1e-8)
    ]
    ratio = (vals[0] - vals[1]) / (vals[1] - vals[2])
    assert 8.0 < ratio < 12.0, ratio


def _natural(n):
    a = ArchSpec(alpha=ALPHA, extensibility=EXT, n_nodes=n)
    eq = arch_equilibrium(a, 0.25, branch="natural")
    md = modes(a, eq["hessian_band"], k=3, t_star=1.0)  # period in units of L²√(ρA/B)
    return eq["h"] / ALPHA, md["period"][0], md["symmetry"][0]


def test_natural_state_at_quarter_height_and_period():
    ref = shallow_natural_period(0.25)
    assert ref["period"] == pytest.approx(0.1086, abs=5e-5)  # the 0.1086
    h1, p1, s1 = _natural(41)
    h2, p2, s2 = _natural(81)
    assert s1 < -0.99 and s2 < -0.99  # the lowest mode is antisymmetric
    # mesh error O(h²) removed by Richardson; α² and ε/α² corrections < 1e-3 relative
    assert _richardson(h1, h2) == pytest.approx(1 / math.pi, rel=1e-3)
    assert _richardson(p1, p2) == pytest.approx(ref["period"], rel=1e-3)
    assert abs(p2 - ref["period"]) < abs(p1 - ref["period"])
