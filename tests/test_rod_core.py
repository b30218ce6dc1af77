"""Discrete rod core: clamped-beam closed forms, derivative consistency, bad input.

Closed forms: (βL)² = 22.3733, 61.6728, 120.9034 from cos β cosh β = 1; buckling loads 4π² and
τ² with tan(τ/2) = τ/2 (80.763) — computed independently with mpmath in truss.rod._shallow.
"""

import math
import subprocess
import sys
import threading

import numpy as np
import pytest
from scipy.linalg import eig_banded
from scipy.optimize import brentq

from truss import ParameterError
from truss import _rodcore as rc
from truss.rod import (
    ArchSpec,
    Protocol,
    RodSolverError,
    clamped_beam_frequencies,
    clamped_buckling_loads,
    run,
)
from truss.rod._core import make_config

EXT = 1e-7  # extensibility B/(EA L²): axial modes far above the three bending modes checked


def _straight(n, strain=0.0):
    rod = rc.Rod(n, EXT, 0.0, 0.0)
    rod.set_ends(0.0, 0.0, 1.0 - strain, 0.0)
    q = np.zeros(2 * (n - 2))
    q[0::2] = (1.0 - strain) * np.arange(1, n - 1) / (n - 1)
    return rod, q


def _mirror(v, n):
    d = v.reshape(n - 2, 2)
    m = d[::-1].copy()
    m[:, 0] *= -1
    return float(np.sum(d * m) / np.sum(d * d))


def _beam_frequencies(n):
    rod, q = _straight(n)
    w = eig_banded(
        rod.hessian_band(q) / rod.node_mass, eigvals_only=True, select="i", select_range=(0, 2)
    )
    return np.sqrt(w)


def test_clamped_beam_frequencies_converge_at_second_order():
    ref = np.array(clamped_beam_frequencies(3))
    # the closed form itself against the textbook values (4 decimals printed in the issue)
    assert np.allclose(ref, [22.3733, 61.6728, 120.9034], atol=6e-5)
    e1 = _beam_frequencies(41) / ref - 1
    e2 = _beam_frequencies(81) / ref - 1
    e3 = _beam_frequencies(161) / ref - 1
    order = np.log2(e2 / e3)
    # central-difference scheme with the half-Voronoi clamp weight: O(h²); 1.9..2.1 leaves room
    # for the O(h⁴) remainder at these meshes
    assert np.all((order > 1.9) & (order < 2.1)), order
    assert np.all(np.abs(e3) < 1e-3)  # 161 nodes: below 0.1 %
    assert np.all(np.abs(e1) > np.abs(e2))


def _buckling_strain(n, sym_sign):
    """Uniform compressive strain at which the lowest mode of the given symmetry goes soft."""

    def lam(strain):
        rod, q = _straight(n, strain)
        w, v = eig_banded(rod.hessian_band(q), select="i", select_range=(0, 3))
        for j in range(4):
            if _mirror(v[:, j], n) * sym_sign > 0.5:
                return w[j]
        raise AssertionError("no mode of that symmetry among the lowest four")

    return brentq(lam, 1e-7, 1.5e-5, xtol=1e-14)


@pytest.mark.parametrize("which", [0, 1])
def test_buckling_loads_of_the_clamped_column(which):
    ref = clamped_buckling_loads()[which]
    assert ref == pytest.approx([4 * math.pi**2, 80.76][which], abs=5e-3)
    sign = +1 if which == 0 else -1
    # P = EA * strain (the column shortens by the strain; the O(strain) change of the length
    # between the clamps shifts P by ~ 1e-5 relative, far below the mesh error)
    p41 = _buckling_strain(41, sign) / EXT
    p81 = _buckling_strain(81, sign) / EXT
    order = math.log2((p41 - ref) / (p81 - ref))
    assert 1.85 < order < 2.15, order  # second-order scheme
    assert p81 == pytest.approx(ref, rel=2e-3)


def test_gradient_and_hessian_match_finite_differences(rng):
    n = 9
    rod = rc.Rod(n, 1e-3, 0.3, -0.2)
    rod.set_ends(0.01, 0.0, 0.97, 0.02)
    q = np.zeros(2 * (n - 2))
    s = np.arange(1, n - 1) / (n - 1)
    q[0::2] = 0.01 + 0.96 * s + 0.003 * rng.standard_normal(n - 2)
    q[1::2] = 0.1 * np.sin(np.pi * s) + 0.003 * rng.standard_normal(n - 2)
    g = rod.gradient(q)
    ab = rod.hessian_band(q)
    kd = rc.KD
    H = np.zeros((q.size, q.size))
    for d in range(kd + 1):
        for j in range(d, q.size):
            H[j - d, j] = H[j, j - d] = ab[kd - d, j]
    eps = 1e-6
    gfd = np.zeros_like(q)
    hfd = np.zeros_like(H)
    for i in range(q.size):
        e = np.zeros_like(q)
        e[i] = eps
        gfd[i] = (sum(rod.energy(q + e)) - sum(rod.energy(q - e))) / (2 * eps)
        hfd[:, i] = (rod.gradient(q + e) - rod.gradient(q - e)) / (2 * eps)
    # central differences: truncation O(eps²·|E'''|) and round-off O(1e-16 |E| / eps); both are
    # < 1e-6 relative to the largest entry here
    assert np.max(np.abs(g - gfd)) < 1e-6 * np.max(np.abs(g))
    assert np.max(np.abs(H - hfd)) < 1e-6 * np.max(np.abs(H))
    assert np.allclose(H, H.T)
    # the band holds every nonzero: entries beyond KD are identically zero in the FD Hessian
    far = np.abs(np.subtract.outer(np.arange(q.size), np.arange(q.size))) > kd
    assert np.max(np.abs(hfd[far])) < 1e-8 * np.max(np.abs(H))


@pytest.mark.parametrize(
    "kwargs",
    [
        {"length": -1.0},
        {"bending_stiffness": 0.0},
        {"mass_per_length": -2.0},
        {"n_nodes": 0},
        {"n_nodes": 100},
        {"alpha": 0.0},
        {"alpha": 1.6},
        {"alpha": 1.5, "dalpha": 0.2},
        {"extensibility": 0.0},
    ],
)
def test_bad_arch_input_is_rejected(kwargs):
    with pytest.raises(ParameterError) as exc:
        ArchSpec(**kwargs)
    name = next(iter(kwargs)) if "dalpha" not in kwargs else "clamp angle"
    assert name.split("_")[0] in str(exc.value)


@pytest.mark.parametrize(
    "kwargs", [{"dt": 0.0}, {"dt": -1e-3}, {"rate": 0.0}, {"rate": -0.1}, {"mu0": 0.2}]
)
def test_bad_protocol_input_is_rejected(kwargs):
    with pytest.raises(ParameterError, match=next(iter(kwargs))):
        Protocol(**kwargs)


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [
        ("n_nodes", 0, "n_nodes"),
        ("alpha", 0.0, "alpha"),
        ("alpha", 2.0, "alpha"),
        ("dt", 0.0, "dt"),
        ("rate", 0.0, "rate"),
        ("mu0", 0.2, "fold"),
        ("extensibility", -1.0, "extensibility"),
    ],
)
def test_cpp_validates_independently(field, value, needle):
    cfg = make_config(ArchSpec(n_nodes=21), Protocol())
    setattr(cfg, field, value)
    with pytest.raises(ValueError, match=needle):
        rc.run_arch(cfg)


def test_unstable_start_between_fold_and_bifurcation_is_an_error():
    # μ0 = 0.2495 lies between the fold (0.2479 at 81 nodes, α = 0.03) and the bifurcation
    # (0.2509): the symmetric inverted state exists but is a saddle
    with pytest.raises(ParameterError, match="not stable"):
        run(ArchSpec(n_nodes=81, alpha=0.03, extensibility=1e-9), Protocol(mu0=0.2495))
    # μ0 = 0.248 is below the 41-node fold (0.2504): no inverted state at all
    with pytest.raises(ParameterError, match="fold"):
        run(ArchSpec(n_nodes=41, alpha=0.03, extensibility=1e-9), Protocol(mu0=0.248))


def test_solver_failure_is_an_exception_not_nan():
    # one Newton iteration and no halving cannot meet the tolerance: an error with a message
    cfg = make_config(ArchSpec(n_nodes=21), Protocol())
    cfg.max_newton = 1
    cfg.max_halvings = 0
    with pytest.raises(RuntimeError, match="Newton did not converge") as exc:
        rc.run_arch(cfg)
    # the reason of the last rejected attempt is part of the message
    assert "last attempt: max_newton iterations reached" in str(exc.value)
    from truss.rod._core import translate_errors

    with pytest.raises(RodSolverError), translate_errors():
        rc.run_arch(cfg)


def test_runs_release_the_gil_and_are_reentrant():
    arch, proto = ArchSpec(n_nodes=31, dalpha=0.1), Protocol(rate=0.5, dt=0.01)
    serial = run(arch, proto).theta_max
    out = []
    threads = [
        threading.Thread(target=lambda: out.append(run(arch, proto).theta_max)) for _ in range(2)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == [serial, serial]  # deterministic, no shared state between runs


def test_cli_reports_bad_input_in_one_line():
    code = "import sys; from truss.cli import main; sys.exit(main())"
    for args in (["rod", "--mu0", "0.2"], ["rod", "--alpha", "0"], ["rod", "--dt", "0"]):
        p = subprocess.run(
            [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=600
        )
        assert p.returncode == 2, p.stderr
        assert len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_banded_lu_reports_a_singular_matrix(run_cpp):
    # The Newton matrices of the arch are far from singular, so a failed factorisation cannot
    # be provoked through the module; the header is checked directly: a zero pivot is reported
    # with its column, and solving with a failed factorisation is an error, not a silent NaN.
    code = r"""
#include <cstdio>
#include <stdexcept>
#include "rod/banded.h"
using vmt::rod::BandMatrix;
using vmt::rod::LuStatus;
// tridiagonal (-1, d_i, -1); d = (1, 2, 2, 2, 1) is the singular path Laplacian
static BandMatrix tridiag(double d0) {
  BandMatrix a(5, 1, 1);
  for (int i = 0; i < 5; ++i) {
    a.add(i, i, (i == 0 || i == 4) ? d0 : 2.0);
    if (i > 0) a.add(i, i - 1, -1.0);
    if (i < 4) a.add(i, i + 1, -1.0);
  }
  return a;
}
int main() {
  BandMatrix a = tridiag(2.0);
  const LuStatus ok = a.factor();
  double b[5] = {1.0, 0.0, 0.0, 0.0, 1.0};  // A (1, 1, 1, 1, 1)
  a.solve(b);
  std::printf("%d %d %.17g %.17g %.17g %.17g %.17g\n", ok.ok, ok.column, b[0], b[1], b[2], b[3],
              b[4]);
  BandMatrix s = tridiag(1.0);
  const LuStatus bad = s.factor();
  std::printf("%d %d %.17g\n", bad.ok, bad.column, bad.pivot);
  try {
    s.solve(b);
    std::printf("no error\n");
  } catch (const std::logic_error& e) {
    std::printf("%s\n", e.what());
  }
  return 0;
}
"""
    lines = run_cpp(code).splitlines()
    first = lines[0].split()
    assert first[:2] == ["1", "-1"]
    np.testing.assert_allclose([float(v) for v in first[2:]], 1.0, rtol=1e-14)
    assert lines[1] == "0 4 0"  # the last pivot of the path Laplacian is exactly zero
    assert "without a successful factor()" in lines[2]


def test_inverted_state_is_found_on_every_mesh_from_11_nodes():
    # the static solve must not depend on luck: from 11 nodes up the stable inverted state is
    # found at every μ0 (once failed at 21 nodes and μ0 = 0.6, and at 15 nodes and μ0 = 0.35,
    # with 11 and 41 nodes working), and its height converges in the mesh (O(ℓ²))
    from truss.rod import arch_equilibrium

    for mu0 in (0.35, 0.45, 0.6, 0.8, 1.0):
        fine = arch_equilibrium(ArchSpec(n_nodes=61), mu0)["h"]
        for n in (11, 13, 15, 21, 25, 31, 41):
            eq = arch_equilibrium(ArchSpec(n_nodes=n), mu0)
            assert eq["negative_eigenvalues"] == 0 and eq["h"] < 0
            assert abs(eq["h"] / fine - 1) <= 10.0 / (n - 1) ** 2, (n, mu0)
    r = run(ArchSpec(n_nodes=21), Protocol(mu0=0.6, window="snap"))
    assert r.h0 < 0 < r.h.max()
