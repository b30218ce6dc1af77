"""``vmtruss statics``: critical points, branches and small-oscillation periods of the truss."""

from __future__ import annotations

from .. import statics
from ..validation import ALPHA_MIN, DALPHA_MAX, MU0_MAX
from . import print_json
from ._args import add_json, in_range
from ._options import add_experiment_options

#: Largest clamp angle of the exact truss's continuation (radians).
ALPHA_MAX = 0.5


def register(subparsers) -> None:
    """Add the ``statics`` sub-command."""
    p = subparsers.add_parser(
        "statics",
        help="critical points (mu_c, mu*), imperfect fold and oscillation periods",
        description="Statics of the truss: the asymmetric instability mu_c and the fold mu* of "
        "the perfect reduced model (closed forms in a0..a4, b1..b4, checked by pseudo-arclength "
        "continuation), the fold of the imperfect model for --dalpha, and the small-oscillation "
        "periods of each mode about each state at --mu. Periods are printed in natural time "
        "units (t^ = alpha sqrt(k/m) t) and in units of t_osc.",
    )
    add_experiment_options(p, ("beta", "l0c", "t_osc"), concrete=True)
    p.add_argument(
        "--mu",
        type=in_range("--mu", -MU0_MAX, MU0_MAX),
        default=0.25,
        help=f"end-shortening at which periods are computed, |mu| <= {MU0_MAX:g} (default 0.25)",
    )
    p.add_argument(
        "--dalpha",
        type=in_range("--dalpha", -DALPHA_MAX, DALPHA_MAX),
        default=0.0,
        help="imperfection dalpha = delta alpha / alpha for the imperfect fold and "
        f"the periods, |dalpha| <= {DALPHA_MAX:g} (default 0)",
    )
    p.add_argument(
        "--calibrate",
        action="store_true",
        help="also solve for the (beta, L0C) giving mu_c = 1/4 and mu* = 0.247",
    )
    p.add_argument(
        "--alpha",
        type=in_range("--alpha", ALPHA_MIN, ALPHA_MAX),
        default=None,
        help="also continue the exact finite-alpha truss at this clamp angle (radians, in "
        f"[{ALPHA_MIN:g}, {ALPHA_MAX:g}]) and report its branch point and fold",
    )
    add_json(p)
    p.set_defaults(func=_main)


def _main(args) -> int:
    """Compute the statics and print them."""
    out = _results(args)
    if args.json:
        print_json(out)
        return 0
    _print_text(args, out)
    return 0


def _results(args) -> dict:
    """The JSON-able results of ``vmtruss statics``."""
    truss = {"beta": args.beta, "l0c": args.l0c}
    cp = statics.critical_points(**truss)
    mu_start = max(0.35, cp.mu_star + 0.1)
    mu_min = min(0.2, cp.mu_star - 0.05)
    br = statics.branch(mu_start, mu_min=mu_min, model="quartic", **truss)
    cont = _on_inverted_branch(br.special)
    periods = statics.oscillation_periods(
        args.mu, dalpha=args.dalpha, model="quartic", t_osc=args.t_osc, **truss
    )
    out = {
        "mu_c": cp.mu_c,
        "mu_star": cp.mu_star,
        "loss_of_inverted_state": cp.loss,
        "mu_loss": cp.mu_loss,
        "t_osc": cp.t_osc,
        "t_osc_definition": "period of the symmetric mode of the natural state at mu = 1/4, "
        "natural time units",
        "t_osc_at_mu_c": cp.t_osc_at_mu_c,
        "psi_c": cp.psi_c,
        "psi_star": cp.psi_star,
        "mu_c_continuation": cont.get("branch-point"),
        "mu_star_continuation": cont.get("fold"),
        "beta": args.beta,
        "l0c": args.l0c,
        "coefficients": cp.coefficients,
        "mu": args.mu,
        "dalpha": args.dalpha,
        "periods": periods,
    }
    if args.dalpha != 0:
        out["mu_fold_imperfect"] = float(statics.imperfect_fold(args.dalpha, **truss))
    if args.alpha is not None:
        brx = statics.branch(mu_start, mu_min=mu_min, model="exact", alpha=args.alpha, **truss)
        got = _on_inverted_branch(brx.special)
        out["exact"] = {
            "alpha": args.alpha,
            "mu_c": got.get("branch-point"),
            "mu_star": got.get("fold"),
        }
    if args.calibrate:
        b, lc = statics.truss_for_thresholds(0.25, 0.247, guess=(args.beta, args.l0c))
        out["calibrated"] = {"beta": b, "l0c": lc, "mu_c": 0.25, "mu_star": 0.247}
    return out


def _print_text(args, out: dict) -> None:
    """The text output of ``vmtruss statics``."""
    print(f"beta = {args.beta:g}, L0C = {args.l0c:g}")
    print(
        f"mu_c  = {_f(out['mu_c'], '.10f')}  (psi_c = {_f(out['psi_c'], '.8f')}; continuation "
        f"{_f(out['mu_c_continuation'], '.10f')})"
    )
    print(
        f"mu*   = {out['mu_star']:.10f}  (psi* = {out['psi_star']:.8f}; continuation "
        f"{_f(out['mu_star_continuation'], '.10f')})"
    )
    print(
        f"the inverted state is lost at mu = {out['mu_loss']:.10f} "
        f"({out['loss_of_inverted_state']})"
    )
    print(
        f"t_osc = {out['t_osc']:.6f} natural time units (symmetric mode, natural state, mu = 1/4;"
        f" at mu_c: {_f(out['t_osc_at_mu_c'], '.6f')})"
    )
    if "mu_fold_imperfect" in out:
        print(f"imperfect fold at dalpha = {args.dalpha:g}: mu = {out['mu_fold_imperfect']:.10f}")
    if "exact" in out:
        e = out["exact"]
        print(
            f"exact truss at alpha = {e['alpha']:g} rad: mu_c = {_f(e['mu_c'], '.10f')}, "
            f"mu* = {_f(e['mu_star'], '.10f')} (continuation)"
        )
    if "calibrated" in out:
        print(
            f"(beta, L0C) for mu_c = 1/4, mu* = 0.247: ({out['calibrated']['beta']:.10f}, "
            f"{out['calibrated']['l0c']:.10f})"
        )
    print(f"small-oscillation periods at mu = {args.mu:g} (quartic model):")
    print(f"  {'state':9s} {'mode':14s} {'period (natural)':>17s} {'period (t_osc)':>15s}")
    for r in out["periods"]:
        pn = "unstable" if r["period_natural"] is None else f"{r['period_natural']:.6f}"
        pt = "" if r["period_t_osc"] is None else f"{r['period_t_osc']:.6f}"
        print(f"  {r['state']:9s} {r['mode']:14s} {pn:>17s} {pt:>15s}")


def _f(x, spec: str) -> str:
    """Format a number, or "none" for a quantity that does not exist."""
    return "none" if x is None else format(x, spec)


def _on_inverted_branch(special) -> dict:
    """The first fold and the branch point before it (the inverted branch's special points);
    later ones lie on the saddle branch."""
    out = {}
    for s in special:
        if s.kind == "fold":
            out.setdefault("fold", s.mu)
            break
        out.setdefault(s.kind, s.mu)
    return out
