"""How far one realisation of a violent flow moves its pressure peaks: groups of runs of one
case that differ only by a perturbation far below anything measured (e.g. the forcing's
amplitude changed by millionths: examples/studies/realisations_coarse.toml), each group's
peaks as median [least - largest], and each group's against a reference group's.

    python tools/realisation_spread.py --group none DIR/cases/none_k* \\
        --group "h/d 0.7, w/L 0.1" DIR/cases/h0.7_w0.1_k* [--after 2.33] [--before 3.5]

Per pressure probe, over ``after <= t <= before``: the largest 10 ms and 50 ms moving means, the
largest raw value, and the raw mean (the load, the window's impulse over its length); then,
per excitation period wholly inside the window, the raw peak. The fractions against the first
group are of the medians, with the range from the least over the reference's largest to the
largest over the reference's least (what two single runs, one of each, could show).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from particleflow.analysis.run_metrics import moving_mean
from particleflow.io.run_folder import RunFolder


def run_measures(folder: str, after: float, before: float, omega: float) -> dict:
    """The measures of one run: ``{probe: {measure: value}}``, Pa."""
    run = RunFolder(folder)
    probes = run.probes()
    pressure = [p["name"] for p in run.manifest()["case"]["probes"] if p["type"] == "pressure"]
    t = probes["time"]
    inside = (t >= after) & (t <= before)
    if not inside.any():
        raise SystemExit(f"{folder}: no probe sample in {after}-{before} s")
    period = 2 * math.pi / omega
    # periods the window covers to a hundredth of a period (windows are given to two decimals)
    first = math.ceil(after / period - 1e-2)
    last = math.floor(min(before, t[-1]) / period + 1e-2)
    out = {}
    for name in pressure:
        values = probes[name]
        measures = {"10 ms": moving_mean(t, values, 0.01)[inside].max(),
                    "50 ms": moving_mean(t, values, 0.05)[inside].max(),
                    "raw": values[inside].max(), "mean": values[inside].mean()}
        for k in range(first, last):
            window = (t >= k * period) & (t < (k + 1) * period)
            measures[f"raw, period {k + 1}"] = values[window].max()
        out[name] = measures
    return out


def _cell(values: np.ndarray, scale: float = 1e-3, digits: int = 2) -> str:
    return (f"{np.median(values) * scale:.{digits}f} [{values.min() * scale:.{digits}f}-"
            f"{values.max() * scale:.{digits}f}]")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--group", nargs="+", action="append", required=True,
                        metavar=("LABEL", "RUNDIR"), help="a label, then the runs of the group")
    parser.add_argument("--after", type=float, default=2.33)
    parser.add_argument("--before", type=float, default=math.inf)
    parser.add_argument("--omega", type=float, default=5.39, help="the forcing (rad/s)")
    args = parser.parse_args(argv)
    groups = []
    for label, *runs in args.group:
        if not runs:
            parser.error(f"group {label!r} has no run folder")
        groups.append((label, [run_measures(r, args.after, args.before, args.omega)
                               for r in runs]))
    probes = list(groups[0][1][0])
    measures = list(groups[0][1][0][probes[0]])
    until = "the run's end" if math.isinf(args.before) else f"{args.before} s"
    print(f"kPa, t = {args.after} s to {until}: median [least-largest] of each group")
    print()
    print("| group | runs | probe | " + " | ".join(measures) + " |")
    print("|---|---|---|" + "---|" * len(measures))
    table = {}
    for label, runs in groups:
        for probe in probes:
            row = {m: np.array([r[probe][m] for r in runs if m in r[probe]]) for m in measures}
            table[label, probe] = row
            print(f"| {label} | {len(runs)} | {probe} | "
                  + " | ".join(_cell(row[m]) for m in measures) + " |")
    reference = groups[0][0]
    if len(groups) > 1:
        print()
        print(f"fractions of {reference!r}: median of the group over the reference's median "
              "[least over its largest - largest over its least]")
        print()
        print("| group | probe | " + " | ".join(measures) + " |")
        print("|---|---|" + "---|" * len(measures))
        for label, _ in groups[1:]:
            for probe in probes:
                cells = []
                for m in measures:
                    a, b = table[label, probe][m], table[reference, probe][m]
                    if not (a.size and b.size):
                        cells.append("-")
                        continue
                    cells.append(f"{np.median(a) / np.median(b):.2f} [{a.min() / b.max():.2f}-"
                                 f"{a.max() / b.min():.2f}]")
                print(f"| {label} | {probe} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
