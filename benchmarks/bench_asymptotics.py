"""Benchmark of the critical-equation closed forms against the ODE routes.

Measures (medians of repeated runs, side by side in the same process):

* one closed-form evaluation of ψ̃(τ) (D basis = Appendix A's parabolic-cylinder functions, and
  the real ₀F₁/₁F₂ basis), at small |τ| and at τ = −τ_i;
* building the solution (coefficients A, B at −τ_i);
* a grid of 1,000 τ values on [−τ_i, 3]: closed form per point (each at its own precision),
  one pass of mpmath's Taylor ODE integrator (``evaluate(method="ode")``, 16 + 10 digits)
  sampled on the grid, SciPy DOP853 (float64, dense output), and the float64 fundamental
  system (:class:`asymptotics.Float64Solution`: its first call, which builds the fundamental
  system for the process, and a cached one), each with its error against the closed form;
* the phase-optimal maximum (one γ) on the closed form at 16 digits and in float64.

Run: ``PYTHONPATH=. python benchmarks/bench_asymptotics.py [--quick] [--json]``.
"""

# ruff: noqa: B023  (the timed closures are called inside the loop iteration that defines them)
from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np


def _median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller τ_i set")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)

    from asymptotics import CriticalSolution, Float64Solution, phase_optimal_max, solve_dop853
    from asymptotics._float64 import fundamental_system

    c = 0.385  # any positive c: the cost does not depend on it
    gamma = 0.5
    repeat = 3 if args.quick else 5
    tau_is = (5.0, 15.0) if args.quick else (5.0, 15.0, 30.0)
    ngrid = 1000
    rows = []
    for digits in (16, 30):
        for tau_i in tau_is:
            for basis in ("d", "real"):
                build = _median_time(
                    lambda: CriticalSolution(c, tau_i, digits=digits, basis=basis), repeat
                )
                sol = CriticalSolution(c, tau_i, digits=digits, basis=basis)
                one_small = _median_time(lambda: sol.psi(1.0, gamma), 5 * repeat)
                one_start = _median_time(lambda: sol.psi(-tau_i, gamma), repeat)
                rows.append(
                    dict(
                        route=f"closed form ({basis})",
                        digits=digits,
                        tau_i=tau_i,
                        build_s=build,
                        eval_tau1_s=one_small,
                        eval_start_s=one_start,
                    )
                )
    grid_rows = []
    for tau_i in tau_is:
        grid = np.linspace(-tau_i, 3.0, ngrid)
        for basis in ("d", "real"):
            sol = CriticalSolution(c, tau_i, digits=16, basis=basis)
            t = _median_time(lambda: sol.evaluate(grid, "psi", gamma=gamma), 1 if tau_i > 10 else 2)
            grid_rows.append(dict(route=f"closed form ({basis}), 16 digits", tau_i=tau_i, grid_s=t))
        sol = CriticalSolution(c, tau_i, digits=16, basis="real")
        y0, dy0 = float(sol.y0) + gamma, float(sol.dy0)

        grid_rows.append(
            dict(
                route="closed-form data + mpmath odefun (26 digits)",
                tau_i=tau_i,
                grid_s=_median_time(
                    lambda: sol.evaluate(grid, "psi", gamma=gamma, method="ode"), 1
                ),
            )
        )

        def ode_f64():
            r = solve_dop853(c, -tau_i, y0, dy0, 3.0, rtol=1e-12, atol=1e-14)
            return r.sol(grid)

        grid_rows.append(
            dict(
                route="SciPy DOP853 rtol 1e-12 (float64)",
                tau_i=tau_i,
                grid_s=_median_time(ode_f64, repeat),
            )
        )
        ref = sol.evaluate(grid[::50], "psi", gamma=gamma)
        err = float(np.max(np.abs(ode_f64()[0][::50] - ref)))
        grid_rows[-1]["max_error_vs_closed_form"] = err

        def float64(first):
            if first:  # a fresh process: the fundamental system is built on the first call
                fundamental_system.cache_clear()
            f = Float64Solution(c, tau_i)
            return f.evaluate(grid, "psi", gamma=gamma)

        for first, label in ((True, "first call"), (False, "cached basis")):
            t = _median_time(lambda: float64(first), repeat)
            grid_rows.append(
                dict(
                    route=f"float64 fundamental system ({label})",
                    tau_i=tau_i,
                    grid_s=t,
                    max_error_vs_closed_form=float(np.max(np.abs(float64(False)[::50] - ref))),
                )
            )
    phase_rows = []
    for method, kw in (("closed-form", {"digits": 16, "basis": "real"}), ("float64", {})):
        t = _median_time(lambda: phase_optimal_max(c, gamma, 4.0, method=method, **kw), 1)
        phase_rows.append(dict(method=method, seconds=t))

    if args.json:
        print(
            json.dumps(
                {"single": rows, "grid_1000": grid_rows, "phase_optimal_max": phase_rows}, indent=2
            )
        )
        return 0
    print("Single evaluations (median seconds)")
    print(
        f"{'route':<20s} {'digits':>6s} {'tau_i':>6s} {'build':>10s} {'psi(1.0)':>10s} "
        f"{'psi(-tau_i)':>12s}"
    )
    for r in rows:
        print(
            f"{r['route']:<20s} {r['digits']:6d} {r['tau_i']:6g} {r['build_s']:10.2e} "
            f"{r['eval_tau1_s']:10.2e} {r['eval_start_s']:12.2e}"
        )
    print(f"\nGrid of {ngrid} tau values on [-tau_i, 3] (median seconds; ratio to DOP853)")
    for tau_i in tau_is:
        base = [g for g in grid_rows if g["tau_i"] == tau_i and "DOP853" in g["route"]][0]
        for g in (g for g in grid_rows if g["tau_i"] == tau_i):
            extra = ""
            if "max_error_vs_closed_form" in g:
                extra = f"  (max error {g['max_error_vs_closed_form']:.1e})"
            print(
                f"tau_i={tau_i:<5g} {g['route']:<36s} {g['grid_s']:10.3e} "
                f"x{g['grid_s'] / base['grid_s']:8.1f}{extra}"
            )
    print("\nPhase-optimal maximum, one gamma (median seconds)")
    for r in phase_rows:
        print(f"{r['method']:<12s} {r['seconds']:10.3e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
