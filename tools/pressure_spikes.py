"""Where the single-step pressure spikes come from: go on with a run for a short window and ask,
step by step, which fluid particles carry pressures above a threshold and what they were the
step before (free surface or not).

    python tools/pressure_spikes.py RUN_FOLDER --snapshot snapshot_0036771.vtu --until 5.30 \
        [--set time.dt=7e-5]

``--snapshot`` names one of the run's snapshots (in its snapshots/ folder) to start from: the
snapshot's positions, velocities, pressures, number densities and surface flags are put into
the case built from the run's manifest (the linear solver's warm start and hierarchy come
from the run's first checkpoint, so the window is the run's own to within the solver's
tolerance, not to the bit). Without it the window starts from the run's newest checkpoint
(exact). Nothing is written to the run folder; one thread for BLAS around the solver.

Prints, over the window's fluid particle-steps: how many carry P above ``--threshold``; the
share of those that had just left the free surface ("joined"; and the same share over all
particle-steps off the surface, for comparison), that had a neighbour within the gradient's
radius whose surface flag turned that step, that carried a spike the step before, and none of
these (a particle-step may count in several); the median "stopping speed" P dt / (rho l0)
(the relative speed a pressure P removes across one spacing in one step), and each pressure
probe's single-step strikes (a raw value more than 1 kPa above both its neighbours in time).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import meshio
import numpy as np

from particleflow.io.case_file import build_simulation, override_mapping
from particleflow.io.checkpoint import checkpoints, read_checkpoint, restore_checkpoint
from particleflow.io.runner import recorded_case
from particleflow.scheme.simulation import single_threaded_blas


def simulation_of(run: Path, changes: list[str]):
    """The run's case (with the models it recorded) with ``changes`` (path=value) on top, and
    the run's own time step."""
    manifest = json.loads((run / "manifest.json").read_text())
    case = recorded_case(manifest, {**override_mapping(changes), "output.progress_every": 0})
    return build_simulation(case), float(manifest["case"]["time"]["dt"])


def start_from_snapshot(sim, run: Path, snapshot: str, run_dt: float) -> None:
    """The run's first checkpoint (its removed particles, solver state), then the snapshot's
    particle fields over it (at the snapshot's time, whatever this case's time step)."""
    found = checkpoints(run)
    if not found:
        raise SystemExit(f"{run} has no checkpoint to take the solver's state from")
    path = Path(snapshot)
    if not path.is_file():
        path = run / "snapshots" / snapshot
    # snapshot files are named by the run's step
    step = int(round(int(path.stem.split("_")[-1]) * run_dt / sim.settings.dt))
    arrays = read_checkpoint(found[0])
    arrays["state.step"], arrays["state.time"] = np.int64(step), np.float64(step * sim.settings.dt)
    restore_checkpoint(sim, arrays)
    mesh = meshio.read(path)
    state = sim.state
    if mesh.points.shape[0] != state.count or not np.array_equal(
            mesh.point_data["kind"].astype(state.kind.dtype), state.kind):
        raise SystemExit(f"{path} is not a snapshot of this run's particles")
    dim = state.dimensions
    state.position = np.ascontiguousarray(mesh.points[:, :dim], dtype=np.float64)
    state.velocity = np.ascontiguousarray(mesh.point_data["velocity"][:, :dim],
                                          dtype=np.float64)
    state.pressure = np.ascontiguousarray(mesh.point_data["pressure"], dtype=np.float64)
    state.ppe_pressure = state.pressure.copy()
    state.number_density = np.ascontiguousarray(mesh.point_data["number_density"],
                                                dtype=np.float64)
    state.surface = mesh.point_data["surface"].astype(state.surface.dtype)
    state.step = step
    state.time = step * sim.settings.dt
    sim.neighbors = None
    sim.refresh_masks()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run folder (manifest.json, checkpoints/)")
    parser.add_argument("--snapshot", help="start from this snapshot of the run")
    parser.add_argument("--until", type=float, required=True, help="end of the window, s")
    parser.add_argument("--threshold", type=float, default=20e3, help="spike pressure, Pa")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                        help="change the run's case for the window (e.g. time.dt=7e-5)")
    args = parser.parse_args(argv)

    sim, run_dt = simulation_of(args.run, args.set)
    if args.snapshot:
        start_from_snapshot(sim, args.run, args.snapshot, run_dt)
    else:
        found = checkpoints(args.run)
        if not found:
            raise SystemExit(f"{args.run} has no checkpoint")
        restore_checkpoint(sim, read_checkpoint(found[-1]))
    s = sim.settings
    fluid = sim.fluid
    pressure_probes = [k for k, probe in enumerate(sim.probes) if probe.probe_type == "pressure"]
    start = sim.state.time
    spikes = interior = interior_after_surface = 0
    # what each spike particle-step had next to it: its own flag turned off the surface, a
    # neighbour's flag turned (either way), a spike at the same particle the step before
    events = {"joined": 0, "neighbour turned": 0, "spiked the step before": 0, "none of these": 0}
    stop_speeds, history = [], []
    last_spike = np.zeros(sim.state.count, dtype=np.bool_)
    reach = s.radii["gradient"]
    with single_threaded_blas():
        while sim.state.time < args.until - 0.5 * s.dt:
            before = sim.state.surface.copy()
            sim.step()
            state = sim.state
            off_surface = fluid & ~state.surface
            spike = fluid & (state.pressure > args.threshold)
            turned = fluid & (state.surface != before)
            starts, partners = sim.neighbors.indptr, sim.neighbors.indices
            for i in np.flatnonzero(spike):
                near = partners[starts[i]:starts[i + 1]]
                near = near[np.linalg.norm(state.position[near] - state.position[i], axis=1)
                            < reach]
                seen = (off_surface[i] and before[i], turned[near].any(), last_spike[i])
                for name, happened in zip(events, seen):
                    events[name] += int(happened)
                events["none of these"] += int(not any(seen))
            spikes += int(spike.sum())
            interior += int(off_surface.sum())
            interior_after_surface += int((off_surface & before).sum())
            stop_speeds.extend(state.pressure[spike] * s.dt / (s.density * s.spacing))
            history.append([sim.probe_values[k] for k in pressure_probes])
            last_spike = spike
    steps = len(history)
    print(f"{args.run}: t = {start:.4f} to {sim.state.time:.4f} s, {steps} steps, l0 = "
          f"{s.spacing:.4g} m, dt = {s.dt:.3g} s (l0/dt = {s.spacing / s.dt:.1f} m/s)")
    print(f"fluid particle-steps with P > {args.threshold:.0f} Pa: {spikes} "
          f"({spikes / max(steps, 1):.2f} a step)")
    if spikes:
        for name, count in events.items():
            print(f"  {name}: {100.0 * count / spikes:.0f} %")
        print(f"  median stopping speed P dt/(rho l0): {np.median(stop_speeds):.2f} m/s")
    if interior:
        print(f"all particle-steps off the surface that were on it the step before: "
              f"{100.0 * interior_after_surface / interior:.2f} %")
    values = np.array(history)
    for column, k in enumerate(pressure_probes):
        x = values[:, column]
        strikes = np.flatnonzero(x[1:-1] - np.maximum(x[:-2], x[2:]) > 1000.0) + 1
        biggest = f", largest {x[strikes].max():.0f} Pa" if strikes.size else ""
        print(f"probe {sim.probes[k].name}: {strikes.size} single-step strikes{biggest}")


if __name__ == "__main__":
    main()
