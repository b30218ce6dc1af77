"""``vmtruss asymptotics``: the critical parabolic-cylinder equation ψ̃'' = c − τ²ψ̃."""

from __future__ import annotations

from ..constants import BETA, L0C
from ..dynamics import PROTOCOLS
from ..validation import MU0_MAX, TAU_I_MAX
from . import print_json
from ._args import beta_type, finite, in_range, int_in_range, l0c_type, positive

__all__ = ["register"]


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
    p.add_argument("--gamma", type=finite("--gamma"), default=0.0, help="gamma = psi_A0/dalpha")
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
    p.add_argument(
        "--protocol",
        choices=PROTOCOLS,
        default="adiabatic",
        help="start protocol of the truss's critical trajectory (default adiabatic: the "
        "protocol-free critical rate)",
    )
    p.add_argument(
        "--mu0",
        type=in_range("--mu0", 0.0, MU0_MAX, lo_open=True),
        default=0.35,
        help="truss initial mu",
    )
    p.add_argument("--beta", type=beta_type(), default=BETA, help="truss beta, in [0.001, 1]")
    p.add_argument("--l0c", type=l0c_type(), default=L0C, help="truss L0C, in [0.05, 4]")
    p.add_argument(
        "--convention",
        choices=("consistent", "printed", "slow"),
        default="consistent",
        help="initial data of phi_da at -tau_i: slope +2c/tau_i^3 (consistent, default), the "
        "paper's printed -2c/tau_i^3, or the exact slow solution (tau_i -> infinity limit)",
    )
    p.add_argument(
        "--digits",
        type=int_in_range("--digits", 15, 1000),
        default=20,
        help="target decimal digits (>= 15, float64's precision)",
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
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_run)


def _run(args) -> int:
    import math

    from asymptotics import CriticalEquation, CriticalSolution, phase_optimal_max, temporal_max

    from ._args import UserError

    if args.c is not None:
        eq = CriticalEquation(c=args.c, source="explicit")
    elif args.source == "paper":
        eq = CriticalEquation.paper()
    else:
        try:
            eq = CriticalEquation.from_truss(
                beta=args.beta, l0c=args.l0c, protocol=args.protocol, mu0=args.mu0
            )
        except RuntimeError as exc:
            raise UserError(f"{exc} (use --c or --source paper)") from None
    if not args.tau_end > -args.tau_i:
        raise UserError(f"--tau-end must be > -tau_i = {-args.tau_i:g} (got {args.tau_end:g})")
    tau_i = args.tau_i
    if args.phase_optimal:
        tau_i, _ = phase_optimal_max(
            eq.c,
            args.gamma,
            args.tau_i,
            convention=args.convention,
            digits=args.digits,
            tau_end=args.tau_end,
            basis=args.basis,
        )
    sol = CriticalSolution(
        eq.c, tau_i, convention=args.convention, digits=args.digits, basis=args.basis
    )
    da = temporal_max(sol, "phi_da", tau_end=args.tau_end)
    osc = temporal_max(sol, "phi_osc", tau_end=args.tau_end, absolute=True)
    psi = temporal_max(sol, "psi", gamma=args.gamma, tau_end=args.tau_end)
    # confirmation at a second precision (digits + 10): the maxima's values must agree
    hi = CriticalSolution(
        eq.c, tau_i, convention=args.convention, digits=args.digits + 10, basis=args.basis
    )
    pairs = [
        (sol.phi_da(da.tau), hi.phi_da(da.tau)),
        (sol.phi_osc(osc.tau), hi.phi_osc(osc.tau)),
        (sol.psi(psi.tau, args.gamma), hi.psi(psi.tau, args.gamma)),
    ]
    discrepancy = max(float(abs(a - b)) / max(1.0, float(abs(b))) for a, b in pairs)
    if not discrepancy <= 10.0 ** (-args.digits):
        raise ArithmeticError(
            f"results at {args.digits} and {args.digits + 10} digits differ by {discrepancy:.3g}"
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
        out["kappa"] = eq.kappa
        out["time_scale"] = eq.time_scale
        out["time_unit"] = eq.time_unit
    for k, v in out.items():
        if isinstance(v, float) and not math.isfinite(v):
            raise ArithmeticError(f"{k} is not finite")
    if args.json:
        print_json(out)
    else:
        for k, v in out.items():
            print(f"{k:>20s}: {v:.12g}" if isinstance(v, float) else f"{k:>20s}: {v}")
    return 0
