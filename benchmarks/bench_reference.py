"""Reference path (SciPy solve_ivp DOP853 + generated rhs): time per trajectory and accuracy.

For each model level and tolerance, one unloading experiment (rate 0.08 per t_osc, δα̂ = 1e-3,
ψ_A⁰ = 1e-3, phase 0.7, "rest" start, "through-snap" window) is timed (median of repeats) and
its max|ψ_A| compared with a converged run (rtol 1e-13) of the same model; where the compiled
path has the model, it is timed in the same run and the ratio reported. Also times
:func:`truss.dynamics.critical_rate` (the whole root finding).

Run: ``PYTHONPATH=. python benchmarks/bench_reference.py [--quick] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)

    from truss.dynamics import available_models, critical_rate, simulate

    fast_models = set(available_models())

    rep = 3 if args.quick else 7
    cases = [("linear", None), ("quartic", None), ("exact", 0.05)]
    rows = []
    for model, alpha in cases:
        # one run per timing: the error estimate (a second, tighter run) is timed separately
        kw = dict(
            dalpha=1e-3, psi_a0=1e-3, phase=0.7, model=model, alpha=alpha, error_estimate=False
        )
        conv = simulate(0.08, rtol=1e-13, atol=1e-16, **kw).max_abs_psi_a
        for rtol in (1e-6, 1e-8, 1e-10):
            atol = 1e-3 * rtol
            res = simulate(0.08, rtol=rtol, atol=atol, **kw)
            t_ref = _median_time(
                lambda rtol=rtol, atol=atol, kw=kw: simulate(0.08, rtol=rtol, atol=atol, **kw),
                rep,
            )
            row = {
                "model": model,
                "alpha": alpha,
                "rtol": rtol,
                "steps": len(res.t) - 1,
                "ref_ms": t_ref * 1e3,
                "ref_rel_err": abs(res.max_abs_psi_a - conv) / conv,
                "fast_ms": None,
                "ratio": None,
            }
            if model in fast_models:
                t_fast = _median_time(
                    lambda rtol=rtol, atol=atol, kw=kw: simulate(
                        0.08, rtol=rtol, atol=atol, method="fast", **kw
                    ),
                    5 * rep,
                )
                row["fast_ms"] = t_fast * 1e3
                row["ratio"] = t_ref / t_fast
            rows.append(row)
    # the critical rate: scan of min f, polished roots and the error estimates (refinement)
    t_crit = {
        p: _median_time(lambda p=p: critical_rate(protocol=p), max(1, rep // 2))
        for p in ("adiabatic", "slow-manifold", "rest")
    }
    if args.json:
        print(json.dumps({"trajectories": rows, "critical_rate_s": t_crit}, indent=2))
        return 0
    print("reference path (solve_ivp DOP853), median of repeats; fast = simulate(method='fast')")
    print(
        f"{'model':8s} {'alpha':>6s} {'rtol':>7s} {'steps':>6s} {'ref ms':>8s} "
        f"{'rel err':>9s} {'fast ms':>8s} {'ref/fast':>9s}"
    )
    for r in rows:
        a = "-" if r["alpha"] is None else f"{r['alpha']:g}"
        f = "-" if r["fast_ms"] is None else f"{r['fast_ms']:.3f}"
        q = "-" if r["ratio"] is None else f"{r['ratio']:.0f}"
        print(
            f"{r['model']:8s} {a:>6s} {r['rtol']:7.0e} {r['steps']:6d} {r['ref_ms']:8.2f} "
            f"{r['ref_rel_err']:9.1e} {f:>8s} {q:>9s}"
        )
    for p, t in t_crit.items():
        print(f"critical_rate(protocol={p!r}) (rtol 1e-12, with error estimates): {t:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
