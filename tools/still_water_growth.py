"""How fast noise grows in still water: mean and largest fluid speed against time.

    python tools/still_water_growth.py examples/sloshing_coarse.toml --set motion.amplitude=0 \\
        --set time.end=0.3

Still water should stay at rest (speeds of mm/s from the start-up) and keep its level (the mean
of the case's `elevation` gauges, less the fill depth: a scheme that lets the water compress
shows it here); docs/validation.md records what it does instead. The last column is the most
fluid particles a free-surface model's soft band held in one step since the last row (0 when
the band stayed empty, as it should in calm water: the run is then the flags' run).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from particleflow.core.state import FLUID
from particleflow.io.atomic import write_atomic
from particleflow.io.case_file import build_simulation, load_case
from particleflow.io.checkpoint import latest_checkpoint, restore_checkpoint, write_checkpoint
from particleflow.scheme.simulation import single_threaded_blas


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    parser.add_argument("--every", type=float, default=0.02, help="report interval, s")
    parser.add_argument("--keep", metavar="DIR", help="checkpoint and table at every report; "
                        "resume from DIR's newest checkpoint")
    args = parser.parse_args(argv)
    if args.every <= 0.0:
        parser.error("--every must be positive")
    case = load_case(args.case, args.set)
    sim = build_simulation(case)
    fluid = sim.state.kind == FLUID
    # the water level from the case's wave gauges: a column that sinks has lost volume
    gauges = [k for k, probe in enumerate(sim.probes) if getattr(probe, "probe_type", "") == "elevation"]
    depth = case.values["geometry"]["tank"]["fill_depth"]
    lines = [f"{'t (s)':>8}{'mean |u| (m/s)':>16}{'max |u| (m/s)':>15}{'max n/n0':>10}"
             f"{'level - d (mm)':>16}{'soft band, most':>17}"]
    keep = Path(args.keep) if args.keep else None
    table = keep / "still_water.txt" if keep else None
    found = latest_checkpoint(keep) if keep and keep.exists() else None
    if found is not None:
        try:
            restore_checkpoint(sim, found[1])
        except ValueError as error:
            parser.error(f"--keep {keep}: its checkpoint {found[0].name} is not of this case "
                         f"({error})")
        if table.exists():  # the rows up to the checkpoint
            rows = [line for line in table.read_text().splitlines()[1:] if _is_row(line)]
            lines += [line for line in rows if float(line.split()[0]) <= sim.state.time + 1e-9]
    print("\n".join(lines), flush=True)
    next_report = (np.floor(sim.state.time / args.every + 1e-9) + 1.0) * args.every
    band_most = 0
    with single_threaded_blas():
        while not sim.finished:
            sim.step()
            if sim.surface_share is not None:
                band_most = max(band_most, int(np.count_nonzero(sim.surface_share[fluid] > 0.0)))
            if sim.state.time >= next_report - 1e-9:
                next_report += args.every
                speed = np.linalg.norm(sim.state.velocity[fluid], axis=1)
                density = sim.state.number_density[fluid] / sim.n0["number_density"]
                level = (np.mean([sim.probe_values[k] for k in gauges]) - depth) * 1e3 \
                    if gauges and depth else float("nan")
                lines.append(f"{sim.state.time:8.3f}{speed.mean():16.4f}{speed.max():15.3f}"
                             f"{density.max():10.3f}{level:16.2f}{band_most:17d}")
                band_most = 0
                print(lines[-1], flush=True)
                if keep is not None:
                    write_checkpoint(keep, sim)
                    write_atomic(table, "\n".join(lines) + "\n")
    return 0


def _is_row(line: str) -> bool:
    try:
        float(line.split()[0])
    except ValueError:
        return False
    return True


if __name__ == "__main__":
    raise SystemExit(main())
