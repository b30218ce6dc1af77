"""Work-precision of every computational path (time per run against error), side by side.

    python benchmarks/bench_workprecision.py [--quick] [--json] [--plot wp.png]

The same measurement as ``vmtruss bench`` (:func:`truss.measurement.measure_work_precision`).
"""

import sys

from truss.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
