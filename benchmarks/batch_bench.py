"""Batch throughput figures: pool speedup, Dask against the pool, 1,000 kinematic runs.

Usage::

    python benchmarks/batch_bench.py [--runs 120] [--repeats 3] [--thousand]

Prints one line per figure and a JSON object at the end. Each ratio compares two
wall times measured in this process on the same batch; the two sides alternate
``--repeats`` times and the best time of each side is kept (the machine is shared).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from iapf.bench.batch import dask_over_pool, process_pool_speedup


def thousand_via_cli() -> float:
    """Wall time [s] of ``iapf batch --random 500 --seed 1 --plants kinematic`` (1,000 runs).

    The whole command in a fresh process: start-up, scene generation, runs, store,
    exports, figures and manifest.
    """
    with tempfile.TemporaryDirectory(prefix="iapf-1000-") as out:
        started = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "iapf", "batch", "--random", "500", "--seed", "1",
             "--plants", "kinematic", "--workers", "2", "--out", out],
            check=True,
            stdout=subprocess.DEVNULL,
        )  # fmt: skip
        return time.perf_counter() - started


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=120, help="runs per timed batch")
    parser.add_argument("--repeats", type=int, default=3, help="alternations; best time kept")
    parser.add_argument("--thousand", action="store_true", help="also time 1,000 runs via the CLI")
    args = parser.parse_args()
    figures: dict[str, float] = {"cpu_count": float(os.cpu_count() or 1)}
    speedup = process_pool_speedup(n_runs=args.runs, repeats=args.repeats)
    figures["process_pool_speedup_2_workers"] = speedup
    print(f"{args.runs} kinematic runs, 1 worker vs 2 (best of {args.repeats} each): "
          f"speedup {speedup:.2f} (target >= 1.7)")  # fmt: skip
    try:
        dask, pool = dask_over_pool(args.runs, repeats=args.repeats)
    except Exception as exc:  # the Dask extra is optional
        print(f"dask comparison skipped: {exc}")
    else:
        figures |= {"dask_s": dask, "pool_s": pool, "dask_over_pool": dask / pool}
        print(f"dask LocalCluster {dask:.2f} s vs pool {pool:.2f} s: ratio {dask / pool:.3f} "
              "(target <= 1.15)")  # fmt: skip
    if args.thousand:
        wall = thousand_via_cli()
        figures["thousand_kinematic_runs_s"] = wall
        print(f"iapf batch --random 500 --seed 1 --plants kinematic (1,000 runs): {wall:.1f} s "
              "(target < 60)")  # fmt: skip
    print(json.dumps({k: round(v, 4) for k, v in figures.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
