"""The worked examples of the documentation, run as shipped, and what they compute.

Each example is executed (as sphinx-gallery does when the docs are built) and the numbers it
prints or plots are checked against values obtained independently of the code path the example
uses: the paper's printed coefficient formulas, closed forms in β and L0C, the equilibrium
equations of the printed energy, an independent ODE integration, the superposition of basis runs
of the linear model and the static solution of the rod. The session set-up (``conftest.py``)
is checked here too: without the compiled extensions the session fails, naming them.
"""

import importlib
import math
import os
import pathlib
import re
import runpy
import shutil
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import truss
from truss import rod

BETA, L0C, T_OSC = 0.110, 0.655, 9.477
EXTENSIONS = ("truss._odecore", "truss._rodcore")
EXAMPLES = {
    "plot_01_coefficients",
    "plot_02_bifurcations",
    "plot_03_amplification",
    "plot_04_critical_equation",
    "plot_05_rod",
}


def paper_coefficients(b, lc):
    """The coefficients as printed in the paper (Section "Simple model"; b1's L_{0c} read as
    L_{0C})."""
    return {
        "a0": b / 3,
        "a1": 2 * b / 3,
        "a2": 4 * b / 3,
        "a3": 2 * (lc + 2) / 3,
        "a4": 2 / 3,
        "b1": b * (lc**2 + 2 * lc + 2) / (3 * lc**2),
        "b2": (lc + 2) ** 2 / (6 * lc),
        "b3": (lc + 2) / (6 * lc),
        "b4": (lc + 2) ** 2 / (24 * lc**2),
    }


def mu_c_closed_form(b, lc):
    """μ_c by hand from the coefficients (the elimination cubic degenerates, see test_statics)."""
    return lc**2 * (lc + 2) / 16 + 2 * b * (lc**2 + 2 * lc + 2) / (lc * (lc + 2) ** 2)


def mu_star_closed_form(b, lc):
    return (4 * b + 3 * 2 ** (1 / 3) * b ** (2 / 3)) / (2 * (lc + 2))


@pytest.fixture
def run_example(source_root, monkeypatch, capsys):
    """Run ``examples/<name>.py`` headless; returns (its globals, its stdout)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    monkeypatch.setattr(plt, "show", lambda *a, **k: None)

    def run(name):
        path = source_root / "examples" / f"{name}.py"
        try:
            namespace = runpy.run_path(str(path), run_name="__main__")
        finally:
            plt.close("all")
        return namespace, capsys.readouterr().out

    return run


def test_every_example_is_checked(source_root):
    shipped = {p.stem for p in (source_root / "examples").glob("plot_*.py")}
    assert shipped == EXAMPLES


def test_example_coefficients(run_example):
    ns, out = run_example("plot_01_coefficients")
    want = paper_coefficients(BETA, L0C)
    # generated numerical code (the example's "numeric") against the printed formulas
    for name, value in want.items():
        assert ns["numeric"][name] == pytest.approx(value, rel=1e-14), name
    # what is printed: every coefficient line ends with its value to 6 decimals
    printed = dict(re.findall(r"^\s*(\w\d) = .*= (-?\d+\.\d{6})$", out, re.M))
    assert set(printed) == set(want)
    for name, text in printed.items():
        assert float(text) == pytest.approx(want[name], abs=5e-7), name
    # the printed reduced energy is the paper's, assembled from the printed coefficients (in
    # the code's sign convention of ψ_A: the imperfection term is −½ a0 δα̂ ψ_A)
    names = ("psi_S", "psi_A", "mu", "dalpha", "beta", "L0C")
    symbols = {n: sp.Symbol(n) for n in names}
    energy = sp.sympify(out.strip().splitlines()[-1], locals=symbols)
    assert energy.free_symbols == set(symbols.values())
    f = sp.lambdify([symbols[n] for n in names], energy)
    rng = np.random.default_rng(1)
    for _ in range(5):
        ps, pa, mu, da = rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 1), rng.uniform()
        b, lc = rng.uniform(0.05, 0.3), rng.uniform(0.3, 1.5)
        c = paper_coefficients(b, lc)
        fa = c["b1"] - c["b2"] * mu + c["b3"] * ps**2
        u = (
            -0.5 * c["a0"] * da * pa
            - c["a1"] * ps
            + 0.5 * (c["a2"] - c["a3"] * mu) * ps**2
            + 0.25 * c["a4"] * ps**4
            + 0.5 * fa * pa**2
            + 0.25 * c["b4"] * pa**4
            + b / 3
            + b * da**2 / 12
            + (lc + 2) ** 2 * mu**2 / 6
        )
        assert f(ps, pa, mu, da, b, lc) == pytest.approx(u, rel=1e-12)


def _gradient_and_hessian():
    """∇U and det Hess U of the reduced quartic energy from the paper's coefficients."""
    ps, pa, mu, da = sp.symbols("psi_S psi_A mu dalpha")
    c = paper_coefficients(sp.Rational(110, 1000), sp.Rational(655, 1000))
    f = c["b1"] - c["b2"] * mu + c["b3"] * ps**2
    u = (
        -c["a0"] * da * pa / 2
        - c["a1"] * ps
        + (c["a2"] - c["a3"] * mu) * ps**2 / 2
        + c["a4"] * ps**4 / 4
        + f * pa**2 / 2
        + c["b4"] * pa**4 / 4
    )
    grad = [sp.diff(u, v) for v in (ps, pa)]
    det = sp.hessian(u, (ps, pa)).det()
    return sp.lambdify((ps, pa, mu, da), grad), sp.lambdify((ps, pa, mu, da), det)


def test_example_bifurcations(run_example):
    ns, out = run_example("plot_02_bifurcations")
    cp = ns["cp"]
    assert cp.mu_c == pytest.approx(mu_c_closed_form(BETA, L0C), rel=1e-12)
    assert cp.mu_star == pytest.approx(mu_star_closed_form(BETA, L0C), rel=1e-12)
    # t_osc: symmetric period of the natural state at μ = 1/4 from the printed coefficients
    # (largest root of the equilibrium cubic, mass m_S = 2 of T = ψ̇_S² + ψ̇_A²/4)
    c = paper_coefficients(BETA, L0C)
    psi = max(np.roots([c["a4"], 0.0, c["a2"] - c["a3"] / 4, -c["a1"]]).real)
    k = c["a2"] - c["a3"] / 4 + 3 * c["a4"] * psi**2
    assert cp.t_osc == pytest.approx(2 * math.pi / math.sqrt(k / 2), rel=1e-12)
    assert cp.t_osc == pytest.approx(T_OSC, rel=3e-4)  # the paper's four digits
    assert f"mu_c = {cp.mu_c:.10f}" in out
    # the plotted branches are equilibria of the quartic energy (independent of the generated
    # code and of the continuation), and each imperfect one turns at its fold
    grad, det = _gradient_and_hessian()
    ax_s, ax_a = ns["fig"].axes[:2]
    dalphas = (0.0, 0.01, 0.05)
    branches = [ln for ln in ax_s.lines if ln.get_label().startswith("δα̂")]
    assert [ln.get_label() for ln in branches] == [f"δα̂ = {d:g}" for d in dalphas]
    assert len(ax_a.lines) == len(dalphas)
    for da, line_s, line_a in zip(dalphas, branches, ax_a.lines, strict=True):
        mu, psi_s = line_s.get_data()
        mu_a, psi_a = line_a.get_data()
        np.testing.assert_array_equal(mu, mu_a)
        res = np.abs(np.array(grad(psi_s, psi_a, mu, da)))
        assert res.max() < 1e-10, (da, res.max())
        if da == 0.0:
            # the perfect branch stays symmetric (ψ_A = 0) and reaches the symmetric fold μ*
            # (it turns there onto the saddle): ψ_S is a negative root of the cubic g(ψ) = 0
            assert np.max(np.abs(psi_a)) < 1e-15
            for m, p in zip(mu, psi_s, strict=True):
                roots = np.roots([c["a4"], 0.0, c["a2"] - c["a3"] * m, -c["a1"]])
                assert p < 0 and np.min(np.abs(roots - p)) < 1e-9
            assert 0 < mu.min() - cp.mu_star < 1e-3
            continue
        # the fold: ∇U = 0 and det Hess U = 0, solved by Newton from the turning point
        i = int(np.argmin(mu))

        def fold(x, da=da):
            return [*grad(x[0], x[1], x[2], da), det(x[0], x[1], x[2], da)]

        x, info, ier, msg = fsolve(fold, [psi_s[i], psi_a[i], mu[i]], full_output=True, xtol=1e-13)
        assert ier == 1, msg
        # the plotted points straddle the fold: the lowest μ is above it by the step² effect
        assert x[2] <= mu[i] + 1e-12
        assert mu[i] - x[2] < 1e-4, (da, mu[i], x[2])
        assert x[2] > cp.mu_c  # subcritical pitchfork: the imperfect state is lost earlier


def _superposed_envelope(rate, psi_a0, **kw):
    """δα̂ = 0 and the linear model: ψ_A(t; φ) = ψ_A⁰(b(t) cos φ + c(t) sin φ) with b, c the
    runs at φ = 0 and π/2; returns t ↦ (b, c) on a dense grid of the common window."""
    b = truss.simulate(rate, psi_a0=psi_a0, phase=0.0, rtol=1e-11, atol=1e-15, **kw)
    c = truss.simulate(rate, psi_a0=psi_a0, phase=math.pi / 2, rtol=1e-11, atol=1e-15, **kw)
    t_end = min(b.trajectory.t_end, c.trajectory.t_end, b.window[1] * T_OSC)
    t = np.linspace(0.0, t_end, 200001)
    return b.trajectory.reduced(t)[1], c.trajectory.reduced(t)[1]


def test_example_amplification(run_example):
    ns, out = run_example("plot_03_amplification")
    crit = ns["crit"]
    # the paper's κ = 0.819 and c ≈ 0.385 (an oscillation-free start reproduces them to ~1 %);
    # c = a0 t_osc/√κ with the printed a0 = β/3
    assert crit.kappa == pytest.approx(0.819, rel=0.02)
    assert crit.c == pytest.approx(0.385, rel=0.01)
    assert crit.c == pytest.approx(BETA / 3 * T_OSC / math.sqrt(crit.kappa), rel=1e-12)
    assert f"|mu'|_c = {crit.rate:.7f}" in out
    # the critical rate: min over t of f(ψ_S(t); μ(t)) (printed coefficients, trajectories on a
    # dense grid) is negative just below it and positive just above
    c = paper_coefficients(BETA, L0C)
    for factor, sign in ((1 - 1e-3, -1), (1 + 1e-3, 1)):
        r = truss.simulate(
            crit.rate * factor,
            mu0=0.35,
            protocol="slow-manifold",
            window="to-snap",
            rtol=1e-12,
            atol=1e-14,
        )
        t = np.linspace(0.0, r.trajectory.t_end, 100001)
        psi_s = r.trajectory.reduced(t)[0]
        mu = 0.35 - crit.rate * factor / T_OSC * t
        f_min = np.min(c["b1"] - c["b2"] * mu + c["b3"] * psi_s**2)
        assert sign * f_min > 1e-7, (factor, f_min)
    # the amplification (compiled path, 6 phases) against the superposition of two reference
    # runs: the same grid maximum, bounded by the exact envelope over all phases
    rates, amp = ns["rates"], ns["amplification"]
    assert len(rates) == len(amp) == 12
    phases = np.linspace(0.0, 2 * np.pi, 6, endpoint=False)
    for i in (0, 5, 11):
        b, cc = _superposed_envelope(rates[i], 1e-4, protocol="slow-manifold")
        grid = max(np.max(np.abs(np.cos(p) * b + np.sin(p) * cc)) for p in phases) / 1e-4
        exact = np.max(np.hypot(b, cc)) / 1e-4
        assert amp[i] == pytest.approx(grid, rel=1e-7), rates[i]
        # every φ is within π/6 of a grid phase (mod π): cos(π/6) E <= grid max <= E
        assert math.cos(math.pi / 6) * exact * (1 - 1e-9) <= amp[i] <= exact * (1 + 1e-9)
    # slower unloading amplifies more; below the critical rate more than anywhere above it;
    # the fastest keeps the precursor as the largest ψ_A (𝒜 = 1: the maximum is the start)
    assert np.all(np.diff(amp) <= 1e-9)
    below, above = np.asarray(amp)[rates < crit.rate], np.asarray(amp)[rates > crit.rate]
    assert below.size and above.size and below.min() > above.max()
    assert amp[-1] == pytest.approx(1.0, abs=1e-9)


def test_example_critical_equation(run_example):
    ns, out = run_example("plot_04_critical_equation")
    eq = ns["eq"]
    assert eq.c == pytest.approx(0.385, rel=0.01) and eq.kappa == pytest.approx(0.819, rel=0.02)
    assert eq.c == pytest.approx(BETA / 3 * T_OSC / math.sqrt(eq.kappa), rel=1e-12)
    assert f"c = {eq.c:.5f}" in out
    # the plotted closed forms against DOP853 on the ODE ψ'' = c − τ²ψ from τ = −4 with the
    # data of the "consistent" convention (ψ = c/τ², ψ' = d(c/τ²)/dτ) and φ_osc(−4) = 1, 0
    lines = ns["ax"].lines
    labels = [ln.get_label() for ln in lines]
    assert labels == ["φ_δα̂", "φ_osc", "ψ̃, γ = 0.25", "ψ̃, γ = 0.5"]
    tau = lines[0].get_data()[0]
    ti = 4.0
    c = eq.c
    for line, (y0, dy0, force) in zip(
        lines,
        [
            (c / ti**2, 2 * c / ti**3, c),
            (1.0, 0.0, 0.0),
            (c / ti**2 + 0.25, 2 * c / ti**3, c),
            (c / ti**2 + 0.5, 2 * c / ti**3, c),
        ],
        strict=True,
    ):
        sol = solve_ivp(
            lambda t, y, force=force: [y[1], force - t * t * y[0]],
            (-ti, ti),
            [y0, dy0],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            t_eval=tau,
        )
        x, y = line.get_data()
        np.testing.assert_array_equal(x, tau)
        np.testing.assert_allclose(y, sol.y[0], rtol=0, atol=1e-9)


def test_example_rod(run_example, monkeypatch):
    runs = []
    real_run = rod.run

    def recording_run(*args, **kwargs):
        runs.append(real_run(*args, **kwargs))
        return runs[-1]

    monkeypatch.setattr(rod, "run", recording_run)
    ns, out = run_example("plot_05_rod")
    arch = ns["arch"]
    assert [r.protocol.rate for r in runs] == [0.1, 0.25, 1.0]
    for r in runs:
        assert f"theta_max = {r.theta_max:.4f} rad, mu_snap = {r.mu_snap:.3f}" in out
    # the start is the static inverted equilibrium (independent Newton solve); fast unloading
    # keeps its asymmetry (θ_max is the initial |θ|), slow unloading grows it several-fold
    theta0 = abs(rod.equilibrium(arch, 0.35)["theta"])
    slow, mid, fast = runs
    assert mid.theta_max == pytest.approx(theta0, rel=1e-9)
    assert fast.theta_max == pytest.approx(theta0, rel=1e-9)
    assert slow.theta_max > 2 * theta0
    # dynamic delay: every snap comes after the imperfect arch's static fold, later for faster
    # unloading
    mu_fold = rod.fold_mu(arch)
    assert mu_fold > slow.mu_snap > mid.mu_snap > fast.mu_snap


# ---------------------------------------------------------------------- the session set-up


def _tree_without(tmp_path, source_root, keep=()):
    """A copy of the imported package's Python sources (without compiled extensions, except
    those named in ``keep``), a copy of conftest.py and one trivial test."""
    pkg = pathlib.Path(truss.__file__).resolve().parent
    shutil.copytree(
        pkg, tmp_path / "truss", ignore=shutil.ignore_patterns("*.so", "*.pyd", "__pycache__")
    )
    for name in keep:
        so = pathlib.Path(importlib.import_module(name).__file__)
        shutil.copy(so, tmp_path / "truss" / so.name)
    (tmp_path / "tests").mkdir()
    shutil.copy(source_root / "tests" / "conftest.py", tmp_path / "tests" / "conftest.py")
    (tmp_path / "tests" / "test_nothing.py").write_text("def test_nothing():\n    pass\n")
    return tmp_path


# The child imports from its working directory (the copy) first, as ``python -m pytest`` from
# a checkout does; an editable install's import redirection is removed, as without one.
_CHILD = """
import sys
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in type(f).__module__.lower()]
import pytest
sys.exit(pytest.main(["-p", "no:cacheprovider", "tests"]))
"""


@pytest.mark.parametrize("keep", [(), ("truss._rodcore",)], ids=["none-built", "rodcore-only"])
def test_session_fails_without_the_compiled_extensions(tmp_path, source_root, keep):
    root = _tree_without(tmp_path, source_root, keep)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run(
        [sys.executable, "-c", _CHILD], cwd=root, env=env, capture_output=True, text=True
    )
    out = p.stdout + p.stderr
    assert p.returncode == pytest.ExitCode.USAGE_ERROR, out
    missing = [n for n in EXTENSIONS if n not in keep]
    assert f"compiled extension missing: {', '.join(missing)}" in out
    assert str(root / "truss") in out  # where the unbuilt package was found
    assert 'pip install ".[test]"' in out and "cmake --build build/dev" in out
    assert "PYTHONPATH=$PWD pytest" in out
    assert "test_nothing" not in out and "passed" not in out  # nothing was run
