"""First-mode sloshing frequency of a tank released from a tilted surface, against linear theory.

    python tools/natural_frequency.py --spacing 0.01 --dt 5e-4 --tilt 3 --end 6

The case and the measurement are particleflow.analysis.sloshing_frequency's (the suite's
frequency test uses the same, at 20 mm). Prints the measured and the linear omega_1 and their
ratio; ``--gradient`` and ``--free-surface`` swap those models for an ablation.
"""

from __future__ import annotations

import argparse
import tempfile

from particleflow.analysis.sloshing_frequency import (linear_frequency, measured_frequency,
                                                      tilted_release_text)
from particleflow.core.errors import SimulationError
from particleflow.io.case_file import case_from_text
from particleflow.io.runner import read_probes, run_case


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spacing", type=float, default=0.01)
    parser.add_argument("--dt", type=float, default=5e-4)
    parser.add_argument("--tilt", type=float, default=3.0, help="degrees")
    parser.add_argument("--end", type=float, default=6.0)
    parser.add_argument("--width", type=float, default=0.8)
    parser.add_argument("--depth", type=float, default=0.24)
    parser.add_argument("--gradient", default=None, help="the package default unless named")
    parser.add_argument("--free-surface", default=None, help="the package default unless named")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    args = parser.parse_args(argv)
    text = tilted_release_text(args.spacing, args.dt, args.tilt, args.end, args.width,
                               args.depth, gradient=args.gradient,
                               free_surface=args.free_surface)
    with tempfile.TemporaryDirectory() as folder:
        try:
            run_case(case_from_text(text, args.set), folder, progress=False, overwrite=True)
        except SimulationError as error:  # measure what was computed before it failed
            print(f"the run failed: {error}")
        probes = read_probes(folder)
    theory = linear_frequency(args.width, args.depth)
    measured, count = measured_frequency(probes, args.width, args.depth)
    print(f"crossings used: {count}; omega_1 measured {measured:.3f} rad/s, linear theory "
          f"{theory:.3f} rad/s, ratio {measured / theory:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
