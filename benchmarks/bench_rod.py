"""Benchmark of the rod solver (truss._rodcore).

1. A full unloading run: 101 nodes, |μ̇| = 0.1 per t*, μ0 = 0.35, symmetric loading, δα̂ = 0.1,
   Newmark, dt = 0.005 t*, from the inverted state through the snap and one t* beyond
   (goal: <= 0.1 s on one core). Median of repeated runs; the core call alone and the Python
   API (which adds the eigen-analysis for the θ_osc window) are timed side by side.
3. The error-controlled mode: ``run(..., accuracy=0.01)`` at 0.5 per t* with a precursor pulse
   (step doubling from dt = 0.005 t*), its wall time next to the single run at the default dt,
   and the estimate next to the actual error against a run at an eight times smaller step.
2. Speed versus error: θ_max and μ_snap over node count and time step against a converged
   reference (301 nodes, dt = 0.00125 t*), medians of repeated timings.
4. Reachable accuracy (``--targets``): ``run(..., accuracy=1e-2 and 1e-3)`` on the paper's arch
   (α = 0.1, δα̂ = 1e-3, 101 nodes, μ0 = 0.35) at 0.05-1 per t*, both windows, a sudden and a
   ramped start (t_ramp = 1 t*): met, refused (the floor) or not met; the wall time as a ratio
   to the default run (``run`` without ``accuracy``, medians of repeats), the core runs made,
   the step used, the estimate next to the actual error against a run at a quarter of that step.

Run:  PYTHONPATH=. python benchmarks/bench_rod.py [--quick] [--json] [--targets]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import statistics
import time
import warnings

from truss import ParameterError
from truss import _rodcore as rc
from truss.rod import ArchSpec, Protocol, RodWarning, run
from truss.rod import _run as rod_run
from truss.rod._core import make_config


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
    ap.add_argument(
        "--targets", action="store_true", help="only the reachable-accuracy table (section 4)"
    )
    args = ap.parse_args(argv)
    if args.targets:
        return targets_main(args)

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
        "goal_s": 0.1,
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
    pa = ArchSpec(n_nodes=101, dalpha=0.01)
    pp = Protocol(rate=0.5, force=2.0, force_duration=0.5, t_hold=0.8, window="snap")
    t_single, single = _time(lambda: run(pa, pp), rep)
    t_ctrl, ctrl = _time(lambda: run(pa, pp, accuracy=0.01), rep)
    fine = run(pa, dataclasses.replace(pp, dt=ctrl.errors["dt"] / 8))
    controlled = {
        "median_s_single": t_single,
        "median_s_controlled": t_ctrl,
        "dt_used": ctrl.errors["dt"],
        "theta_max": ctrl.theta_max,
        "estimate_theta_max": ctrl.errors["time"]["theta_max"],
        "actual_error_theta_max": abs(ctrl.theta_max - fine.theta_max),
        "actual_error_single": abs(single.theta_max - fine.theta_max),
    }
    out = {
        "full_run": full,
        "controlled": controlled,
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
        f"  median wall time: core {t_core:.3f} s, Python API {t_api:.3f} s (goal <= 0.1 s); "
        f"ratio api/core {t_api / t_core:.2f}"
    )
    c = controlled
    print(
        "error-controlled run (101 nodes, 0.5 per t*, pulse, accuracy 0.01 on theta_max)\n"
        f"  median wall time {c['median_s_controlled']:.3f} s (single run at dt = 0.005 t*: "
        f"{c['median_s_single']:.3f} s); dt used {c['dt_used']:g} t*\n"
        f"  theta_max error: estimate {c['estimate_theta_max']:.2e}, actual "
        f"{c['actual_error_theta_max']:.2e} (single run: {c['actual_error_single']:.2e})"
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


#: Section 4: the paper's arch and the cases.
PAPER_ARCH = dict(alpha=0.1, dalpha=1e-3)
TARGET_RATES = (0.05, 0.1, 0.25, 0.5, 1.0)
TARGETS = (1e-2, 1e-3)
STARTS = {"sudden": {}, "ramped": {"t_ramp": 1.0}}


class _CountRuns:
    """Counts the core runs of :func:`truss.rod.run` and their steps (wraps
    ``truss.rod._run._run_once``)."""

    def __init__(self):
        self.n = 0
        self.steps = 0
        self._orig = rod_run._run_once

    def __enter__(self):
        def counted(*a, **k):
            res = self._orig(*a, **k)
            self.n += 1
            self.steps += res.stats["steps"]
            return res

        rod_run._run_once = counted
        return self

    def __exit__(self, *exc):
        rod_run._run_once = self._orig


def _controlled(arch, proto, target, rep):
    """(median wall s, (runs, steps), result or None, refusal text or None) of
    run(accuracy=target)."""
    walls, res, why, runs = [], None, None, (0, 0)
    for _ in range(rep):
        with _CountRuns() as c:
            t0 = time.perf_counter()
            try:
                res = run(arch, proto, accuracy=target)
            except ParameterError as exc:
                why = str(exc)
            walls.append(time.perf_counter() - t0)
        runs = (c.n, c.steps)
    return statistics.median(walls), runs, res, why


def target_row(arch, proto, target, rep, default):
    """One row of section 4 (``default``: median wall s and steps of the default run)."""
    wall, (runs, steps), res, why = _controlled(arch, proto, target, rep)
    row = {
        "target": target,
        "ratio": wall / default[0],
        "steps_ratio": steps / default[1],
        "runs": runs,
        "wall_s": wall,
    }
    if why is not None:
        floor = float(re.search(r"below the floor ([0-9.e+-]+)", why).group(1))
        return {**row, "outcome": "refused", "floor": floor}
    e = res.errors
    fine = run(arch, dataclasses.replace(res.protocol, dt=e["dt"] / 4))
    return {
        **row,
        "outcome": "met" if e["met"] else "not met",
        "dt": e["dt"],
        "estimate_rel": e["time"]["theta_max"] / res.theta_max,
        "actual_rel": abs(res.theta_max - fine.theta_max) / res.theta_max,
        "bounded": abs(res.theta_max - fine.theta_max) <= e["time"]["theta_max"],
    }


def targets_table(rep):
    """Section 4: every rate, window, start and target on the paper's arch."""
    arch = ArchSpec(**PAPER_ARCH)
    rows = []
    for window in ("through-snap", "snap"):
        for start, kw in STARTS.items():
            for rate in TARGET_RATES:
                proto = Protocol(rate=rate, window=window, **kw)
                t_default, res = _time(lambda p=proto: run(arch, p), rep)
                default = (t_default, res.stats["steps"])
                for target in TARGETS:
                    row = target_row(arch, proto, target, rep, default)
                    rows.append(
                        {"window": window, "start": start, "rate": rate, "default_s": t_default}
                        | row
                    )
    return rows


def targets_main(args) -> int:
    with warnings.catch_warnings():  # 1 per t* snaps past mu = 0 (warned, not the point here)
        warnings.simplefilter("ignore", RodWarning)
        rows = targets_table(1 if args.quick else 3)
    if args.json:
        print(json.dumps({"targets": rows}, indent=2))
        return 0
    print(
        "reachable accuracy on the paper's arch (alpha 0.1, dalpha 1e-3, 101 nodes, mu0 0.35, "
        "dt 0.005 t*); cost = wall time / the default run's (medians), steps = time steps / "
        "the default run's; wall in s; estimate and actual error relative to theta_max"
    )
    print(
        f"{'window':>12} {'start':>6} {'rate':>5} {'target':>6} {'outcome':>8} {'cost':>5} "
        f"{'steps':>5} {'wall':>5} {'runs':>4} {'dt':>9} {'estimate':>9} {'actual':>9}  floor"
    )
    for r in rows:
        tail = (
            f"{'':>9} {'':>9} {'':>9}  {r['floor']:.2g}"
            if r["outcome"] == "refused"
            else f"{r['dt']:>9g} {r['estimate_rel']:>9.2e} {r['actual_rel']:>9.2e}"
            + ("" if r["bounded"] else "  NOT BOUNDED")
        )
        print(
            f"{r['window']:>12} {r['start']:>6} {r['rate']:>5g} {r['target']:>6g} "
            f"{r['outcome']:>8} {r['ratio']:>5.2f} {r['steps_ratio']:>5.2f} {r['wall_s']:>5.2f} "
            f"{r['runs']:>4} {tail}"
        )
    worst = max(r["ratio"] for r in rows)
    worst_steps = max(r["steps_ratio"] for r in rows)
    slowest_refusal = max((r["wall_s"] for r in rows if r["outcome"] == "refused"), default=0)
    print(
        f"largest cost ratio {worst:.2f} (steps {worst_steps:.2f}); slowest refusal "
        f"{slowest_refusal:.2f} s; every estimate bounded: "
        f"{all(r.get('bounded', True) for r in rows)}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
