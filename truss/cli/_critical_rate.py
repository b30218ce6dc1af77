"""``vmtruss critical-rate``: the critical unloading rate of the perfect truss, kappa and c."""

from __future__ import annotations

import argparse

from ..dynamics import CRITICAL_DEFAULTS, critical_rate
from ..validation import NumberText, ParameterError, as_positive
from . import print_json
from ._args import add_experiment_file, add_json, in_range
from ._options import add_experiment_options, experiment_from_args

#: Experiment fields without a meaning for the critical rate of the perfect truss (the rate is
#: the result; the atol follows --rtol).
NOT_OPTIONS = (
    "rate",
    "dalpha",
    "psi_a0",
    "phase",
    "window",
    "model",
    "alpha",
    "atol",
    "method",
    "error_estimate",
)


def register(subparsers) -> None:
    """Add the ``critical-rate`` sub-command."""
    p = subparsers.add_parser(
        "critical-rate",
        help="critical unloading rate |mu'|_c where min f just touches zero; kappa and c",
        description="Find the rate at which the minimum over the symmetric trajectory of "
        "f = b1 - b2 mu + b3 psi_S^2 just touches zero (root finding, tight tolerances), and "
        "kappa = f''(t*) and c = a0 t_osc / sqrt(kappa). The rate and kappa are reported in "
        "--time-unit: 't_osc' (per t_osc and per t_osc^2, the paper's unit, default) or "
        "'natural' (per natural time t^ = alpha sqrt(k/m) t); both are in the JSON output.",
    )
    add_experiment_options(
        p,
        exclude=NOT_OPTIONS,
        defaults=CRITICAL_DEFAULTS,
        overrides={
            "time_unit": {
                "help": "unit of the reported rate (per t_osc or per natural time), kappa and "
                "t_star (default {default})"
            },
            "rtol": {
                "type": in_range("--rtol", 0, 1e-6, lo_open=True),
                "help": "integrator relative tolerance, in (0, 1e-6] (default {default}; the "
                "absolute tolerance is 1e-2 times it)",
            },
        },
    )
    p.add_argument(
        "--rate-range",
        type=_rate_range,
        default=None,
        metavar="LO,HI",
        help="searched rates, per --time-unit (default 0.01,1 per t_osc): every zero of "
        "min f in it is reported (rate_c_all), rate_c is the lowest",
    )
    add_experiment_file(p)
    add_json(p)
    p.set_defaults(func=_main)


def _rate_range(text: str):
    """``LO,HI`` with 0 < LO < HI."""
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ParameterError(f"--rate-range must be LO,HI (got {text!r})")
        lo, hi = (as_positive("--rate-range", NumberText(p)) for p in parts)
        if not lo < hi:
            raise ParameterError(f"--rate-range must have LO < HI (got {text!r})")
    except ParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return lo, hi


def _main(args) -> int:
    """Find the critical rate and print it."""
    exp = experiment_from_args(args, CRITICAL_DEFAULTS)
    if args.rtol is not None:
        exp = exp.replace(atol=args.rtol * 1e-2)
    cr = critical_rate(exp, rate_range=args.rate_range)
    out = {k: (float(v) if isinstance(v, float) else v) for k, v in cr.summary().items()}
    out["rate_unit"] = "per t_osc" if exp.time_unit == "t_osc" else "per natural time"
    out["experiment"] = cr.experiment.as_dict()
    if args.json:
        print_json(out)
        return 0
    u = exp.time_unit
    t_osc = cr.experiment.t_osc
    print(f"protocol {exp.protocol}, mu0 = {exp.mu0:g}, t_osc = {t_osc:g} natural time units")
    print(
        f"|mu'|_c = {cr.rate:.10g} ± {cr.errors['rate']:.2g} per {u}  ({cr.rate_natural:.10g} "
        f"per natural time, {cr.rate_natural * t_osc:.10g} per t_osc); the lowest zero of min f"
    )
    if len(cr.rate_all) > 1:
        roots = ", ".join(f"{r:.8g}" for r in cr.rate_all)
        grow = ", ".join(f"[{a:.6g}, {b:.6g}]" for a, b in cr.growth_intervals)
        print(f"every zero of min f in {list(cr.search_range)} per {u}: {roots}")
        print(f"psi_A grows (min f < 0) for rates in {grow} (protocol-dependent)")
    print(
        f"kappa   = f''(t*) = {cr.kappa_t_osc:.8g} per t_osc^2 (± {cr.errors['kappa']:.2g} per "
        f"{u}^2) ({cr.kappa_natural:.8g} per natural time^2)"
    )
    print(f"c       = a0 t_osc / sqrt(kappa) = {cr.c:.8g} ± {cr.errors['c']:.2g}")
    print(
        f"t*      = {cr.t_star:.8g} ({u}), mu(t*) = {cr.mu_at_t_star:.8g}, "
        f"psi_S(t*) = {cr.psi_s_at_t_star:.8g}"
    )
    return 0
