"""``vmtruss simulate``: one unloading experiment of the truss."""

from __future__ import annotations

from ..validation import DALPHA_MAX, PSI_A0_MAX
from . import print_json
from ._args import (
    add_experiment_file,
    add_model_options,
    add_start_options,
    add_time_unit,
    add_tolerances,
    add_truss_parameters,
    experiment_from_args,
    finite,
    in_range,
    nonnegative,
    positive,
)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate",
        help="integrate one unloading experiment (max |psi_A|, amplification, growth, t_snap)",
        description="Unload the truss from its inverted state at --mu0 at the rate --rate and "
        "report the snap instant and max |psi_A| over the window. Rates and times are in units "
        "of --time-unit: 't_osc' (the paper's time t~ = t^/t_osc, default) or 'natural' "
        "(t^ = alpha sqrt(k/m) t).",
    )
    p.add_argument(
        "--rate",
        type=positive("--rate"),
        default=None,
        help="unloading rate |dmu/dt| > 0, per --time-unit (per t_osc by default); required "
        "unless --experiment gives it",
    )
    p.add_argument(
        "--dalpha",
        type=in_range("--dalpha", -DALPHA_MAX, DALPHA_MAX),
        default=None,
        help=f"imperfection dalpha = delta alpha / alpha, |dalpha| <= {DALPHA_MAX:g} (default 0)",
    )
    p.add_argument(
        "--psi-a0",
        type=in_range("--psi-a0", 0.0, PSI_A0_MAX),
        default=None,
        help=f"precursor amplitude psi_A^0 in [0, {PSI_A0_MAX:g}] (default 0; exclusive with "
        "--gamma)",
    )
    p.add_argument(
        "--gamma",
        type=nonnegative("--gamma"),
        default=None,
        help="precursor amplitude relative to the imperfection, psi_A^0 = gamma dalpha",
    )
    p.add_argument(
        "--phase",
        type=finite("--phase"),
        default=None,
        help="precursor phase in radians (default 0)",
    )
    p.add_argument(
        "--nphase",
        type=in_range("--nphase", 0, 4096),
        default=0,
        help="if > 0: also the phase envelope over this many phases",
    )
    add_start_options(p)
    add_model_options(p)
    add_truss_parameters(p)
    add_time_unit(p, "--rate, --t-ramp and output times")
    add_tolerances(p)
    p.add_argument(
        "--method",
        choices=("reference", "fast"),
        default=None,
        help="SciPy reference path or the compiled fast path (default reference)",
    )
    add_no_error_estimate(p)
    add_experiment_file(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_main)


def add_no_error_estimate(p) -> None:
    """``--no-error-estimate``: skip the second run at tenfold tighter tolerances."""
    p.add_argument(
        "--no-error-estimate",
        dest="error_estimate",
        action="store_const",
        const=False,
        default=None,
        help="do not estimate the integration errors (by default every value comes with "
        "<name>_error = 2 |value(tol) - value(tol/100)| from a second run at hundredfold "
        "tighter tolerances)",
    )


def window_end_warning(what: str, window: str) -> str:
    """The one-line warning of a maximum on the window's end (printed on stderr)."""
    return (
        f"warning: {what} lies on the end of the {window} window: |psi_A| was still growing "
        "when the window closed, so the value measures the window, not the physics "
        "(try a longer --window)"
    )


def _pm(res, key: str) -> str:
    err = res.errors.get(key)
    return "" if err is None else f" +- {err:.2g}"


def _main(args) -> int:
    import sys

    from ..dynamics import phase_envelope, simulate
    from ._args import UserError

    if args.psi_a0 is not None and args.gamma is not None:
        raise UserError("give --psi-a0 or --gamma, not both")
    exp = experiment_from_args(args)
    if args.gamma is not None:
        if exp.dalpha == 0:
            raise UserError("--gamma needs a nonzero --dalpha (psi_A^0 = gamma * dalpha)")
        exp = exp.replace(psi_a0=args.gamma * abs(exp.dalpha))
    if exp.rate is None:
        raise UserError("--rate is required (a finite number > 0 per --time-unit)")
    res = simulate(exp)
    out = res.summary()
    out["gamma"] = exp.psi_a0 / exp.dalpha if exp.dalpha else None
    if args.nphase:
        env = phase_envelope(exp, nphase=int(args.nphase))
        out["phase_envelope"] = {
            "max_abs_psi_a": env.envelope,
            "best_phase": env.best_phase,
            "amplification": env.amplification,
            "growth": env.growth,
            "nphase": int(args.nphase),
        }
    out["experiment"] = exp.as_dict()
    if res.at_window_end:
        what = f"max|psi_A| (at t = {res.t_max:.6g} {exp.time_unit})"
        print(window_end_warning(what, out["window_name"]), file=sys.stderr)
    if args.json:
        print_json(out)
        return 0
    u = exp.time_unit
    print(
        f"model {exp.model}, protocol {exp.protocol}, rate {exp.rate:g} per {u} "
        f"({exp.rate_natural:.6g} per natural time), mu0 = {exp.mu0:g}"
    )
    print(
        f"t_snap      = {res.t_snap:.10g}{_pm(res, 't_snap')} ({u})   "
        f"mu_snap = {res.mu_snap:.10g}{_pm(res, 'mu_snap')}"
    )
    print(
        f"max|psi_A|  = {res.max_abs_psi_a:.10g}{_pm(res, 'max_abs_psi_a')} at t = "
        f"{res.t_max:.10g}{_pm(res, 't_max')} ({u}), window {out['window_name']} "
        f"[{res.window[0]:g}, {res.window[1]:.6g}]{' (its end)' if res.at_window_end else ''}"
    )
    if res.amplification is not None:
        print(
            f"amplification A = max|psi_A|/psi_A^0 = {res.amplification:.10g}"
            f"{_pm(res, 'amplification')}"
        )
    if res.growth is not None:
        print(f"growth G = max|psi_A|/dalpha = {res.growth:.10g}{_pm(res, 'growth')}")
    if res.errors:
        print("(+- : estimated integration error, 2 |value(tol) - value(tol/100)|)")
    if "phase_envelope" in out:
        e = out["phase_envelope"]
        print(
            f"phase envelope ({e['nphase']} phases): max|psi_A| = {e['max_abs_psi_a']:.10g} "
            f"at phase {e['best_phase']:.6f} rad"
        )
    return 0
