"""First-mode sloshing frequency of a tank released from a tilted surface, against linear theory.

    python tools/natural_frequency.py --spacing 0.01 --dt 5e-4 --tilt 3 --end 3.6

The water starts flat in a tank whose gravity is turned by ``tilt`` degrees, which is the same
as releasing a surface tilted by that angle: it then sloshes about the tilted equilibrium at the
first natural frequency, omega_1 = sqrt(g pi/L tanh(pi d/L)). The elevation at the left wall is
recorded; its crossings of the mean (after the first 0.3 s) give the period. Prints the measured
and the linear omega_1 and their ratio.
"""

from __future__ import annotations

import argparse
import tempfile

import numpy as np

from particleflow.core.errors import SimulationError
from particleflow.io.case_file import case_from_text
from particleflow.io.runner import read_probes, run_case

CASE = """
[case]
name = "tilted_release"
spacing = {spacing}
[fluid]
gravity = [{gx}, {gy}]
[time]
dt = {dt}
end = {end}
[geometry.tank]
width = {width}
height = 0.5
fill_depth = {depth}
roof = true
[[probes]]
type = "elevation"
name = "left"
x = {x}
window = 1.0
[output]
snapshots = false
plots = false
progress_every = 0
"""


def crossing_period(time, signal, settle, shortest):
    """Twice the mean spacing of the crossings of the mean after ``settle``; crossings closer
    than ``shortest`` to the previous one (noise) are skipped."""
    keep = time >= settle
    t, y = time[keep], signal[keep] - signal[keep].mean()
    sign = np.signbit(y)
    at = np.flatnonzero(sign[:-1] != sign[1:])
    crossings = t[at] - y[at] * (t[at + 1] - t[at]) / (y[at + 1] - y[at])
    kept = []
    for c in crossings:
        if not kept or c - kept[-1] > shortest:
            kept.append(c)
    return (2.0 * float(np.mean(np.diff(kept))) if len(kept) >= 3 else float("nan")), len(kept)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spacing", type=float, default=0.01)
    parser.add_argument("--dt", type=float, default=5e-4)
    parser.add_argument("--tilt", type=float, default=3.0, help="degrees")
    parser.add_argument("--end", type=float, default=3.6)
    parser.add_argument("--width", type=float, default=0.8)
    parser.add_argument("--depth", type=float, default=0.24)
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    args = parser.parse_args(argv)
    g, tilt = 9.81, np.radians(args.tilt)
    text = CASE.format(spacing=args.spacing, gx=g * np.sin(tilt), gy=-g * np.cos(tilt),
                       dt=args.dt, end=args.end, width=args.width, depth=args.depth,
                       x=0.5 * args.spacing)
    with tempfile.TemporaryDirectory() as folder:
        try:
            run_case(case_from_text(text, args.set), folder, progress=False, overwrite=True)
        except SimulationError as error:  # measure what was computed before it failed
            print(f"the run failed: {error}")
        probes = read_probes(folder)
    theory = np.sqrt(g * np.pi / args.width * np.tanh(np.pi * args.depth / args.width))
    period, count = crossing_period(probes["time"], probes["left"], 0.3, 0.25 * 2 * np.pi / theory)
    measured = 2 * np.pi / period
    print(f"crossings used: {count}; omega_1 measured {measured:.3f} rad/s, linear theory "
          f"{theory:.3f} rad/s, ratio {measured / theory:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
