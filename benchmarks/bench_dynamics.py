"""Speed versus error of the two integration paths of an unloading experiment.

Both paths integrate the same experiment (linear model, "rest" protocol, μ0 = 0.35,
δα̂ = 1e-3, ψ_A⁰ = 1e-3, phase 0.7 rad, rate 0.05 per t_osc by default, window "through-snap")
with DOP853 at rtol 1e-6 … 1e-12 (atol = 1e-3 rtol):

* reference: SciPy ``solve_ivp`` with the generated Python right-hand side
  (:func:`truss.dynamics._reference.integrate` + ``max_abs_on``), initial state precomputed;
* compiled: ``truss._odecore.run`` (the C++ core) and :func:`truss.dynamics.run_fast` on the
  experiment (its core arguments built once per experiment), same initial state.

The error is that of ``max|ψ_A|`` against a converged value (compiled path at rtol 1e-13,
atol 1e-16, cross-checked against the reference path at the same tolerance). Times are medians
over repeats, all measured in this run, so the ratios are side by side. Finally, a sweep of
10,000 (rate × phase) experiments on the compiled path, on ``--threads`` threads: the batch core
alone (arguments and initial states precomputed by ``truss.dynamics._fast.batch_arguments``)
and the whole :func:`truss.sweeps.sweep` (initial states, dataset).

Run: ``PYTHONPATH=. python benchmarks/bench_dynamics.py [--json] [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np


def _median_time(fn, repeats: int, inner: int = 1) -> float:
    """Median over ``repeats`` of the mean time of ``inner`` calls (seconds per call)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - t0) / inner)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--rate",
        type=float,
        default=0.05,
        help="rate per t_osc (default 0.05: max|psi_A| at an interior extremum)",
    )
    parser.add_argument("--threads", type=int, default=2, help="threads of the sweep (2)")
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)

    from truss import _odecore
    from truss.dynamics import Experiment, run_fast
    from truss.dynamics._fast import batch_arguments, run_batch
    from truss.dynamics._protocols import window_end
    from truss.dynamics._reference import integrate, max_abs_on
    from truss.sweeps import phase_grid, sweep

    rep_ref = 3 if args.quick else 7
    rep_fast = 5 if args.quick else 15
    exp = Experiment(rate=args.rate, mu0=0.35, dalpha=1e-3, psi_a0=1e-3, phase=0.7)
    y0 = np.asarray(exp.y0, dtype=float)
    params = np.asarray(exp.params(exp.mu0), dtype=float)
    b1, b2, b3 = (exp.coefficients[k] for k in ("b1", "b2", "b3"))
    t_stop = (exp.mu0 + 1.0) / exp.rate_natural

    def ref(rtol, atol):
        traj = integrate(exp.replace(rtol=rtol, atol=atol), y0)
        t1 = window_end("through-snap", traj.t_snap, exp.t_osc)
        return max_abs_on(traj, 1, 0.0, t1)[0], len(traj.ts) - 1

    def core(rtol, atol):
        return _odecore.run(
            "linear",
            y0,
            params,
            mu0=exp.mu0,
            rate=exp.rate_natural,
            t_end=t_stop,
            window="through-snap",
            t_after=exp.t_osc,
            rtol=rtol,
            atol=atol,
            b1=b1,
            b2=b2,
            b3=b3,
        )

    v_conv = core(1e-13, 1e-16)["max_abs_psi_a"]
    v_conv_ref = ref(1e-13, 1e-16)[0]
    rows = []
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        atol = 1e-3 * rtol
        v_ref, nstep_ref = ref(rtol, atol)
        r = core(rtol, atol)
        t_ref = _median_time(lambda rtol=rtol, atol=atol: ref(rtol, atol), rep_ref)
        t_core = _median_time(lambda rtol=rtol, atol=atol: core(rtol, atol), rep_fast, 200)
        e = exp.replace(window="through-snap", rtol=rtol, atol=atol)
        t_wrap = _median_time(lambda e=e: run_fast(e), rep_fast, 50)
        rows.append(
            {
                "rtol": rtol,
                "atol": atol,
                "ref_rel_err": abs(v_ref - v_conv) / v_conv,
                "ref_steps": nstep_ref,
                "ref_ms": t_ref * 1e3,
                "fast_rel_err": abs(r["max_abs_psi_a"] - v_conv) / v_conv,
                "fast_steps": int(r["nstep"]),
                "fast_nfev": int(r["nfev"]),
                "core_us": t_core * 1e6,
                "run_fast_us": t_wrap * 1e6,
                "speedup_core": t_ref / t_core,
            }
        )

    # 10,000 (rate x phase) runs, rtol 1e-8.
    rates = np.geomspace(0.05, 3.0, 100)
    phases = phase_grid(100)
    exp_s = Experiment(rate=1.0, mu0=0.35, dalpha=1e-3, psi_a0=1e-3, rtol=1e-8, atol=1e-11)
    cases = batch_arguments(
        exp_s, rate=np.repeat(rates, phases.size), phase=np.tile(phases, rates.size)
    )

    def batch(n_threads):
        return run_batch(cases, n_threads=n_threads)

    res1 = batch(1)
    res2 = batch(args.threads)
    identical = all(np.array_equal(res1[k], res2[k]) for k in res1)
    rep_s = 3 if args.quick else 7
    t_b1 = _median_time(lambda: batch(1), rep_s)
    t_bn = _median_time(lambda: batch(args.threads), rep_s)
    t_sw = _median_time(
        lambda: sweep(
            rates,
            phase=phases,
            dalpha=1e-3,
            gamma=1.0,
            rtol=1e-8,
            atol=1e-11,
            window="through-snap",
            error_estimate=False,
            n_workers=args.threads,
            progress=False,
        ),
        rep_s,
    )
    sweep_info = {
        "n_runs": cases.n,
        "rtol": 1e-8,
        "threads": args.threads,
        "batch_1_thread_s": t_b1,
        "batch_threads_s": t_bn,
        "thread_speedup": t_b1 / t_bn,
        "sweep_end_to_end_s": t_sw,
        "per_run_us_threads": t_bn / cases.n * 1e6,
        "mean_steps": float(np.mean(res1["nstep"])),
        "threads_bitwise_identical": identical,
    }
    out = {
        "case": {
            "model": "linear",
            "protocol": "rest",
            "mu0": 0.35,
            "dalpha": 1e-3,
            "psi_a0": 1e-3,
            "phase": 0.7,
            "rate_per_t_osc": args.rate,
            "window": "through-snap",
        },
        "converged_max_abs_psi_a": v_conv,
        "converged_reference_minus_fast": v_conv_ref - v_conv,
        "rows": rows,
        "sweep": sweep_info,
    }
    if args.json:
        json.dump(out, sys.stdout, indent=2)
        print()
        return 0
    print(
        f"max|psi_A| converged (compiled, rtol 1e-13): {v_conv:.15g}; "
        f"reference - compiled at rtol 1e-13: {v_conv_ref - v_conv:.2e}"
    )
    hdr = (
        f"{'rtol':>7} | {'ref err':>9} {'steps':>5} {'ref ms':>7} | {'fast err':>9} "
        f"{'steps':>5} {'nfev':>5} {'core us':>8} {'api us':>8} | {'speedup':>7}"
    )
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        print(
            f"{r['rtol']:7.0e} | {r['ref_rel_err']:9.2e} {r['ref_steps']:5d} "
            f"{r['ref_ms']:7.2f} | {r['fast_rel_err']:9.2e} {r['fast_steps']:5d} "
            f"{r['fast_nfev']:5d} {r['core_us']:8.1f} {r['run_fast_us']:8.1f} | "
            f"{r['speedup_core']:7.0f}"
        )
    s = sweep_info
    print(
        f"\n{s['n_runs']} (rate x phase) runs, rtol {s['rtol']:g}, mean {s['mean_steps']:.1f} "
        f"steps: batch 1 thread {s['batch_1_thread_s'] * 1e3:.1f} ms, {s['threads']} threads "
        f"{s['batch_threads_s'] * 1e3:.1f} ms (x{s['thread_speedup']:.2f}, "
        f"{s['per_run_us_threads']:.2f} us/run, identical: {s['threads_bitwise_identical']}); "
        f"truss.sweeps.sweep end to end {s['sweep_end_to_end_s'] * 1e3:.1f} ms"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
