"""The worked examples of the documentation, run as shipped, and what they compute.

Each example is executed (as sphinx-gallery does when the docs are built) and the numbers it
prints or plots are checked against values obtained independently of the code path the example
uses: the paper's printed coefficient formulas, closed forms in β and L0C, the equilibrium
equations of the printed energy, an independent ODE integration, the superposition of basis runs
of the linear model and the static solution of the rod. The session set-up (``conftest.py``)
is checked here too: without the compiled extensions the session fails, naming them.
"""

import ast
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
    "plot_00_coefficients",
    "plot_01_bifurcations",
    "plot_02_fig1b_rod_shapes",
    "plot_03_fig1c_rod_angle_height",
    "plot_04_fig2_rod_precursor",
    "plot_05_fig2c_truss_amplification",
    "plot_06_fig3_rod_imperfection",
    "plot_07_fig4_rod_imperfection_precursor",
    "plot_08_fig5_truss_schematic",
    "plot_09_fig6a_critical_equation",
    "plot_10_fig6bc_maxima",
    "plot_11_fig7b_growth_surface",
    "plot_12_fig8_phase",
    # the truss-versus-rod validity map (drawn from truss/rod/validity.json, whose numbers the
    # rod's own tests check)
    "plot_rod_validity",
    # the model ladder (drawn from the lead's shipped measurements, checked by their tests)
    "plot_model_ladder",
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
        path = name if isinstance(name, pathlib.Path) else source_root / "examples" / f"{name}.py"
        try:
            namespace = runpy.run_path(str(path), run_name="__main__")
        finally:
            plt.close("all")
        return namespace, capsys.readouterr().out

    return run


def example_functions(source_root, name):
    """The imports, constants and functions of ``examples/<name>.py``, without running its
    top-level computation (the examples keep their computation in functions of the public API
    so that the tests can call them at reduced size)."""
    path = source_root / "examples" / f"{name}.py"
    tree = ast.parse(path.read_text(encoding="utf-8"))
    keep = (ast.Import, ast.ImportFrom, ast.FunctionDef)
    body = [
        node
        for node in tree.body
        if isinstance(node, keep)
        or (
            isinstance(node, ast.Assign)
            and all(isinstance(t, ast.Name) and t.id.isupper() for t in node.targets)
        )
    ]
    namespace = {"__name__": name}
    exec(compile(ast.Module(body=body, type_ignores=[]), str(path), "exec"), namespace)
    return namespace


def test_every_example_is_checked(source_root):
    shipped = {p.stem for p in (source_root / "examples").glob("plot_*.py")}
    assert shipped == EXAMPLES


def test_example_coefficients(run_example):
    ns, out = run_example("plot_00_coefficients")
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
    ns, out = run_example("plot_01_bifurcations")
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
    ns, out = run_example("plot_05_fig2c_truss_amplification")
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
    ns, out = run_example("plot_09_fig6a_critical_equation")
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
    ns, out = run_example("plot_03_fig1c_rod_angle_height")
    arch = ns["arch"]
    assert [r.protocol.rate for r in runs] == [0.1, 0.25, 1.0]
    for r in runs:
        assert f"theta_max = {r.theta_max:.4f} rad, mu_snap = {r.mu_snap:.3f}" in out
    # the start is the static inverted equilibrium (independent Newton solve); fast unloading
    # keeps its asymmetry (θ_max is the initial |θ|), slow unloading grows it several-fold
    theta0 = abs(rod.arch_equilibrium(arch, 0.35)["theta"])
    slow, mid, fast = runs
    assert mid.theta_max == pytest.approx(theta0, rel=1e-9)
    assert fast.theta_max == pytest.approx(theta0, rel=1e-9)
    assert slow.theta_max > 2 * theta0
    # dynamic delay: every snap comes after the imperfect arch's static fold, later for faster
    # unloading
    mu_fold = rod.fold_mu(arch)
    assert mu_fold > slow.mu_snap > mid.mu_snap > fast.mu_snap


# ------------------------------------------ the paper's figures: the examples' computations
# Called at reduced size (31 nodes, step 0.01 t*) through the functions the examples define.
SMALL = {"n_nodes": 31, "dt": 0.01}


def _mirror_asymmetry(shape):
    """max |y(x) − y(L − x)| of a centre line (nodes symmetric about its middle)."""
    return float(np.max(np.abs(shape[:, 1] - shape[::-1, 1])))


def test_fig1b_shapes(source_root):
    ns = example_functions(source_root, "plot_02_fig1b_rod_shapes")
    runs = (("fast", 1.0, 0.0), ("slow", 0.1, 0.0))
    res = ns["shape_runs"](runs, (-0.1, 0.0, 0.03), **SMALL)
    for r in res.values():
        assert r.shapes.shape == (3, SMALL["n_nodes"], 2)
        for shape, t in zip(r.shapes, r.shape_t, strict=True):
            # the clamps are on y = 0, a distance L(1 − α²μ) apart (the end-shortening)
            mu = r.protocol.mu0 - r.protocol.rate * t
            assert shape[0, 1] == shape[-1, 1] == 0.0
            assert shape[-1, 0] - shape[0, 0] == pytest.approx(1 - r.arch.alpha**2 * mu, 1e-12)
        # the middle shape is drawn at the snap: the midpoint height crosses zero there
        mid = r.shapes[1][SMALL["n_nodes"] // 2, 1]
        assert abs(mid) < 0.05 * r.arch.alpha
    # the slowly unloaded arch is the more asymmetric at its snap (the paper's point)
    fast, slow = (_mirror_asymmetry(res[k].shapes[1]) for k in ("fast", "slow"))
    assert slow > 2 * fast


def test_fig2_precursor_collapse_and_mirror(source_root):
    ns = example_functions(source_root, "plot_04_fig2_rod_precursor")
    run = ns["precursor_run"]
    a, b, m = run(0.1, 1.0, **SMALL), run(0.1, 2.0, **SMALL), run(0.1, -1.0, **SMALL)
    # a perfect arch is mirror-symmetric: the opposite push gives the opposite angle (to the
    # Newton tolerance of the time steps)
    np.testing.assert_allclose(m.theta, -a.theta, rtol=0, atol=1e-6 * np.max(np.abs(a.theta)))
    # linear in the push while small: θ_osc doubles and θ/θ_osc collapses (Fig. 2 (ii))
    assert b.theta_osc / a.theta_osc == pytest.approx(2.0, rel=1e-3)
    n = min(len(a.t), len(b.t)) - 1  # the last sample is the end of each run
    np.testing.assert_array_equal(a.t[:n], b.t[:n])
    scale = np.max(np.abs(a.theta[:n] / a.theta_osc))
    diff = np.abs(a.theta[:n] / a.theta_osc - b.theta[:n] / b.theta_osc)
    assert np.max(diff) < 5e-3 * scale
    assert a.amplification == pytest.approx(b.amplification, rel=5e-3)


def test_fig3_imperfection_odd_and_collapsing(source_root):
    ns = example_functions(source_root, "plot_06_fig3_rod_imperfection")
    run = ns["imperfect_run"]
    a, m = run(0.25, 1e-3, **SMALL), run(0.25, -1e-3, **SMALL)
    # mirror symmetry: δα̂ → −δα̂ gives θ → −θ (same snap)
    np.testing.assert_allclose(m.theta, -a.theta, rtol=0, atol=1e-6 * np.max(np.abs(a.theta)))
    # θ is odd in δα̂, so G = θ_max/δα differs between imperfections at O(δα̂²) only
    g = ns["growth_table"]((0.25,), (1e-3, 2e-3, 4e-2), **SMALL)[0]
    assert g[1] == pytest.approx(g[0], rel=1e-4)
    assert abs(g[2] / g[0] - 1) < 0.1 and abs(g[2] / g[0] - 1) > abs(g[1] / g[0] - 1)


def test_fig4_imperfection_and_precursor_superpose(source_root):
    ns = example_functions(source_root, "plot_07_fig4_rod_imperfection_precursor")
    table = ns["amplification_table"]
    # small δα̂ and small push: the response is linear in both, so θ(δα̂, F) − θ(δα̂, 0) is the
    # perfect arch's response to F; checked through θ_max of the three runs (max of a sum)
    both, _ = table((0.25,), (2.0,), dalpha=1e-3, **SMALL)
    alone, _ = table((0.25,), (0.0,), dalpha=1e-3, **SMALL)
    push, _ = table((0.25,), (2.0,), dalpha=0.0, **SMALL)
    assert both[0, 0] <= alone[0, 0] + push[0, 0] + 1e-9
    assert both[0, 0] >= max(alone[0, 0], push[0, 0]) - min(alone[0, 0], push[0, 0]) - 1e-9
    # a precursor much larger than δα: 𝒜 tends to the perfect arch's (the paper's Fig. 4b)
    big_max, big_osc = table((0.25,), (20.0,), dalpha=1e-3, **SMALL)
    ref_max, ref_osc = table((0.25,), (20.0,), dalpha=0.0, **SMALL)
    assert big_max[0, 0] / big_osc[0, 0] == pytest.approx(ref_max[0, 0] / ref_osc[0, 0], rel=0.1)


def test_fig5_schematic_is_an_equilibrium_of_the_exact_truss(source_root):
    ns = example_functions(source_root, "plot_08_fig5_truss_schematic")
    nodes = ns["truss_nodes"]
    # perfect clamps: the drawn truss is mirror-symmetric about the middle of the span
    p = nodes(0.35, "inverted", alpha=0.2, dalpha=0.0)
    span = p[3, 0]
    np.testing.assert_allclose(span - p[::-1, 0], p[:, 0], atol=1e-12)
    np.testing.assert_allclose(p[::-1, 1], p[:, 1], atol=1e-12)
    assert span == pytest.approx((2 + L0C) * (1 - 0.04 * 0.35), rel=1e-15)
    # the side-spring angle over α tends to the reduced model's ψ_S as α → 0, with error O(α²)
    psi = truss.equilibrium(0.35, model="quartic", state="inverted").q[0]
    errs = []
    for alpha in (0.2, 0.1):
        q = nodes(0.35, "inverted", alpha=alpha, dalpha=0.0)
        errs.append(abs(math.atan2(q[1, 1], q[1, 0]) / alpha - psi))
    assert 3.0 < errs[0] / errs[1] < 5.0, errs


def test_fig6bc_maxima_against_dop853(source_root):
    ns = example_functions(source_root, "plot_10_fig6bc_maxima")
    import asymptotics

    c = asymptotics.CriticalEquation.from_truss().c
    # the phase-optimal maximum of ψ̃ = φ_δα̂ + γ φ_osc at its optimal τ_i, against DOP853 on
    # ψ'' = c − τ²ψ from −τ_i with the consistent data (c/τ_i² + γ, 2c/τ_i³)
    out = asymptotics.max_psi_vs_gamma(c, ns["GAMMAS"][::4], 3.0)
    for g, ti, value in zip(out["gamma"], out["tau_i_opt"], out["max_psi"], strict=True):
        sol = solve_ivp(
            lambda t, y: [y[1], c - t * t * y[0]],
            (-ti, 5.0),
            [c / ti**2 + g, 2 * c / ti**3],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            dense_output=True,
        )
        tau = np.linspace(-ti, 5.0, 200001)
        assert value == pytest.approx(np.max(sol.sol(tau)[0]), abs=1e-7), g
    # the truss side at γ = 0: the compiled path against the reference (SciPy) integration
    growth = ns["truss_growth"]((0.0,), nphase=2)
    crit = truss.critical_rate()
    ref = truss.simulate(crit.rate, dalpha=1e-3, method="reference", rtol=1e-10)
    assert growth[0] == pytest.approx(ref.max_abs_psi_a / 1e-3, rel=1e-5)


def test_fig7b_truss_surface_against_reference(source_root):
    ns = example_functions(source_root, "plot_11_fig7b_growth_surface")
    g = ns["truss_surface"]((0.25,), (0.0,))
    ref = truss.simulate(
        0.25,
        dalpha=0.2,
        model="quartic",
        protocol="rest",
        method="reference",
        rtol=1e-10,
    )
    assert g[0, 0] == pytest.approx(ref.max_abs_psi_a / 0.2, rel=1e-5)
    # the rod's γ is the measured θ_osc/δα: without a push it comes from the sudden start
    gamma, growth = ns["rod_surface"]((0.25,), (0.0,), **SMALL)
    assert 0 < gamma[0, 0] < 1 and growth[0, 0] > 0


def test_fig8_phase_matters_at_slow_rates(source_root):
    ns = example_functions(source_root, "plot_12_fig8_phase")
    runs = ns["phase_runs"](0.1, n_phase=3, **SMALL)
    mu0s = [r.protocol.mu0 for r in runs]
    np.testing.assert_allclose(np.diff(mu0s), 0.1 * ns["PERIOD"] / 3, rtol=1e-12)
    amp = [r.amplification for r in runs]
    # the same experiment started a third of a period apart: the amplification depends on it
    assert max(amp) > 1.05 * min(amp) and min(amp) > 1


# ----------------------------------------------------------------------------- the tutorials
TUTORIALS = {"plot_1_first_session", "plot_2_critical_rate_script"}


def test_every_tutorial_is_checked(source_root):
    shipped = {p.stem for p in (source_root / "docs" / "tutorials_src").glob("plot_*.py")}
    assert shipped == TUTORIALS


def test_tutorial_critical_rate_script(source_root, run_example):
    path = source_root / "docs" / "tutorials_src" / "plot_2_critical_rate_script.py"
    ns, out = run_example(path)
    crit = ns["crit"]
    # its independent check, as printed: min f < 0 just below |μ̇|_c and > 0 just above
    signs = re.findall(r"min f = ([+-])\d", out)
    assert signs == ["-", "+"], out
    assert out.count("True") == 1
    # the answer it writes says its unit and error, and reads back as the same experiment
    answer = ns["answer"]
    assert answer["unit"] == "per t_osc" and 0 < answer["error_estimate"] < 1e-6 * crit.rate
    assert truss.Experiment(**answer["experiment"]) == ns["base"]
    # the adiabatic rate is protocol-free: the same at every μ0 of the scan
    rates = [float(x) for x in re.findall(r"adiabatic, mu0 = [\d.]+: \|mu'\|_c = ([\d.]+)", out)]
    assert len(rates) == 3 and max(rates) - min(rates) < 1e-6 * rates[0]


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
