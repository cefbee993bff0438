"""Forced sloshing well below resonance against linear potential flow, raw (every step).

    python tools/linear_forcing.py --spacing 0.008 --dt 2e-4
    python tools/linear_forcing.py --spacing 0.004 --dt 1e-4      # the issue's 4 mm target
    python tools/linear_forcing.py --spacing 0.004 --dt 1e-4 --keep runs/linear4mm

Runs the comparison case (particleflow.analysis.linear_sloshing: the paper's tank, d = 0.24 m,
A = 20 mm, omega = omega_1 / 2, to 1.5 s) forced and still with the package defaults, takes the
response as forced less still (the discretisation's hydrostatic offset and start-up cancel),
and prints, until 0.5 / 1.0 / 1.5 s, max |response - theory| over the theory's largest value
for the dynamic pressure p - rho g (d - z) at P1 and P2 (P3, at 0.25 m, is above the still
surface) and the elevation at the right wall. ``--smooth S`` also reports S-second moving
means of the pressure (for display; the target is on raw values).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from particleflow.analysis.linear_sloshing import (AMPLITUDE, DEPTH, WIDTH, dynamic_pressure,
                                                   forced_overrides, response_errors,
                                                   surface_elevation)
from particleflow.analysis.run_metrics import moving_mean
from particleflow.analysis.sloshing_frequency import linear_frequency
from particleflow.io.case_file import load_case
from particleflow.io.runner import read_probes, run_case

BASE = Path(__file__).resolve().parents[1] / "examples" / "sloshing_coarse.toml"
ENDS = (0.5, 1.0, 1.5)
PROBES = {"P1": 0.0525, "P2": 0.115}
GAUGE_X = 0.796  # the case file's right_surface gauge


def _run(overrides, label, keep=None):
    """The probes of one run; its folder is ``keep``/``label`` when given, else temporary."""
    sys.stderr.write(f"{label} run\n")
    if keep is not None:
        folder = Path(keep) / label
        run_case(load_case(BASE, overrides), folder, overwrite=True)
        return read_probes(folder)
    with tempfile.TemporaryDirectory() as folder:
        run_case(load_case(BASE, overrides), folder, overwrite=True)
        return read_probes(folder)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spacing", type=float, default=0.008)
    parser.add_argument("--dt", type=float, default=2e-4)
    parser.add_argument("--end", type=float, default=1.5)
    parser.add_argument("--smooth", type=float, default=0.0, help="s; 0: raw only")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    parser.add_argument("--keep", metavar="DIR", help="keep the two run folders as DIR/forced "
                        "and DIR/still (their probes.csv: the series behind the table)")
    args = parser.parse_args(argv)
    omega = 0.5 * linear_frequency(WIDTH, DEPTH)
    forced = _run(forced_overrides(args.spacing, args.dt, args.end, AMPLITUDE, omega)
                  + args.set, "forced", args.keep)
    still = _run(forced_overrides(args.spacing, args.dt, args.end, 0.0, omega) + args.set,
                 "still", args.keep)
    t = forced["time"]
    ends = [e for e in ENDS if e <= args.end + 1e-9]
    print(f"# l0 = {args.spacing} m, dt = {args.dt} s, omega = {omega:.4f} rad/s, A = "
          f"{AMPLITUDE} m; error / theory's largest value until " + " / ".join(f"{e} s" for e in ends))
    print("| quantity | theory's largest | " + " | ".join(f"until {e} s" for e in ends) + " |")
    print("|---|---|" + "---|" * len(ends))

    def row(label, response, theory, unit):
        errors = response_errors(t, response, theory, ends)
        print(f"| {label} | {np.abs(theory).max():.4g} {unit} | "
              + " | ".join(f"{e:.3f}" for e in errors) + " |")

    for name, z in PROBES.items():
        theory = dynamic_pressure(WIDTH, z, t, WIDTH, DEPTH, AMPLITUDE, omega)
        response = forced[name] - still[name]
        row(f"{name} raw", response, theory, "Pa")
        if args.smooth > 0:
            row(f"{name} {args.smooth * 1e3:g} ms mean", moving_mean(t, response, args.smooth),
                theory, "Pa")
    eta = surface_elevation(GAUGE_X, t, WIDTH, DEPTH, AMPLITUDE, omega)
    row("elevation, right wall", forced["right_surface"] - still["right_surface"], eta, "m")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
