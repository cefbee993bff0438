"""What a many-case study will cost, projected from runs of some of its cases.

    python tools/sweep_time.py runs/fig4-4mm/h0.6_w0.3 runs/fig4-4mm/h0.4_w0.4 \\
        --until 3.5 --cases 50 --workers 1 2 8

Each run's steps.csv gives the time its steps took up to ``--until`` (every step counted, the
hierarchy rebuilds and probes included; snapshots and checkpoints are not, under 1 % of a run's
wall time). The projection takes the median case of the runs given for every case of the study
and fills ``--workers`` workers case by case: ceil(cases / workers) median cases each. Those
runs' machine, its load and the thread count they ran at are what the projection is for: say
them.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from particleflow.io.probe_table import read_columns


def case_seconds(run: Path, until: float) -> dict:
    """The steps' seconds up to ``until`` (ValueError where the run has not got there)."""
    steps = read_columns(run / "steps.csv")
    time, ms = np.asarray(steps["time"]), np.asarray(steps["ms_per_step"])
    if time.size == 0 or time[-1] < until - 1e-9:
        reached = time[-1] if time.size else 0.0
        raise ValueError(f"{run}: its steps reach t = {reached:.3f} s, not {until} s")
    within = time <= until + 1e-9
    return {"run": str(run), "steps": int(within.sum()), "seconds": float(ms[within].sum() / 1e3),
            "mean_ms": float(ms[within].mean()), "median_ms": float(np.median(ms[within]))}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path, help="run folders of the study's cases")
    parser.add_argument("--until", type=float, required=True, help="the study's end time, s")
    parser.add_argument("--cases", type=int, required=True, help="how many cases the study has")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args(argv)
    if args.until <= 0.0 or args.cases < 1 or min(args.workers) < 1:
        parser.error("--until, --cases and --workers must be positive")
    try:
        rows = [case_seconds(run, args.until) for run in args.runs]
    except (OSError, ValueError, KeyError) as error:
        parser.error(str(error))
    print(f"{'run':<40}{'steps':>8}{'step s':>10}{'mean ms':>9}{'median ms':>11}")
    for row in rows:
        print(f"{row['run']:<40}{row['steps']:>8}{row['seconds']:>10.0f}{row['mean_ms']:>9.1f}"
              f"{row['median_ms']:>11.1f}")
    median_case = float(np.median([row["seconds"] for row in rows]))
    print(f"\nmedian case: {median_case:.0f} s to t = {args.until} s "
          f"({len(rows)} of {args.cases} cases measured)")
    print(f"{'workers':>8}{'hours':>8}")
    for workers in args.workers:
        hours = math.ceil(args.cases / workers) * median_case / 3600.0
        print(f"{workers:>8}{hours:>8.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
