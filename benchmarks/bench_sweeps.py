"""Benchmark of sweeps at scale: throughput (runs per second) by executor, truss and rod.

1. Truss, compiled batch path: 10⁴ grid points (``--quick``: 2000) of the paper's linear
   model (rest start, first-stroke window, rtol 1e-10, with the error estimate: two
   integrations per point), each executor's default blocks (local: 2048 points on all
   threads; Dask: about four blocks per worker), in memory and into a zarr store.
2. Rod: 16 points (``--quick``: 8) of a 41-node arch (dt = 0.005 t*, window "snap", no error
   estimate), blocks of 2 points.

Each on the local executor with 1 and 2 workers and on a Dask LocalCluster of 2
single-threaded worker processes (started once; its start-up is reported apart and not in the
throughput). Medians over repeats, every configuration measured in the same run, so the
ratios compare like with like; the machine may be shared, which the absolute numbers reflect.

Run:  PYTHONPATH=. python benchmarks/bench_sweeps.py [--quick] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time


def _median_time(fn, repeat):
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), ts


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller grids, fewer repeats")
    ap.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = ap.parse_args(argv)

    import numpy as np

    from truss import rod
    from truss.sweeps import (
        DaskExecutor,
        LocalExecutor,
        phase_grid,
        rod_definition,
        run_sweep,
        truss_definition,
    )

    rep = 2 if args.quick else 3
    n_rate, n_phase = (100, 10) if args.quick else (250, 20)
    truss_def = truss_definition(
        None, np.geomspace(0.02, 2.0, n_rate), phase_grid(n_phase), 1e-3, [0.0, 1.0], None, {}
    )
    n_rod = 8 if args.quick else 16
    rod_def = rod_definition(
        rod.ArchSpec(n_nodes=41),
        rod.Protocol(window="snap"),
        rate=np.geomspace(0.2, 2.0, n_rod // 2),
        dalpha=0.05,
        force=[0.0, 1.0],
        error_estimate=False,
    )

    t0 = time.perf_counter()
    dask = DaskExecutor(None, n_workers=2)
    dask_start = time.perf_counter() - t0
    executors = {
        "local-1": LocalExecutor(1),
        "local-2": LocalExecutor(2),
        "dask-localcluster-2": dask,
    }
    rows = []
    try:
        for model, d, chunk in (("truss", truss_def, None), ("rod", rod_def, 2)):
            for name, ex in executors.items():
                # warm-up: imports, the compiled models and the grid's experiments in each worker
                run_sweep(d, executor=ex, chunk=chunk, progress=False)
                med, ts = _median_time(
                    lambda ex=ex, d=d, chunk=chunk: run_sweep(
                        d, executor=ex, chunk=chunk, progress=False
                    ),
                    rep,
                )
                rows.append(_row(model, name, "memory", d.n_points, med, ts))
            if model == "truss":
                with tempfile.TemporaryDirectory() as tmp:
                    counter = iter(range(100))

                    def into_store(d=d, counter=counter):
                        path = os.path.join(tmp, f"s{next(counter)}.zarr")
                        run_sweep(d, out=path, executor=executors["local-2"], progress=False)

                    med, ts = _median_time(into_store, rep)
                    rows.append(_row(model, "local-2", "zarr store", d.n_points, med, ts))
    finally:
        dask.close()
    out = {
        "rows": rows,
        "ratios": _ratios(rows),
        "dask_cluster_start_s": dask_start,
        "repeats": rep,
        "cpu_count": os.cpu_count(),
        "note": "shared machine: absolute times include other users' load",
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        _print(out)
    return 0


def _row(model, executor, storage, n, med, ts):
    return {
        "model": model,
        "executor": executor,
        "storage": storage,
        "points": n,
        "median_s": med,
        "runs_per_s": n / med,
        "times_s": ts,
    }


def _ratios(rows):
    def t(model, ex, storage="memory"):
        return next(
            r["median_s"]
            for r in rows
            if r["model"] == model and r["executor"] == ex and r["storage"] == storage
        )

    out = {}
    for model in ("truss", "rod"):
        out[f"{model}_speedup_local_2_over_1"] = t(model, "local-1") / t(model, "local-2")
        out[f"{model}_dask2_time_over_local2"] = t(model, "dask-localcluster-2") / t(
            model, "local-2"
        )
        out[f"{model}_dask2_speedup_over_local1"] = t(model, "local-1") / t(
            model, "dask-localcluster-2"
        )
    out["truss_store_time_over_memory"] = t("truss", "local-2", "zarr store") / t(
        "truss", "local-2"
    )
    return out


def _print(out):
    print(f"{'model':6} {'executor':22} {'storage':11} {'points':>7} {'median s':>9} {'runs/s':>9}")
    for r in out["rows"]:
        print(
            f"{r['model']:6} {r['executor']:22} {r['storage']:11} {r['points']:7d} "
            f"{r['median_s']:9.3f} {r['runs_per_s']:9.1f}"
        )
    print(f"Dask LocalCluster start-up: {out['dask_cluster_start_s']:.2f} s (not in the rows)")
    for k, v in out["ratios"].items():
        print(f"  {k}: {v:.2f}")
    print(f"({out['note']}; medians of {out['repeats']} repeats, {out['cpu_count']} cores)")


if __name__ == "__main__":
    raise SystemExit(main())
