"""``vmtruss derive``: the coefficients of the reduced truss model, symbolic and numeric."""

from __future__ import annotations

from ..codegen import load_coefficients
from . import print_json
from ._args import add_json
from ._options import add_experiment_options

_KEYS = ("a0", "a1", "a2", "a3", "a4", "b1", "b2", "b3", "b4")


def register(subparsers) -> None:
    """Add the ``derive`` sub-command."""
    p = subparsers.add_parser(
        "derive",
        help="print the coefficients a0..a4, b1..b4 of the reduced truss energy",
        description="Print the coefficients of the reduced (small clamp angle) energy of the "
        "double-mass von Mises truss, U = -a0 dalpha psi_A/2 - a1 psi_S + (a2 - a3 mu) psi_S^2/2 "
        "+ a4 psi_S^4/4 + (b1 - b2 mu + b3 psi_S^2) psi_A^2/2 + b4 psi_A^4/4 + U0 (units of "
        "k l0^2 alpha^4; psi_A = (theta_L - theta_R)/alpha), as exact expressions in beta and "
        "L0C and as numbers.",
    )
    add_experiment_options(
        p,
        ("beta", "l0c"),
        concrete=True,
        overrides={
            "beta": {
                "help": "bending stiffness beta = 3B/(alpha^2 k l0^2), in [0.001, 1] "
                "(default {default})"
            },
            "l0c": {"help": "length ratio L0C = l0c/l0, in [0.05, 4] (default {default})"},
        },
    )
    out = p.add_mutually_exclusive_group()
    out.add_argument(
        "--latex", action="store_true", help="print the reduced energy and equations in LaTeX"
    )
    add_json(out)
    p.set_defaults(func=_main)


def _main(args) -> int:
    """Print the coefficients (or the LaTeX of the energy and the equations)."""
    gen = load_coefficients()
    values = gen.coefficients(args.beta, args.l0c)
    symbolic = dict(gen.SYMBOLIC)
    if args.latex:
        print(_latex())
        return 0
    if args.json:
        obj = {k: values[k] for k in _KEYS}
        obj.update(
            beta=args.beta,
            l0c=args.l0c,
            symbolic=symbolic,
            convention="psi_A = (theta_L - theta_R)/alpha; energy term -a0*dalpha*psi_A/2",
        )
        print_json(obj)
        return 0
    rows = [(k, symbolic[k], f"{values[k]:.12g}") for k in _KEYS]
    rows.append(("U0", symbolic["U0"], "(depends on mu, dalpha)"))
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    print(f"Reduced truss energy coefficients at beta = {args.beta:g}, L0C = {args.l0c:g}")
    print("(units of k l0^2 alpha^4; psi_A = (theta_L - theta_R)/alpha)")
    print(f"{'name':<{w0}}  {'symbolic':<{w1}}  numeric")
    for name, sym, num in rows:
        print(f"{name:<{w0}}  {sym:<{w1}}  {num}")
    return 0


def _latex() -> str:
    """The reduced energy, the slaved widths and the equations of motion in LaTeX."""
    import sympy as sp  # lazy: heavy, only for --latex

    from ..symbolic import (  # lazy: imports sympy
        coefficients,
        equations_of_motion,
        paper_form,
        reduced_energy,
        slaved_widths,
        symbols,
    )

    dpsi_S, dpsi_A = symbols.dpsi_S, symbols.dpsi_A
    names = dict(symbols.LATEX_NAMES)
    names.update({c: c.name[0] + "_" + c.name[1:] for c in symbols.COEFFICIENT_SYMBOLS})
    names[dpsi_S] = r"\dot{\psi}_S"
    names[dpsi_A] = r"\dot{\psi}_A"

    def tex(e):
        return sp.latex(e, symbol_names=names)

    lines = [
        "% Reduced energy (units of k l_0^2 \\alpha^4), psi_A = (theta_L - theta_R)/alpha:",
        r"\tilde{U} = " + tex(paper_form()),
        r"\tilde{U} = " + tex(reduced_energy()),
        "% Slaved widths:",
        r"W_S = " + tex(slaved_widths()["W_S"]) + r", \quad W_A = " + tex(slaved_widths()["W_A"]),
        "% Kinetic energy (natural time t^ = alpha sqrt(k/m) t; dots are d/dt^):",
        r"\tilde{T} = " + tex(dpsi_S**2 + dpsi_A**2 / 4),
    ]
    for level in ("linear", "quartic"):
        eom = equations_of_motion(level, in_coefficients=True)
        lines.append(f"% Equations of motion, {level} model (natural time):")
        lines.append(r"\ddot{\psi}_S = " + tex(sp.factor_terms(eom["rhs"][2])))
        lines.append(r"\ddot{\psi}_A = " + tex(sp.factor_terms(eom["rhs"][3])))
    coefs = coefficients()
    lines.append("% Coefficients:")
    for c in symbols.COEFFICIENT_SYMBOLS:
        lines.append(f"{names[c]} = {tex(coefs[c.name])}")
    return "\n".join(lines)
