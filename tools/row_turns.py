"""Which PPE rows turn in one step, and what the probes do when they turn: go on with a run from
one of its checkpoints for a number of steps and count, step by step, the particles whose
row's Dirichlet weight (1 for a Dirichlet row, its soft-band or soft-waterline share for a
pulled free row, 0 for a free one) changes by more than ``--turn`` (0.3) in one step.

    python tools/row_turns.py RUN_FOLDER --checkpoint step_000055000.npz --steps 3300 \
        [--set components.boundary.waterline_weight=flags] [--explain P2 --above 500]

The case is the run's own (the models its manifest recorded; a parameter added since takes
today's default, so a run of an older rule needs that rule's ``--set``). Prints a markdown row:
fluid rows and wall rows turning (to Dirichlet / to free), each pressure probe's largest
single-step change and when, and how many steps changed it by more than ``--above`` Pa. With
``--explain PROBE``, at the first step that moves that probe by more than ``--above`` Pa it
prints every row that turned in that step and stops (docs/validation.md, "The plates'
waterline counted by the fluid's rows"). Nothing is written to the run folder; one thread for
BLAS around the solver.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from particleflow.core.state import FLUID, WALL
from particleflow.io.checkpoint import read_checkpoint, restore_checkpoint
from particleflow.scheme.simulation import single_threaded_blas
from pressure_spikes import simulation_of


def dirichlet_weight(sim) -> np.ndarray:
    """Per particle, how much its PPE row is a Dirichlet row: the soft shares where a model
    pulls a free row, else 1 for a surface (Dirichlet) row and 0 for a free one."""
    surface = np.asarray(sim.state.surface, dtype=float)
    share = sim.surface_share
    return surface if share is None else np.where(share > 0.0, share, surface)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--checkpoint", required=True,
                        help="a file in the run's checkpoints/ folder, or a path")
    parser.add_argument("--steps", type=int, required=True)
    parser.add_argument("--set", action="append", default=[], dest="changes",
                        metavar="PATH=VALUE")
    parser.add_argument("--turn", type=float, default=0.3)
    parser.add_argument("--above", type=float, default=500.0, help="Pa")
    parser.add_argument("--explain", metavar="PROBE")
    args = parser.parse_args(argv)

    sim, _ = simulation_of(args.run, args.changes)
    path = Path(args.checkpoint)
    if not path.is_file():
        path = args.run / "checkpoints" / args.checkpoint
    restore_checkpoint(sim, read_checkpoint(path))
    names = [probe.name for probe in sim.probes if probe.probe_type == "pressure"]
    columns = [i for i, probe in enumerate(sim.probes) if probe.name in names]
    if args.explain and args.explain not in names:
        parser.error(f"--explain: no pressure probe {args.explain!r}; the case has {names}")
    state = sim.state
    turned = {"fluid": [0, 0], "wall": [0, 0]}
    before = None
    values, times = [], []
    with single_threaded_blas():
        for _ in range(args.steps):
            sim.step()
            weight, pressure = dirichlet_weight(sim), state.pressure.copy()
            values.append([sim.probe_values[i] for i in columns])
            times.append(state.time)
            if before is not None:
                up, down = weight - before[0] > args.turn, before[0] - weight > args.turn
                for name, kind in (("fluid", FLUID), ("wall", WALL)):
                    turned[name][0] += int((up & (state.kind == kind)).sum())
                    turned[name][1] += int((down & (state.kind == kind)).sum())
                if args.explain and len(values) > 1:
                    column = names.index(args.explain)
                    change = values[-1][column] - values[-2][column]
                    if abs(change) > args.above:
                        print(f"t = {state.time:.5f} s: {args.explain} {values[-2][column]:.0f} "
                              f"-> {values[-1][column]:.0f} Pa; rows turning:")
                        for i in np.flatnonzero(up | down):
                            x, y = state.position[i]
                            print(f"  particle {i} kind {state.kind[i]} at ({x:.4f}, {y:.4f}) "
                                  f"m: weight {before[0][i]:.2f} -> {weight[i]:.2f}, P "
                                  f"{before[1][i]:.0f} -> {pressure[i]:.0f} Pa")
                        return 0
            before = (weight, pressure)
    values, times = np.array(values), np.array(times)
    steps = np.abs(np.diff(values, axis=0))
    largest = steps.max(axis=0) if len(steps) else np.zeros(len(names))
    when = times[1:][steps.argmax(axis=0)] if len(steps) else np.zeros(len(names))
    print("| options | fluid rows turning (to Dirichlet / to free) | wall rows turning | "
          + " | ".join(f"{n}'s largest single-step change (Pa, at t s)" for n in names)
          + f" | steps changing {' / '.join(names)} by over {args.above:g} Pa |")
    print("|---" * (4 + len(names)) + "|")
    cells = [f"{largest[k]:.0f} ({when[k]:.4f})" for k in range(len(names))]
    over = " / ".join(str(int(c)) for c in (steps > args.above).sum(axis=0))
    print(f"| {' '.join(args.changes) or 'as recorded'} | {turned['fluid'][0]} / {turned['fluid'][1]} "
          f"| {turned['wall'][0]} / {turned['wall'][1]} | " + " | ".join(cells) + f" | {over} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
