"""``vmtruss asymptotics``: the critical parabolic-cylinder equation ψ̃'' = c − τ²ψ̃."""

from __future__ import annotations

import argparse
import math

from ..validation import MU0_MAX, TAU_I_MAX, NumberText, ParameterError, as_int_in_range
from . import print_json
from ._args import UserError, add_json, finite, in_range, positive
from ._options import add_experiment_options

__all__ = ["register"]

#: The result is confirmed at this many more digits than --digits.
CONFIRM_DIGITS = 10


def register(subparsers) -> None:
    """Add the ``asymptotics`` sub-command."""
    p = subparsers.add_parser(
        "asymptotics",
        help="closed-form solution of the critical equation psi'' = c - tau^2 psi",
        description="Solve the critical equation of the truss at the critical unloading rate, "
        "psi'' = c - tau^2 psi from tau = -tau_i, in closed form (parabolic cylinder functions "
        "D_{-1/2}((+-1+i) tau), mpmath). psi = phi_da + gamma phi_osc. Times tau are the "
        "dimensionless time of the critical equation, tau = (t_osc^2 kappa)^(1/4) (t - t*) with "
        "t in units of t_osc. By default c comes from the truss's critical trajectory "
        "(truss.dynamics.critical_rate).",
    )
    p.add_argument(
        "--tau-i",
        type=in_range("--tau-i", 0.0, TAU_I_MAX, lo_open=True),
        required=True,
        help=f"start time -tau_i, in (0, {TAU_I_MAX:g}]",
    )
    p.add_argument(
        "--gamma", type=finite("--gamma"), default=0.0, help="gamma = psi_A0/dalpha (default 0)"
    )
    p.add_argument(
        "--c",
        type=positive("--c"),
        default=None,
        help="explicit forcing c (overrides --source)",
    )
    p.add_argument(
        "--source",
        choices=("truss", "paper"),
        default="truss",
        help="where c comes from: the truss's critical trajectory (default) or the paper's "
        "printed 0.385 (comparison only)",
    )
    _add_truss_options(p)
    _add_solution_options(p)
    add_json(p)
    p.set_defaults(func=_run)


def _add_truss_options(p) -> None:
    """The truss whose critical trajectory gives c (``--source truss``)."""
    add_experiment_options(
        p,
        ("protocol", "mu0", "beta", "l0c"),
        defaults={"protocol": "adiabatic"},
        concrete=True,
        overrides={
            "protocol": {
                "help": "start protocol of the truss's critical trajectory (default adiabatic: "
                "the protocol-free critical rate)"
            },
            "mu0": {
                "type": in_range("--mu0", 0.0, MU0_MAX, lo_open=True),
                "help": "truss initial mu (default {default})",
            },
            "beta": {"help": "truss beta, in [0.001, 1] (default {default})"},
            "l0c": {"help": "truss L0C, in [0.05, 4] (default {default})"},
        },
    )


def _add_solution_options(p) -> None:
    """The closed-form solution: its initial data, precision, window and basis."""
    p.add_argument(
        "--convention",
        choices=("consistent", "printed", "slow"),
        default="consistent",
        help="initial data of phi_da at -tau_i: slope +2c/tau_i^3 (consistent, default), the "
        "paper's printed -2c/tau_i^3, or the exact slow solution (tau_i -> infinity limit)",
    )
    p.add_argument(
        "--digits",
        type=_digits,
        default=20,
        help="target decimal digits, >= 15 (float64's precision; default 20); the results "
        f"are confirmed at {CONFIRM_DIGITS} more",
    )
    p.add_argument(
        "--tau-end",
        type=in_range("--tau-end", -1e3, 1e3),
        default=5.0,
        help="end of the time window for the maxima (default 5)",
    )
    p.add_argument(
        "--phase-optimal",
        action="store_true",
        help="maximise max psi over tau_i in one phase period [T, sqrt(T^2 + 4 pi)], T = --tau-i",
    )
    p.add_argument(
        "--basis",
        choices=("d", "real"),
        default="d",
        help="homogeneous basis: parabolic cylinder D_{-1/2}((+-1+i) tau) (default, Appendix A) "
        "or the equivalent, faster real 0F1 basis",
    )


def _digits(text: str) -> int:
    """``--digits``: the closed forms' precision range, less the confirmation's extra digits."""
    # asymptotics loads mpmath: imported when --digits is given, not when the parser is built
    from asymptotics import MAX_DIGITS, MIN_DIGITS  # lazy: asymptotics loads mpmath

    try:
        return as_int_in_range(
            "--digits", NumberText(text), MIN_DIGITS, MAX_DIGITS - CONFIRM_DIGITS
        )
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _run(args) -> int:
    """Solve the critical equation, find and confirm its maxima, and print them."""
    # asymptotics loads mpmath: only when the command runs
    from asymptotics import CriticalSolution  # lazy: loads mpmath

    eq = _equation(args)
    if not args.tau_end > -args.tau_i:
        raise UserError(f"--tau-end must be > -tau_i = {-args.tau_i:g} (got {args.tau_end:g})")
    tau_i = _start(args, eq)
    sol, hi = (
        CriticalSolution(eq.c, tau_i, convention=args.convention, digits=d, basis=args.basis)
        for d in (args.digits, args.digits + CONFIRM_DIGITS)
    )
    out = _maxima(args, eq, tau_i, sol, hi)
    for k, x in out.items():
        if isinstance(x, float) and not math.isfinite(x):
            raise ArithmeticError(f"{k} is not finite")
    if args.json:
        print_json(out)
    else:
        for k, x in out.items():
            print(f"{k:>20s}: {x:.12g}" if isinstance(x, float) else f"{k:>20s}: {x}")
    return 0


def _equation(args):
    """The critical equation of ``--c``, ``--source paper`` or the truss's trajectory."""
    from asymptotics import CriticalEquation  # lazy: loads mpmath

    if args.c is not None:
        return CriticalEquation(c=args.c, source="explicit")
    if args.source == "paper":
        return CriticalEquation.paper()
    try:
        return CriticalEquation.from_truss(
            beta=args.beta, l0c=args.l0c, protocol=args.protocol, mu0=args.mu0
        )
    except RuntimeError as exc:
        raise UserError(f"{exc} (use --c or --source paper)") from None


def _start(args, eq) -> float:
    """τ_i: ``--tau-i``, or with ``--phase-optimal`` the start of the largest maximum."""
    from asymptotics import phase_optimal_max  # lazy: loads mpmath

    if not args.phase_optimal:
        return args.tau_i
    tau_i, _ = phase_optimal_max(
        eq.c,
        args.gamma,
        args.tau_i,
        convention=args.convention,
        digits=args.digits,
        tau_end=args.tau_end,
        basis=args.basis,
    )
    return tau_i


def _maxima(args, eq, tau_i, sol, hi) -> dict:
    """The maxima of φ_δα̂, |φ_osc| and ψ, confirmed at the higher precision of ``hi``."""
    from asymptotics import temporal_max  # lazy: loads mpmath

    da = temporal_max(sol, "phi_da", tau_end=args.tau_end)
    osc = temporal_max(sol, "phi_osc", tau_end=args.tau_end, absolute=True)
    psi = temporal_max(sol, "psi", gamma=args.gamma, tau_end=args.tau_end)
    pairs = [
        (sol.phi_da(da.tau), hi.phi_da(da.tau)),
        (sol.phi_osc(osc.tau), hi.phi_osc(osc.tau)),
        (sol.psi(psi.tau, args.gamma), hi.psi(psi.tau, args.gamma)),
    ]
    discrepancy = max(float(abs(a - b)) / max(1.0, float(abs(b))) for a, b in pairs)
    if not discrepancy <= 10.0 ** (-args.digits):
        raise ArithmeticError(
            f"results at {args.digits} and {args.digits + CONFIRM_DIGITS} digits differ by "
            f"{discrepancy:.3g}"
        )
    out = {
        "tau_i": tau_i,
        "gamma": args.gamma,
        "c": eq.c,
        "c_source": eq.source,
        "convention": args.convention,
        "digits": args.digits,
        "tau_end": args.tau_end,
        "phase_optimal": bool(args.phase_optimal),
        "basis": args.basis,
        "argmax_phi_da": da.tau,
        "argmax_phi_da_error": da.tau_error,
        "max_phi_da": da.value,
        "max_phi_da_error": da.value_error,
        "argmax_phi_osc": osc.tau,
        "argmax_phi_osc_error": osc.tau_error,
        "max_abs_phi_osc": osc.value,
        "max_abs_phi_osc_error": osc.value_error,
        "phi_osc_at_argmax": float(sol.phi_osc(osc.tau)),
        "argmax_psi": psi.tau,
        "argmax_psi_error": psi.tau_error,
        "max_psi": psi.value,
        "max_psi_error": psi.value_error,
        "max_is_interior": bool(psi.interior),
        "confirm_discrepancy": discrepancy,
    }
    if eq.c_error is not None:
        out["c_error"] = eq.c_error
    if eq.kappa is not None:
        out.update(kappa=eq.kappa, time_scale=eq.time_scale, time_unit=eq.time_unit)
    return out
