"""Generated numerical code against the symbolic expressions, and regeneration."""

import importlib
import subprocess
import sys
import textwrap

import mpmath
import numpy as np
import pytest
import sympy as sp

from truss import symbolic as S  # noqa: E402
from truss.codegen import MODELS, load_coefficients, load_model  # noqa: E402

PARAMS = {"mu": (0.1, 0.5), "dalpha": (-0.3, 0.3), "alpha": (0.05, 0.4)}


def _random_point(level, rng):
    beta, l0c = rng.uniform(0.05, 0.3), rng.uniform(0.4, 1.2)
    if level == "exact":
        mod = load_model("exact")
        z = [rng.uniform(-1.2, 1.2), rng.uniform(-0.5, 0.5), rng.uniform(-1, 1), rng.uniform(-1, 1)]
        mu, da, al = (rng.uniform(*PARAMS[k]) for k in ("mu", "dalpha", "alpha"))
        p = (mu, da, al, beta, l0c)
        y = mod.from_reduced(np.array(z), *p) + rng.normal(0, 1e-3, 8)  # off the slaved widths
        return y, p
    y = np.array(
        [rng.uniform(-1.5, 1.5), rng.uniform(-0.6, 0.6), rng.uniform(-1, 1), rng.uniform(-1, 1)]
    )
    mu, da = (rng.uniform(*PARAMS[k]) for k in ("mu", "dalpha"))
    return y, (mu, da, beta, l0c)


@pytest.fixture(scope="module")
def symbolic_funcs():
    out = {}
    for level in MODELS:
        eom = S.equations_of_motion(level)
        args = (*eom["states"], *eom["params"])
        out[level] = {
            k: sp.lambdify(
                args, eom[k] if k in ("potential", "kinetic") else list(eom[k]), "mpmath"
            )
            for k in ("rhs", "jac", "potential", "kinetic")
        }
    return out


@pytest.mark.parametrize("level", MODELS)
def test_generated_matches_symbolic(level, symbolic_funcs, rng):
    mod = load_model(level)
    with mpmath.workdps(30):
        f = symbolic_funcs[level]
        for _ in range(20):
            y, p = _random_point(level, rng)
            args = [mpmath.mpf(float(v)) for v in (*y, *p)]
            ref = {k: np.array([float(v) for v in np.atleast_1d(f[k](*args))]) for k in f}
            got = {
                "rhs": mod.rhs(0.0, y, *p),
                "jac": mod.jac(0.0, y, *p).ravel(),
                "potential": np.atleast_1d(mod.potential(y, *p)),
                "kinetic": np.atleast_1d(mod.kinetic(y, *p)),
            }
            for k in ref:
                # rtol 1e-12 (issue 2). The reference is exact to 30 digits; double-precision
                # round-off in the generated formulas is ~1e-15 relative to the largest terms, so
                # entries that cancel to ~0 are compared with an absolute floor of 1e-12 * the
                # largest entry of the same quantity.
                scale = np.max(np.abs(ref[k]))
                np.testing.assert_allclose(
                    got[k], ref[k], rtol=1e-12, atol=1e-12 * scale, err_msg=k
                )


def test_generated_metadata():
    for level in MODELS:
        mod = load_model(level)
        assert mod.NSTATE == len(mod.STATES) and mod.NPARAM == len(mod.PARAMS)
    assert load_model("linear").STATES == ("psi_s", "psi_a", "dpsi_s", "dpsi_a")
    assert load_model("quartic").PARAMS == ("mu", "dalpha", "beta", "l0c")
    assert load_model("exact").PARAMS == ("mu", "dalpha", "alpha", "beta", "l0c")
    with pytest.raises(ValueError, match="model"):
        load_model("cubic")


def test_generated_coefficients_match_symbolic(rng):
    coefs = S.coefficients()
    gen = load_coefficients()
    from truss.symbolic._symbols import L0C, beta, dalpha, mu

    for _ in range(5):
        b, lc, m, da = (
            rng.uniform(0.05, 0.3),
            rng.uniform(0.4, 1.2),
            rng.uniform(0, 1),
            rng.uniform(-0.3, 0.3),
        )
        num = gen.coefficients(b, lc)
        for name, val in num.items():
            ref = float(coefs[name].subs({beta: b, L0C: lc}))
            assert val == pytest.approx(ref, rel=1e-14)  # a few roundings of a short formula
        ref_u0 = float(coefs["U0"].subs({beta: b, L0C: lc, mu: m, dalpha: da}))
        assert gen.u0(m, b, lc, da) == pytest.approx(ref_u0, rel=1e-14)
        # the strings parse back to the same expressions (beta must be declared a Symbol:
        # plain sympify would read it as the Beta function)
        names = {"beta": beta, "L0C": L0C, "mu": mu, "dalpha": dalpha}
        for name, text in gen.SYMBOLIC.items():
            assert sp.cancel(sp.sympify(text, locals=names) - coefs[name]) == 0


def _reduced_equilibrium(mu, beta, l0c):
    """Root psi_S of the psi_S equation at psi_A = 0 (dalpha = 0): the inverted state."""
    c = load_coefficients().coefficients(beta, l0c)
    roots = np.roots([-c["a4"], 0.0, -(c["a2"] - c["a3"] * mu), c["a1"]])
    real = np.sort(roots[np.abs(roots.imag) < 1e-12].real)
    return real[0]  # the most negative one: the inverted state


@pytest.mark.parametrize("level", ["linear", "quartic"])
def test_frequencies_jacobian_vs_hessian_reduced(level):
    from truss.symbolic._symbols import L0C, beta, dalpha, mu, psi_A, psi_S

    mod = load_model(level)
    eom = S.equations_of_motion(level)
    hess = sp.hessian(eom["potential"], (psi_S, psi_A))
    hfun = sp.lambdify((psi_S, psi_A, mu, dalpha, beta, L0C), hess, "numpy")
    mass = np.diag([float(m) for m in eom["mass"]])
    for m in (0.3, 0.35, 0.45):
        ps = _reduced_equilibrium(m, 0.110, 0.655)
        y = np.array([ps, 0.0, 0.0, 0.0])
        p = (m, 0.0, 0.110, 0.655)
        assert np.max(np.abs(mod.rhs(0.0, y, *p))) < 1e-13  # it is an equilibrium
        lam = np.linalg.eigvals(mod.jac(0.0, y, *p))
        omega2_jac = np.sort((-(lam**2)).real)[::2]  # eigenvalues come in +-i omega pairs
        h = np.array(hfun(ps, 0.0, *p), dtype=float)
        omega2_hess = np.sort(np.linalg.eigvals(np.linalg.solve(mass, h)).real)
        # two independent computations of the same 2x2 problem: agree to round-off
        np.testing.assert_allclose(omega2_jac, omega2_hess, rtol=1e-10)
        assert np.all(omega2_hess > 0)  # the inverted state is stable for mu > mu_c


def test_frequencies_jacobian_vs_hessian_exact():
    eom = S.equations_of_motion("exact")
    states = eom["states"][:4]
    mod = load_model("exact")
    args = (*states, *eom["params"])
    hfun = sp.lambdify(args, sp.hessian(eom["potential"], states), "mpmath")
    red = load_model("quartic")
    with mpmath.workdps(30):
        for al in (0.3, 0.1):
            m, b, lc = 0.35, 0.110, 0.655
            p = (m, 0.0, al, b, lc)
            z = np.array([_reduced_equilibrium(m, b, lc), 0.0, 0.0, 0.0])
            y = mod.from_reduced(z, *p)
            for _ in range(30):  # Newton on the accelerations (velocities zero)
                f = mod.rhs(0.0, y, *p)[4:]
                jq = mod.jac(0.0, y, *p)[4:, :4]
                step = np.linalg.solve(jq, -f)
                y[:4] += step
                if np.max(np.abs(step)) < 1e-15:
                    break
            assert np.max(np.abs(mod.rhs(0.0, y, *p))) < 1e-10
            lam = np.linalg.eigvals(mod.jac(0.0, y, *p))
            omega2_jac = np.sort((-(lam**2)).real)
            h = np.array(hfun(*[mpmath.mpf(float(v)) for v in (*y[:4], *p)]).tolist(), dtype=float)
            omega2_hess = np.sort(np.linalg.eigvals(al**2 * h).real)  # M = I/alpha^2
            # the pairs +-i omega give each omega^2 twice
            np.testing.assert_allclose(omega2_jac[::2], omega2_hess, rtol=1e-8, atol=1e-12)
            # The two slow modes approach those of the reduced model as alpha -> 0 (O(alpha^2)).
            lam_r = np.linalg.eigvals(red.jac(0.0, np.array([z[0], 0, 0, 0]), m, 0.0, b, lc))
            slow_r = np.sort((-(lam_r**2)).real)[::2]
            assert np.allclose(omega2_hess[:2], slow_r, rtol=5 * al**2)


def test_exact_conversions_round_trip(rng):
    mod = load_model("exact")
    for _ in range(10):
        w = rng.uniform(-1, 1, 8)
        m, da, al, b, lc, dmu = 0.3, 0.1, rng.uniform(0.01, 0.4), 0.11, 0.655, rng.uniform(-1, 1)
        y = mod.from_widths(w, m, al, dmu)
        back = mod.to_reduced(y, m, da, al, b, lc, dmu)
        # W is recovered from x = 1 - alpha^2 Omega/2: round-off amplified by 1/alpha^2
        np.testing.assert_allclose(back, w, rtol=0, atol=1e-14 / al**2)
        # from_reduced = from_widths at the slaved widths
        z = w[:4]
        ws, wa = load_coefficients().slaved_widths(z[0], z[1], m, lc)
        y1 = mod.from_reduced(z, m, da, al, b, lc, 0.0)
        back = mod.to_reduced(y1, m, da, al, b, lc, 0.0)
        np.testing.assert_allclose(back[4:6], [ws, wa], atol=1e-14 / al**2)


def test_regeneration_is_byte_identical(capsys, source_root):
    from truss.codegen.__main__ import main as codegen_main
    from truss.codegen._generate import generated_files

    # `python -m truss.codegen --check` (cached derivation) finds every file up to date ...
    assert codegen_main(["--check", "--root", str(source_root)]) == 0, capsys.readouterr().out
    # ... and a cold derivation (no cache) generates byte-identical text
    root = source_root
    for rel, text in generated_files(cache=False).items():
        assert (root / rel).read_text(encoding="utf-8") == text, f"{rel} is out of date"


@pytest.mark.parametrize("level", ["quartic", "exact"])
def test_rhs_conserves_generated_energy(level, rng):
    # d(T + U)/dt = grad_q U . v + grad_v T . a = 0 for the Lagrangian levels at fixed mu:
    # ties rhs to the generated potential and kinetic energies (central differences, h = 1e-6:
    # truncation ~1e-12 relative, round-off ~1e-10; tolerance 1e-7 of the largest term).
    mod = load_model(level)
    n = mod.NSTATE // 2
    for _ in range(5):
        y, p = _random_point(level, rng)
        f = mod.rhs(0.0, y, *p)
        terms = []
        for i in range(mod.NSTATE):
            h = 1e-6
            yp, ym = y.copy(), y.copy()
            yp[i] += h
            ym[i] -= h
            energy_p = mod.potential(yp, *p) + mod.kinetic(yp, *p)
            energy_m = mod.potential(ym, *p) + mod.kinetic(ym, *p)
            terms.append((energy_p - energy_m) / (2 * h) * f[i])
        terms = np.array(terms)
        assert abs(terms.sum()) < 1e-7 * np.max(np.abs(terms)), terms
        assert np.max(np.abs(terms[:n])) > 0


def test_linear_model_is_not_exactly_conservative():
    # documented: dyn1B drops -b3 psi_S psi_A^2 / 2, so its "potential" is not conserved
    mod = load_model("linear")
    y, p = np.array([0.5, 0.4, 0.3, 0.2]), (0.3, 0.0, 0.11, 0.655)
    f = mod.rhs(0.0, y, *p)
    h = 1e-6
    rate = 0.0
    for i in range(4):
        yp, ym = y.copy(), y.copy()
        yp[i] += h
        ym[i] -= h
        de = (
            mod.potential(yp, *p)
            + mod.kinetic(yp, *p)
            - mod.potential(ym, *p)
            - mod.kinetic(ym, *p)
        )
        rate += de / (2 * h) * f[i]
    c = load_coefficients().coefficients(0.11, 0.655)
    # the missing power: -(b3 psi_S psi_A^2 / 2) * 2 * dpsi_S ... = b3 psi_S psi_A^2 dpsi_S
    expected = c["b3"] * y[0] * y[1] ** 2 * y[2]
    assert rate == pytest.approx(expected, rel=1e-6)


def test_generated_modules_import_only_numpy_and_math():
    code = textwrap.dedent(
        """
        import sys
        import truss
        assert "sympy" not in sys.modules, "import truss imported sympy"
        from truss.codegen import load_model
        for name in ("linear", "quartic", "exact"):
            load_model(name)
        import truss._generated.coefficients
        assert "sympy" not in sys.modules, "a generated module imported sympy"
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    for name in (*MODELS, "coefficients"):
        src = importlib.import_module(f"truss._generated.{name}").__file__
        text = open(src, encoding="utf-8").read()
        imports = {ln.split()[1] for ln in text.splitlines() if ln.startswith(("import ", "from "))}
        assert imports <= {"math", "numpy"}, imports


def test_cpp_headers_match_python(rng, run_cpp):
    cases = {level: _random_point(level, rng) for level in MODELS}
    lines = ["#include <cstdio>"]
    lines += [f'#include "generated/{level}.h"' for level in MODELS]
    lines.append("int main() {")
    for level, (y, p) in cases.items():
        n = len(y)
        ys = ", ".join(repr(float(v)) for v in y)
        ps = ", ".join(repr(float(v)) for v in p)
        lines += [
            "  {",
            f"    const double y[] = {{{ys}}}; const double p[] = {{{ps}}};",
            f"    double d[{n}], J[{n * n}];",
            f"    vmt::gen::{level}::rhs(0.0, y, p, d); vmt::gen::{level}::jac(0.0, y, p, J);",
            f'    for (int i = 0; i < {n}; ++i) std::printf("%.17g\\n", d[i]);',
            f'    for (int i = 0; i < {n * n}; ++i) std::printf("%.17g\\n", J[i]);',
            f'    std::printf("%.17g\\n", vmt::gen::{level}::potential(y, p));',
            f'    std::printf("%.17g\\n", vmt::gen::{level}::kinetic(y, p));',
            f'    static_assert(vmt::gen::{level}::nstate == {n}, "nstate");',
            "  }",
        ]
    lines += ["  return 0;", "}"]
    out = np.array([float(v) for v in run_cpp("\n".join(lines)).split()])
    expected = []
    for level, (y, p) in cases.items():
        mod = load_model(level)
        expected += [
            *mod.rhs(0.0, y, *p),
            *mod.jac(0.0, y, *p).ravel(),
            mod.potential(y, *p),
            mod.kinetic(y, *p),
        ]
    expected = np.array(expected)
    # same formulas, same operation order up to the compiler: agree to a few ulps of the
    # largest entry
    np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-13 * np.max(np.abs(expected)))


def test_generate_and_check_in_a_fresh_tree(tmp_path):
    from truss.codegen import check, generate

    written = generate(tmp_path)
    rels = {p.relative_to(tmp_path).as_posix() for p in written}
    assert {"truss/_generated/linear.py", "cpp/generated/exact.h"} <= rels
    (tmp_path / "cpp/generated/linear.h").write_text("// edited by hand\n")
    assert check(tmp_path) == ["cpp/generated/linear.h"]
