"""``vmtruss simulate``: one unloading experiment of the truss."""

from __future__ import annotations

import sys

from ..dynamics import phase_envelope, simulate
from . import print_json
from ._args import UserError, add_experiment_file, add_json, in_range, nonnegative
from ._options import add_experiment_options, experiment_from_args

#: The help of ``--time-unit`` of the commands that run experiments.
TIME_UNIT_HELP = "unit of --rate, --t-ramp and output times (default {default})"


def register(subparsers) -> None:
    """Add the ``simulate`` sub-command."""
    p = subparsers.add_parser(
        "simulate",
        help="integrate one unloading experiment (max |psi_A|, amplification, growth, t_snap)",
        description="Unload the truss from its inverted state at --mu0 at the rate --rate and "
        "report the snap instant and max |psi_A| over the window. Rates and times are in units "
        "of --time-unit: 't_osc' (the paper's time t~ = t^/t_osc, default) or 'natural' "
        "(t^ = alpha sqrt(k/m) t).",
    )
    add_experiment_options(
        p,
        notes={"psi_a0": "exclusive with --gamma"},
        overrides={"time_unit": {"help": TIME_UNIT_HELP}},
    )
    p.add_argument(
        "--gamma",
        type=nonnegative("--gamma"),
        default=None,
        help="precursor amplitude relative to the imperfection, psi_A^0 = gamma dalpha",
    )
    p.add_argument(
        "--nphase",
        type=in_range("--nphase", 0, 4096),
        default=0,
        help="if > 0: also the phase envelope over this many phases (default 0: none)",
    )
    add_experiment_file(p)
    add_json(p)
    p.set_defaults(func=_main)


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
    """Run the experiment (and the phase envelope) and print the result."""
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
