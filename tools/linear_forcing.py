"""Forced sloshing well below resonance against linear potential flow, raw (every step).

    python tools/linear_forcing.py --spacing 0.008 --dt 2e-4
    python tools/linear_forcing.py --spacing 0.004 --dt 1e-4      # the issue's 4 mm target
    python tools/linear_forcing.py --spacing 0.004 --dt 1e-4 --keep runs/linear4mm
    python tools/linear_forcing.py --spacing 0.004 --dt 1e-4 --amplitude 0.01 \
        --still runs/linear4mm/still                      # half the amplitude, the same still run
    python tools/linear_forcing.py --split --keep runs/split8mm     # A and A/2: the linear part
    python tools/linear_forcing.py --split --keep runs/split8mm --analyse   # no runs, re-read
    python tools/linear_forcing.py --split --keep runs/split8mm --analyse --nonlinear

Runs the comparison case (particleflow.analysis.linear_sloshing: the paper's tank, d = 0.24 m,
A = 20 mm, omega = omega_1 / 2, to 1.5 s) forced and still with the package defaults, takes the
response as forced less still (the discretisation's hydrostatic offset and start-up cancel),
and prints, until 0.5 / 1.0 / 1.5 s, max |response - theory| over the theory's largest value
for the dynamic pressure p - rho g (d - z) at P1 and P2 (P3, at 0.25 m, is above the still
surface) and the elevation at the right wall. ``--amplitude`` sets the forcing (the theory is linear in it:
an error of second order in the amplitude halves its share when the amplitude halves, a linear
one's share stays);
``--still DIR`` reads the still run from a kept folder instead of running it again.
``--split`` also runs the forced case at half the amplitude and reports, beside both, the
response's part linear in the amplitude, 4 R(A/2) - R(A) (exact when the response is A r1 +
A^2 r2: a second-order effect such as the surface's own nonlinearity cancels, the scheme's
linear errors stay), against theory at A. ``--analyse`` reads the runs kept in ``--keep``
instead of running them. ``--smooth S`` also reports S-second moving
means of the pressure (for display; the target is on raw values). ``--nonlinear`` also sets
each response against the non-linear potential flow of the same case
(particleflow.analysis.nonlinear_sloshing, order 3: what the water does without linear
theory's approximation) and, with ``--split``, prints the two non-linear parts R(A) - 2 R(A/2),
the run's and the potential flow's, every 0.1 s.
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
from particleflow.analysis.nonlinear_sloshing import simulate
from particleflow.analysis.run_metrics import moving_mean
from particleflow.analysis.sloshing_frequency import linear_frequency
from particleflow.io.case_file import load_case
from particleflow.io.runner import read_probes, run_case

BASE = Path(__file__).resolve().parents[1] / "examples" / "sloshing_coarse.toml"
ENDS = (0.5, 1.0, 1.5)
PROBES = {"P1": 0.0525, "P2": 0.115}
GAUGE_X = 0.796  # the case file's right_surface gauge


def _run(overrides, label, keep=None, analyse=False):
    """The probes of one run; its folder is ``keep``/``label`` when given, else temporary;
    with ``analyse`` the kept folder is read, not run."""
    if keep is not None:
        folder = Path(keep) / label
        if not analyse:
            sys.stderr.write(f"{label} run\n")
            run_case(load_case(BASE, overrides), folder, overwrite=True)
        return read_probes(folder)
    sys.stderr.write(f"{label} run\n")
    with tempfile.TemporaryDirectory() as folder:
        run_case(load_case(BASE, overrides), folder, overwrite=True)
        return read_probes(folder)


def _linear_theory(t, amplitude, omega):
    """Linear theory's series at the probes and the gauge, by name."""
    theory = {name: dynamic_pressure(WIDTH, z, t, WIDTH, DEPTH, amplitude, omega)
              for name, z in PROBES.items()}
    theory["right_surface"] = surface_elevation(GAUGE_X, t, WIDTH, DEPTH, amplitude, omega)
    return theory


def _nonlinear_theory(t, amplitude, omega):
    """The non-linear potential flow's series at the run's times, by name."""
    solution = simulate(WIDTH, DEPTH, amplitude, omega, float(t[-1]) + 1e-3, gauges=[GAUGE_X],
                        probes=[(WIDTH, z) for z in PROBES.values()])
    series = {name: np.interp(t, solution.time, solution.pressure[:, k])
              for k, name in enumerate(PROBES)}
    series["right_surface"] = np.interp(t, solution.time, solution.elevation[:, 0])
    return series


def _table(title, t, responses, theory, ends, smooth):
    """Errors of the response (forced less still, by probe) against ``theory`` (by name)."""
    print(f"# {title}; error / theory's largest value until " + " / ".join(f"{e} s" for e in ends))
    print("| quantity | theory's largest | " + " | ".join(f"until {e} s" for e in ends) + " |")
    print("|---|---|" + "---|" * len(ends))

    def row(label, response, theory, unit):
        errors = response_errors(t, response, theory, ends)
        print(f"| {label} | {np.abs(theory).max():.4g} {unit} | "
              + " | ".join(f"{e:.3f}" for e in errors) + " |")

    for name in PROBES:
        row(f"{name} raw", responses[name], theory[name], "Pa")
        if smooth > 0:
            row(f"{name} {smooth * 1e3:g} ms mean", moving_mean(t, responses[name], smooth),
                theory[name], "Pa")
    row("elevation, right wall", responses["right_surface"], theory["right_surface"], "m")


def _nonlinear_parts(t, run_part, theory_part):
    """R(A) - 2 R(A/2) of the run and of the potential flow, every 0.1 s (Pa; mm)."""
    times = np.arange(0.1, t[-1] + 1e-9, 0.1)
    index = np.searchsorted(t, times - 1e-9)
    print("| | " + " | ".join(f"{x:.1f}" for x in times) + " s |")
    print("|---|" + "---|" * len(times))
    for name in list(PROBES) + ["right_surface"]:
        scale = 1e3 if name == "right_surface" else 1.0
        for label, part in (("run", run_part), ("potential flow", theory_part)):
            print(f"| {name}, {label} | " + " | ".join(f"{scale * part[name][i]:.1f}"
                                                      for i in index) + " |")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spacing", type=float, default=0.008)
    parser.add_argument("--dt", type=float, default=2e-4)
    parser.add_argument("--end", type=float, default=1.5)
    parser.add_argument("--amplitude", type=float, default=AMPLITUDE, help="m")
    parser.add_argument("--split", action="store_true", help="also at half the amplitude, and "
                        "the response's part linear in the amplitude")
    parser.add_argument("--still", metavar="DIR", help="a kept still run's folder (same "
                        "spacing, dt and models) instead of a new still run")
    parser.add_argument("--smooth", type=float, default=0.0, help="s; 0: raw only")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    parser.add_argument("--keep", metavar="DIR", help="keep the run folders as DIR/forced, "
                        "DIR/still (and DIR/half with --split); their probes.csv: the series "
                        "behind the tables")
    parser.add_argument("--analyse", action="store_true", help="read the runs kept in --keep "
                        "instead of running them")
    parser.add_argument("--nonlinear", action="store_true", help="also against the non-linear "
                        "potential flow (and, with --split, the non-linear parts)")
    args = parser.parse_args(argv)
    omega = 0.5 * linear_frequency(WIDTH, DEPTH)
    if args.amplitude <= 0.0:
        parser.error("--amplitude must be positive")
    if args.analyse and not args.keep:
        parser.error("--analyse reads the runs kept in --keep DIR: give it")

    def run(amplitude, label):
        return _run(forced_overrides(args.spacing, args.dt, args.end, amplitude, omega)
                    + args.set, label, args.keep, args.analyse)

    forced = run(args.amplitude, "forced")
    half = run(0.5 * args.amplitude, "half") if args.split else None
    still = read_probes(args.still) if args.still else run(0.0, "still")
    t = forced["time"]
    for label, other in (("still", still), ("half", half)):
        if other is not None and (len(other["time"]) < len(t)
                                  or not np.allclose(other["time"][:len(t)], t)):
            parser.error(f"the {label} run does not have the forced run's times")
    names = list(PROBES) + ["right_surface"]
    response = {name: forced[name] - still[name][:len(t)] for name in names}
    ends = [e for e in ENDS if e <= args.end + 1e-9]
    case = f"l0 = {args.spacing} m, dt = {args.dt} s, omega = {omega:.4f} rad/s"
    theories = [("linear theory", _linear_theory)]
    if args.nonlinear:
        theories.append(("the non-linear potential flow", _nonlinear_theory))
    halved = ({name: half[name][:len(t)] - still[name][:len(t)] for name in names}
              if half is not None else None)
    for reference, theory in theories:
        full = theory(t, args.amplitude, omega)
        _table(f"{case}, A = {args.amplitude} m, against {reference}", t, response, full, ends,
               args.smooth)
        print()
        if halved is None:
            continue
        small = theory(t, 0.5 * args.amplitude, omega)
        _table(f"{case}, A = {0.5 * args.amplitude} m, against {reference}", t, halved, small,
               ends, args.smooth)
        print()
        _table(f"{case}, the part linear in A, 4 R(A/2) - R(A), against {reference} at A = "
               f"{args.amplitude} m", t, {name: 4.0 * halved[name] - response[name]
                                          for name in names}, full, ends, args.smooth)
        print()
        if reference != "linear theory":
            print(f"# {case}: the non-linear part R(A) - 2 R(A/2), A = {args.amplitude} m "
                  "(Pa; elevation mm)")
            _nonlinear_parts(t, {name: response[name] - 2.0 * halved[name] for name in names},
                             {name: full[name] - 2.0 * small[name] for name in names})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
