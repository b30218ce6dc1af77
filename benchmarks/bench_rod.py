"""Benchmark of the rod solver (truss._rodcore).

1. A full unloading run: 101 nodes, |μ̇| = 0.1 per t*, μ0 = 0.35, symmetric loading, δα̂ = 0.1,
   Newmark, dt = 0.005 t*, from the inverted state through the snap and one t* beyond
   (goal: <= 0.5 s on one core). Median of repeated runs; the core call alone and the Python
   API (which adds the eigen-analysis for the θ_osc window) are timed side by side.
2. Speed versus error: θ_max and μ_snap over node count and time step against a converged
   reference (301 nodes, dt = 0.00125 t*), medians of repeated timings.

Run:  PYTHONPATH=. python benchmarks/bench_rod.py [--quick] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time


def _time(fn, repeat):
    ts = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and a smaller table")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from truss import _rodcore as rc
    from truss.rod import ArchSpec, Protocol, run
    from truss.rod._core import make_config

    rep = 3 if args.quick else 7
    arch = ArchSpec(n_nodes=101, dalpha=0.1)
    proto = Protocol(mu0=0.35, rate=0.1, dt=0.005)
    cfg = make_config(arch, proto, t_end=10.0, t_after_snap=0.108)
    t_core, raw = _time(lambda: rc.run_arch(cfg), rep)
    t_api, res = _time(lambda: run(arch, proto), rep)
    full = {
        "nodes": 101,
        "rate": 0.1,
        "dt": 0.005,
        "steps": int(raw["steps"]),
        "newton_per_step": raw["newton_iterations"] / raw["steps"],
        "rejected": int(raw["rejected"]),
        "median_s_core": t_core,
        "median_s_api": t_api,
        "goal_s": 0.5,
        "theta_max": res.theta_max,
        "mu_snap": res.mu_snap,
    }

    ref_arch = ArchSpec(n_nodes=301, dalpha=0.1)
    ref = run(ref_arch, Protocol(mu0=0.35, rate=0.1, dt=0.00125))
    nodes = (31, 61, 101) if args.quick else (31, 61, 101, 201)
    dts = (0.02, 0.01, 0.005) if args.quick else (0.02, 0.01, 0.005, 0.0025)
    table = []
    for n in nodes:
        for dt in dts:
            a = ArchSpec(n_nodes=n, dalpha=0.1)
            p = Protocol(mu0=0.35, rate=0.1, dt=dt)
            t, r = _time(lambda a=a, p=p: run(a, p), 3 if args.quick else 5)
            table.append(
                {
                    "nodes": n,
                    "dt": dt,
                    "median_s": t,
                    "rel_err_theta_max": abs(r.theta_max - ref.theta_max) / ref.theta_max,
                    "abs_err_mu_snap": abs(r.mu_snap - ref.mu_snap),
                }
            )
    out = {
        "full_run": full,
        "reference": {
            "nodes": 301,
            "dt": 0.00125,
            "theta_max": ref.theta_max,
            "mu_snap": ref.mu_snap,
        },
        "table": table,
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(
        "full unloading run (101 nodes, |mu'| = 0.1 per t*, mu0 = 0.35 -> through snap, "
        "dt = 0.005 t*)"
    )
    print(
        f"  steps {full['steps']}, Newton/step {full['newton_per_step']:.2f}, "
        f"rejected {full['rejected']}"
    )
    print(
        f"  median wall time: core {t_core:.3f} s, Python API {t_api:.3f} s (goal <= 0.5 s); "
        f"ratio api/core {t_api / t_core:.2f}"
    )
    print(
        f"reference: 301 nodes, dt = 0.00125 t*: theta_max = {ref.theta_max:.6g}, "
        f"mu_snap = {ref.mu_snap:.6g}"
    )
    print(
        f"{'nodes':>6} {'dt(t*)':>8} {'median s':>9} {'rel err theta_max':>18} {'err mu_snap':>12}"
    )
    for row in table:
        print(
            f"{row['nodes']:>6} {row['dt']:>8g} {row['median_s']:>9.3f} "
            f"{row['rel_err_theta_max']:>18.2e} {row['abs_err_mu_snap']:>12.2e}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
