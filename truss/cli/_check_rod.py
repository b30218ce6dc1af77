"""``vmtruss check-rod``: the truss-versus-rod check (matched scenarios side by side)."""

from __future__ import annotations

import argparse

from ..constants import T_STAR
from ..dynamics import Experiment
from . import print_json
from ._args import UserError, add_json, in_range, int_in_range, positive

__all__ = ["register"]


def _rates(text: str):
    """A comma-separated list of rates > 0."""
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--rates must be a comma-separated list of numbers > 0 (got {text!r})"
        ) from None
    if not vals or any(not (v > 0) or v != v or v == float("inf") for v in vals):
        raise argparse.ArgumentTypeError(
            f"--rates must be a comma-separated list of numbers > 0 (got {text!r})"
        )
    return tuple(vals)


def register(subparsers) -> None:
    """Add the ``check-rod`` sub-command."""
    p = subparsers.add_parser(
        "check-rod",
        help="compare the truss with the discrete-elastic-rod arch in matched scenarios",
        description="Run matched scenarios (same alpha, dalpha, mu0, rate per t* = per t_osc, "
        "sudden "
        "symmetric start from rest, matched precursor amplitude) in the rod and in the truss, and "
        "print mu_c, mu*, the snap mu, the amplification against the rate (dalpha = 0), the growth "
        "against the rate (dalpha = 0.001 and 0.1) and theta_max against theta_osc. Then "
        "calibrate the truss to the rod (beta, L0C from the rod's mesh-extrapolated mu_c and mu*, "
        "the time unit from one mode's period, the theta-psi_A map along the branch) and grade "
        "the linear, quartic and exact truss against the rod like for like (snap-stroke window; "
        "rod numbers with their time-step + mesh error). JSON keys calibration and validity.",
    )
    _add_rod_options(p)
    _add_comparison_options(p)
    add_json(p)
    p.set_defaults(func=_main)


def _add_rod_options(p) -> None:
    """The rod of the matched scenarios."""
    p.add_argument(
        "--alpha",
        type=in_range("--alpha", 0, 1.5707963, lo_open=True, hi_open=True),
        default=0.1,
        help="rod clamp angle (rad; default 0.1)",
    )
    p.add_argument(
        "--nodes",
        type=int_in_range("--nodes", 5, 100001),
        default=61,
        help="rod nodes (odd; default 61)",
    )
    p.add_argument(
        "--dt", type=positive("--dt"), default=0.005, help="rod time step (t*; default 0.005)"
    )
    p.add_argument(
        "--rates",
        type=_rates,
        default=(0.05, 0.1, 0.25, 0.5, 1.0),
        help="comma-separated |dmu/dt| per t* (default 0.05,0.1,0.25,0.5,1)",
    )
    p.add_argument(
        "--n-phase",
        type=int_in_range("--n-phase", 1, 64),
        default=6,
        help="precursor phases for the envelopes (default 6)",
    )
    p.add_argument(
        "--force",
        type=positive("--force"),
        default=2.0,
        help="rod precursor body force (B/L^3) for the amplification (default 2)",
    )
    p.add_argument(
        "--t-star",
        type=positive("--t-star"),
        default=T_STAR,
        help=f"rod time unit of the rates, in L^2 sqrt(rhoA/B) (default {T_STAR}, the paper's; "
        "0.0544 is the rod's symmetric natural-state period, the mode t_osc measures)",
    )
    p.add_argument(
        "--window",
        choices=("to-snap", "snap", "through-snap"),
        default="snap",
        help="rod window of theta_max (default snap: up to the first maximum of h after the "
        "snap; the truss uses through-snap unless to-snap is chosen)",
    )


def _add_comparison_options(p) -> None:
    """The truss and the calibrated comparison."""
    p.add_argument(
        "--model",
        choices=("linear", "quartic"),
        default="linear",
        help="truss model (default linear)",
    )
    p.add_argument(
        "--time-unit-mode",
        choices=("antisymmetric", "symmetric"),
        default="antisymmetric",
        help="calibrated comparison: the mode of the natural state at mu = 1/4 whose period is "
        "the common time unit of both models (default antisymmetric, the rod's t*)",
    )
    p.add_argument(
        "--validity-rates",
        type=_rates,
        default=(0.1, 0.5),
        help="rates of the calibrated validity map, per period of that mode (default 0.1,0.5)",
    )


def _fmt(v):
    """A number in four digits, or "-"."""
    return "-" if v is None else f"{v:.4g}"


def _main(args) -> int:
    """Run the matched scenarios and the calibrated comparison, and print them."""
    from ..rod import RodSolverError, compare_with_truss  # lazy: loads mpmath, only when run

    try:
        out = compare_with_truss(
            Experiment(model=args.model),
            alpha=args.alpha,
            n_nodes=args.nodes,
            dt=args.dt,
            rates=args.rates,
            n_phase=args.n_phase,
            force=args.force,
            t_star=args.t_star,
            window=args.window,
            time_unit_mode=args.time_unit_mode,
            validity_rates=args.validity_rates,
        )
    except RodSolverError as exc:
        raise UserError(str(exc)) from None
    if args.json:
        print_json(out)
        return 0
    st = out["statics"]
    print("statics          mu_c      mu*")
    for k in ("rod", "truss", "shallow_closed_form"):
        if k in st:
            print(f"  {k:14s} {st[k]['mu_c']:.5f}  {st[k]['mu_star']:.5f}")
    m = out["mapping"]["at_mu0"]
    print(
        f"theta_rod ~ c alpha psi_A with c = {_fmt(m['c'])} (at mu0), "
        f"{_fmt(out['mapping']['at_mu_0.27']['c'])} (at mu = 0.27)"
    )
    print("amplification (dalpha = 0)\n  rate    A_rod     A_truss   mu_snap_rod  mu_snap_truss")
    for r in out["amplification_vs_rate"]:
        print(
            f"  {r['rate']:<6g}  {_fmt(r['rod_amplification']):9s} "
            f"{_fmt(r.get('truss_amplification')):9s} "
            f"{_fmt(r['rod_mu_snap']):12s} {_fmt(r.get('truss_mu_snap'))}"
        )
    for k, rows in out["growth_vs_rate"].items():
        print(
            f"growth (dalpha = {k})\n"
            "  rate    G_rod     G_truss   c*G_truss  mu_snap_rod  mu_snap_truss"
        )
        for r in rows:
            print(
                f"  {r['rate']:<6g}  {_fmt(r['rod_growth']):9s} {_fmt(r.get('truss_growth')):9s} "
                f"{_fmt(r.get('truss_growth_mapped')):10s} {_fmt(r['rod_mu_snap']):12s} "
                f"{_fmt(r.get('truss_mu_snap'))}"
            )
    t = out["theta_max_vs_theta_osc"]
    print(
        f"theta_max vs theta_osc (dalpha = {t['dalpha']:g}, rate = {t['rate']:g})\n"
        "  F       theta_osc  gamma     theta_max_rod  theta_max_truss(mapped)"
    )
    for r in t["rows"]:
        print(
            f"  {r['force']:<6g}  {_fmt(r['rod_theta_osc']):10s} {_fmt(r['rod_gamma']):9s} "
            f"{_fmt(r['rod_theta_max']):14s} {_fmt(r.get('truss_theta_max_mapped'))}"
        )
    _print_calibrated(out)
    return 0


def _print_calibrated(out) -> None:
    """The calibration and the validity rows."""
    c = out["calibration"]
    print(
        f"calibrated truss (rod mesh {c['nodes'][0]}/{c['nodes'][1]} nodes, Richardson): "
        f"beta = {c['beta']:.5g} ± {c['beta_error']:.2g}, L0C = {c['l0c']:.5g} ± "
        f"{c['l0c_error']:.2g}; time unit = {c['time_unit_mode']} period (rod "
        f"{c['t_unit']:.5g} L^2 sqrt(rhoA/B), truss {c['t_osc']:.5g}); theta = c(mu) alpha psi_A "
        f"with c varying by {100 * c['map']['spread']:.0f} % along the branch"
    )
    print(
        "validity (snap stroke; rel_diff = (truss - rod)/|rod|)\n"
        "  rate    dalpha  gamma  model    quantity       rod (± err)            truss      "
        "rel_diff  grade"
    )
    for r in out["validity"]:
        rod = f"{_fmt(r['rod'])} ± {_fmt(r['rod_error'])}"
        print(
            f"  {r['rate']:<6g}  {r['dalpha']:<6g}  {r['gamma']:<5g}  {r['model']:8s} "
            f"{r['quantity']:14s} {rod:22s} {_fmt(r['truss']):10s} {_fmt(r['rel_diff']):9s} "
            f"{r['grade']}"
        )
