"""Cold symbolic derivation versus cached load of ``truss.symbolic.derive``.

Each measurement runs in a fresh Python subprocess (so nothing is memoised in memory):
"cold" with an empty temporary cache directory, "cached" with the directory the cold run
filled. Reported: the median over repeats of the time spent in ``derive`` for both models
("reduced" then "exact"), and of the whole subprocess (interpreter + imports + derive), with
the cold/cached ratios measured in the same run.

Usage: ``PYTHONPATH=. python benchmarks/bench_derivation.py [--repeats N] [--json]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHILD = """
import json, time
t0 = time.perf_counter()
from truss.symbolic import derive
t1 = time.perf_counter()
r = derive("reduced")
e = derive("exact")
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "derive": t2 - t1, "sources": [r.source, e.source]}))
"""


def _run(cache_dir: Path) -> dict:
    env = dict(os.environ, VMTRUSS_CACHE_DIR=str(cache_dir))
    root = Path(__file__).resolve().parent.parent
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(root), env.get("PYTHONPATH", "")]))
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, check=True, capture_output=True, text=True
    ).stdout
    wall = time.perf_counter() - t0
    data = json.loads(out.strip().splitlines()[-1])
    data["wall"] = wall
    return data


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="repeats of each case (default 3)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    cold, warm = [], []
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory(prefix="vmtruss-bench-") as tmp:
            c = _run(Path(tmp))
            assert c["sources"] == ["derived", "derived"], c
            cold.append(c)
            w = _run(Path(tmp))  # same directory, now filled: a cached load
            assert w["sources"] == ["cache", "cache"], w
            warm.append(w)

    def med(rows, key):
        return statistics.median(r[key] for r in rows)

    res = {
        "repeats": args.repeats,
        "cold_derive_s": med(cold, "derive"),
        "cached_derive_s": med(warm, "derive"),
        "cold_process_s": med(cold, "wall"),
        "cached_process_s": med(warm, "wall"),
        "import_sympy_s": med(warm, "import"),
    }
    res["ratio_derive"] = res["cold_derive_s"] / res["cached_derive_s"]
    res["ratio_process"] = res["cold_process_s"] / res["cached_process_s"]
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(
        "truss.symbolic.derive('reduced') + derive('exact'), "
        f"median of {args.repeats} fresh processes"
    )
    print(f"{'case':<10} {'derive [s]':>12} {'process [s]':>12}")
    print(f"{'cold':<10} {res['cold_derive_s']:>12.3f} {res['cold_process_s']:>12.3f}")
    print(f"{'cached':<10} {res['cached_derive_s']:>12.3f} {res['cached_process_s']:>12.3f}")
    print(f"{'ratio':<10} {res['ratio_derive']:>12.1f} {res['ratio_process']:>12.1f}")
    print(f"(import of truss.symbolic incl. SymPy: {res['import_sympy_s']:.3f} s, in both cases)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
