"""One row of the remedies' ranking table (docs/validation.md, "Ranking the remedies").

    python tools/rank_remedies.py --header
    python tools/rank_remedies.py --label default
    python tools/rank_remedies.py --label "HL" --set components.laplacian.type=higher-order
    python tools/rank_remedies.py --label paper --set scheme.preset=paper --still-end 10

Every measure runs the same shipped case with the same overrides (so a row is the package
defaults plus what --set changes):

- still water: `examples/sloshing_coarse.toml` (8 mm) at rest to --still-end s: the mean fluid
  speed at the end and the change of the water level (mean of its elevation gauges, mm);
- violent: the paper's tank at 20 mm forced at resonance with A = 40 mm for 3 s: the mean
  step-to-step alternation |P_k - (P_k-1 + P_k+1)/2| of P1 over the last 0.25 s, over mean P1;
- hydrostatic: `examples/hydrostatic.toml` (10 mm, 1 s): the bottom probe from 0.5 s on, its
  mean error and its scatter (standard deviation), in % of rho g d;
- dam break: `examples/dam_break.toml` (a/20): the surge front Z = x/a at T = t sqrt(2g/a) =
  1.98 and 2.98 (Martin & Moyce 1952: 2.33, 3.67);
- frequency: the tilted release at 10 mm (tools/natural_frequency.py's), omega_1 over linear
  theory;
- cost: the median ms per step of the 8 mm case (200 steps after 10; a noisy machine's number:
  compare rows measured together, benchmarks/step_cost.py for the record).

A measure whose run fails prints where it failed. Takes about 5 minutes a row on 2 cores.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from particleflow.analysis.run_metrics import alternation
from particleflow.analysis.sloshing_frequency import (linear_frequency, measured_frequency,
                                                      tilted_release_text)
from particleflow.core.errors import SimulationError
from particleflow.core.state import FLUID
from particleflow.io.case_file import build_simulation, case_from_text, load_case
from particleflow.io.runner import read_probes, run_case
from particleflow.scheme.simulation import single_threaded_blas

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
QUIET = ["output.progress_every=0"]
VIOLENT = ["case.spacing=0.02", "geometry.tank.height=0.5", "geometry.tank.fill_depth=0.24",
           "time.dt=1e-3", "time.end=3.0", "motion.amplitude=0.04"]
COLUMNS = ["remedy", "still water |u| (m/s)", "level change (mm)", "violent alternation / mean",
           "hydrostatic error / scatter (%)", "dam break Z at T = 1.98 / 2.98", "omega_1 / linear",
           "ms per step (8 mm)"]


def _advance(sim):
    """Step to the end; returns (times, probe 0 per step, failure message or None)."""
    times, values = [], []
    try:
        with single_threaded_blas():
            while not sim.finished:
                sim.step()
                times.append(sim.state.time)
                values.append(sim.probe_values[0] if sim.probe_values else 0.0)
    except SimulationError:
        return times, values, f"fails at t = {sim.state.time:.2f} s"
    return times, values, None


def still_water(sets, end):
    case = load_case(EXAMPLES / "sloshing_coarse.toml",
                     ["motion.amplitude=0", f"time.end={end}"] + QUIET + sets)
    sim = build_simulation(case)
    _, _, failed = _advance(sim)
    if failed:
        return failed, "-"
    fluid = sim.state.kind == FLUID
    speed = np.linalg.norm(sim.state.velocity[fluid], axis=1).mean()
    gauges = [v for probe, v in zip(sim.probes, sim.probe_values)
              if getattr(probe, "probe_type", "") == "elevation"]
    depth = case.values["geometry"]["tank"]["fill_depth"]
    return f"{speed:.4f}", f"{(np.mean(gauges) - depth) * 1e3:+.2f}"


def violent(sets):
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", VIOLENT + QUIET + sets))
    _, values, failed = _advance(sim)
    if failed:
        return failed
    p1 = np.array(values[-250:])
    return f"{alternation(p1).mean() / p1.mean():.3f}"


def hydrostatic(sets):
    case = load_case(EXAMPLES / "hydrostatic.toml", QUIET + sets)
    times, values, failed = _advance(build_simulation(case))
    if failed:
        return failed
    settled = np.array(values)[np.array(times) >= 0.5]
    v = case.values
    expected = v["fluid"]["density"] * 9.81 * v["geometry"]["tank"]["fill_depth"]
    return (f"{100 * (settled.mean() - expected) / expected:+.1f} / "
            f"{100 * settled.std() / expected:.2f}")


def dam_break(sets):
    a, g = 0.146, 9.81
    times = [T / np.sqrt(2 * g / a) for T in (1.98, 2.98)]
    sim = build_simulation(load_case(EXAMPLES / "dam_break.toml",
                                     [f"time.end={times[-1] + 0.01:.3f}"] + QUIET + sets))
    t, front, failed = _advance(sim)
    if failed:
        return failed
    return " / ".join(f"{np.interp(s, t, front) / a:.2f}" for s in times)


def frequency(sets):
    text = tilted_release_text(0.01, 5e-4, 3.0, 6.0)
    with tempfile.TemporaryDirectory() as folder:
        try:
            run_case(case_from_text(text, sets + QUIET), folder, progress=False, overwrite=True)
        except SimulationError as error:
            return f"fails ({error})"[:60]
        probes = read_probes(folder)
    measured, _ = measured_frequency(probes, 0.8, 0.24)
    return f"{measured / linear_frequency(0.8, 0.24):.4f}"


def cost(sets):
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", QUIET + sets))
    seconds = []
    with single_threaded_blas():
        for k in range(210):
            start = time.perf_counter()
            sim.step()
            if k >= 10:
                seconds.append(time.perf_counter() - start)
    return f"{1e3 * statistics.median(seconds):.1f}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--label", default="default")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    parser.add_argument("--still-end", type=float, default=2.0, help="s of still water")
    parser.add_argument("--header", action="store_true", help="print the table's header only")
    args = parser.parse_args(argv)
    if args.header:
        print("| " + " | ".join(COLUMNS) + " |")
        print("|---" * len(COLUMNS) + "|")
        return 0
    speed, level = still_water(args.set, args.still_end)
    cells = [args.label, speed, level, violent(args.set), hydrostatic(args.set),
             dam_break(args.set), frequency(args.set), cost(args.set)]
    print("| " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
