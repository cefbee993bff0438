"""The ranking's violent case, read per half second: P1's alternation and the flags that turn.

    python tools/violent_alternation.py [--set PATH=VALUE ...]
    python tools/violent_alternation.py --set components.free_surface.hysteresis=0 \\
        --set motion.amplitude=0.035      # the plain surface test (h = 0.1 is the default)

Runs the violent measure of tools/rank_remedies.py (the paper's tank at 20 mm, forced at
resonance with A = 40 mm for 3 s, unless --set changes it) and prints, for each half second
from 1 s, the mean step-to-step alternation |P_k - (P_k-1 + P_k+1)/2| of P1 over the window's
mean P1; the same over the ranking's own window (the last 0.25 s); and how many fluid particles
and how many wall particles changed their surface flag (fluid surface; dry or waterline wall)
per step from 1 s on. One run is one realisation of a chaotic flow: compare settings over a few
amplitudes, not one. docs/validation.md, "Surface flags with hysteresis".
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from rank_remedies import EXAMPLES, QUIET, VIOLENT  # noqa: E402  (the ranking's own case)

from particleflow.analysis.run_metrics import alternation as alternation_index  # noqa: E402
from particleflow.io.case_file import build_simulation, load_case  # noqa: E402
from particleflow.scheme.simulation import single_threaded_blas  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    args = parser.parse_args(argv)
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml",
                                     VIOLENT + QUIET + args.set))
    times, p1, fluid_turns, wall_turns = [], [], [], []
    previous = sim.state.surface.copy()
    with single_threaded_blas():
        while not sim.finished:
            sim.step()
            times.append(sim.state.time)
            p1.append(sim.probe_values[0])
            turned = sim.state.surface != previous
            fluid_turns.append(int(turned[sim.fluid].sum()))
            wall_turns.append(int(turned[~sim.fluid].sum()))
            previous = sim.state.surface.copy()
    times, p1 = np.array(times), np.array(p1)
    alternation = alternation_index(p1)
    middle = times[1:-1]
    cells = []
    for start in np.arange(1.0, times[-1] - 1e-9, 0.5):
        inside = (middle > start) & (middle <= start + 0.5)
        mean = p1[1:-1][inside].mean()
        cells.append(f"{start:.1f}-{start + 0.5:.1f} s: {alternation[inside].mean() / mean:.3f}")
    tail = alternation_index(p1[-250:]).mean() / p1[-250:].mean()
    late = times > 1.0
    print("alternation / mean P1 per half second: " + ", ".join(cells))
    print(f"the ranking's window (last 250 steps): {tail:.3f}")
    print(f"flags turned per step after 1 s: fluid {np.mean(np.array(fluid_turns)[late]):.1f}, "
          f"walls {np.mean(np.array(wall_turns)[late]):.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
