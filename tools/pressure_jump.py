"""Where one step's pressure jump comes from: a run resumed from one of its checkpoints and
stepped, with what the PPE saw around a point.

    python tools/pressure_jump.py RUN --checkpoint CK --steps FIRST LAST --centre X Z [--radius 2.2]
    python tools/pressure_jump.py RUN --checkpoint CK --steps FIRST LAST --shift-variants
    python tools/pressure_jump.py RUN --checkpoint CK --steps FIRST LAST --centre X Z --picture OUT.png
    python tools/pressure_jump.py RUN --checkpoint CK --steps FIRST LAST --stages I [I ...]

Every step from FIRST to LAST prints the pressure probes, the median change of the pressure
from the step before in rings about the centre (tank frame, m), and each fluid particle within
``--radius`` l0 of it: its offset in l0, velocity, n/n0, the clamped pressure (``pressure``),
the PPE's own solution (``ppe_pressure``) and its right-hand side. With ``--shift-variants``
step FIRST is run four ways (as run; no shift; the shift's displacement without its velocity
carry; the carry alone) and the steps after it as run, so that a jump the step's shift causes
shows as a difference between the rows. With ``--stages`` the steps FIRST to LAST print,
after each pipeline stage, the particles named by index: their velocity, surface flag,
pressure and distance to the nearest wall particle (in l0), so that one sees which stage
changed a particle. ``--picture`` draws the fluid within ``--reach`` m of the centre (a
square) at step LAST, coloured by the PPE's own solution and by n/n0, with its velocity, and
the wall particles in black. The run folder's manifest gives the case and its
models; a checkpoint of the same run gives the start (``--set output.checkpoints_kept=0
--set output.checkpoint_every=T`` keeps them all).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from particleflow.io.case_file import build_simulation
from particleflow.io.checkpoint import read_checkpoint, restore_checkpoint, write_checkpoint
from particleflow.io.runner import recorded_case
from particleflow.scheme import stages
from particleflow.scheme.simulation import single_threaded_blas

RINGS = (0.0, 0.02, 0.05, 0.1, 0.2, 0.4)  # m


def _simulation(run: Path, checkpoint: str):
    sim = build_simulation(recorded_case(json.loads((run / "manifest.json").read_text())))
    restore_checkpoint(sim, read_checkpoint(checkpoint))
    seen = {}
    solve_rhs = sim.source.rhs

    def rhs(inputs):
        seen["rhs"] = np.asarray(solve_rhs(inputs)).copy()
        return seen["rhs"]

    sim.source.rhs = rhs
    return sim, seen


def _probes(sim) -> str:
    return " ".join(f"{p.name} {v:.1f}" for p, v in zip(sim.probes, sim.probe_values)
                    if p.probe_type == "pressure")


def _shift_stage(kind: str):
    def stage(sim):
        state = sim.state
        if kind == "no shift":
            return
        position, velocity = state.position.copy(), state.velocity.copy()
        sim.shifting.apply(sim)
        if kind == "no carry":
            state.velocity[:] = velocity
        elif kind == "carry only":
            state.position[:] = position
    return stage


def _start(sim, first: int) -> None:
    if first <= sim.state.step:
        raise SystemExit(f"--steps: FIRST must come after the checkpoint's step "
                         f"{sim.state.step}")


def trace(args) -> None:
    sim, seen = _simulation(Path(args.run), args.checkpoint)
    first, last = args.steps
    _start(sim, first)
    l0 = sim.settings.spacing
    n0 = sim.n0["number_density"]
    centre = np.asarray(args.centre, dtype=np.float64)
    with single_threaded_blas():
        while sim.state.step < first - 1:
            sim.step()
        previous = sim.state.pressure.copy()
        while sim.state.step < last:
            sim.step()
            state = sim.state
            where = sim.motion.to_tank_frame(state.time, state.position)
            distance = np.linalg.norm(where - centre, axis=1)
            change = state.pressure - previous
            rings = " ".join(
                f"[{lo:g},{hi:g}) {np.median(change[sim.fluid & (distance >= lo) & (distance < hi)]):+.0f}"
                for lo, hi in zip(RINGS[:-1], RINGS[1:])
                if (sim.fluid & (distance >= lo) & (distance < hi)).any())
            below = int((sim.fluid & (state.ppe_pressure < 0.0)).sum())
            print(f"step {state.step} (t = {state.time:.4f} s) {_probes(sim)} | dP by distance "
                  f"(m): {rings} | fluid solved below 0: {below}")
            for i in np.flatnonzero(sim.fluid & (distance < args.radius * l0)):
                offset = (where[i] - centre) / l0
                print(f"    {i:6d} at ({offset[0]:+.2f}, {offset[1]:+.2f}) l0  u ("
                      f"{state.velocity[i, 0]:+.3f}, {state.velocity[i, 1]:+.3f}) m/s  n/n0 "
                      f"{state.number_density[i] / n0:.3f}  P {state.pressure[i]:8.0f}  solved "
                      f"{state.ppe_pressure[i]:8.0f}  rhs {seen['rhs'][i]:+.3e}")
            previous = state.pressure.copy()
    if args.picture:
        picture(sim, centre, args.reach, args.picture)


def picture(sim, centre, reach: float, out: str) -> None:
    """The fluid near ``centre`` (tank frame) at the current step: the PPE's solution and
    n/n0, velocity arrows, the walls' particles in black."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    state = sim.state
    where = sim.motion.to_tank_frame(state.time, state.position)
    near = np.all(np.abs(where - centre) < reach, axis=1)
    fluid, walls = near & sim.fluid, near & ~sim.fluid
    figure = Figure(figsize=(12, 4.6))
    FigureCanvasAgg(figure)
    panels = ((state.ppe_pressure, "PPE solution (Pa)", None),
              (state.number_density / sim.n0["number_density"], "n / n0", (0.85, 1.15)))
    for index, (value, label, limits) in enumerate(panels):
        axes = figure.add_subplot(1, 2, index + 1)
        if limits is None:
            largest = float(np.abs(value[fluid]).max()) if fluid.any() else 1.0
            limits = (-largest, largest)
        dots = axes.scatter(where[fluid, 0], where[fluid, 1], c=value[fluid], s=16,
                            cmap="coolwarm", vmin=limits[0], vmax=limits[1])
        axes.scatter(where[walls, 0], where[walls, 1], c="k", s=6, marker="s")
        axes.quiver(where[fluid, 0], where[fluid, 1], state.velocity[fluid, 0],
                    state.velocity[fluid, 1], scale=20, width=0.002)
        axes.set_aspect("equal")
        axes.set_xlabel("x (m, tank frame)")
        axes.set_ylabel("z (m)")
        axes.set_title(f"step {state.step}, t = {state.time:.4f} s")
        figure.colorbar(dots, ax=axes, label=label)
    figure.tight_layout()
    figure.savefig(out, dpi=75)
    print(f"wrote {out}")


def variants(args) -> None:
    sim, _ = _simulation(Path(args.run), args.checkpoint)
    first, last = args.steps
    _start(sim, first)
    with single_threaded_blas():
        while sim.state.step < first - 1:
            sim.step()
        with tempfile.TemporaryDirectory() as folder:
            saved = read_checkpoint(write_checkpoint(folder, sim, keep=0))
        for kind in ("as run", "no shift", "no carry", "carry only"):
            restore_checkpoint(sim, saved)
            sim.pipeline.replace("shift", _shift_stage(kind))
            while sim.state.step < last:
                sim.step()
                sim.pipeline.replace("shift", stages.shift)
                print(f"{kind:10s} step {sim.state.step}: {_probes(sim)}")


def by_stage(args) -> None:
    sim, _ = _simulation(Path(args.run), args.checkpoint)
    first, last = args.steps
    _start(sim, first)
    watched = np.asarray(args.stages, dtype=np.int64)
    if watched.min() < 0 or watched.max() >= sim.state.position.shape[0]:
        raise SystemExit(f"--stages: particle indices run from 0 to "
                         f"{sim.state.position.shape[0] - 1}")
    l0 = sim.settings.spacing

    def show(label: str) -> None:
        state = sim.state
        walls = np.flatnonzero(~sim.fluid)
        for i in watched:
            nearest = (np.linalg.norm(state.position[walls] - state.position[i], axis=1).min()
                       / l0 if walls.size else np.inf)
            print(f"  {label:12s} {i:6d} u ({state.velocity[i, 0]:+.3f}, "
                  f"{state.velocity[i, 1]:+.3f}) m/s  surface {int(state.surface[i])}  P "
                  f"{state.pressure[i]:8.0f}  nearest wall {nearest:.3f} l0")

    def watching(name: str, stage):
        def run(simulation):
            stage(simulation)
            show(name)
        return run

    stages_as_run = [(name, sim.pipeline.stage(name)) for name in sim.pipeline.names]
    with single_threaded_blas():
        while sim.state.step < first - 1:
            sim.step()
        # Simulation.step itself, each stage followed by the listing
        for name, stage in stages_as_run:
            sim.pipeline.replace(name, watching(name, stage))
        while sim.state.step < last:
            print(f"step {sim.state.step + 1} (t = {sim.state.time + sim.settings.dt:.4f} s)")
            show("start")
            sim.step()
            print(f"  probes: {_probes(sim)}")
        for name, stage in stages_as_run:
            sim.pipeline.replace(name, stage)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run")
    parser.add_argument("--checkpoint", required=True)
    parser.add_argument("--steps", type=int, nargs=2, required=True, metavar=("FIRST", "LAST"))
    parser.add_argument("--centre", type=float, nargs=2, default=(0.0, 0.0), metavar=("X", "Z"))
    parser.add_argument("--radius", type=float, default=2.2, help="in l0")
    parser.add_argument("--shift-variants", action="store_true")
    parser.add_argument("--stages", type=int, nargs="+", metavar="I",
                        help="run the steps stage by stage, printing these particles")
    parser.add_argument("--picture", metavar="PNG", help="draw the fluid near the centre at "
                        "step LAST into this file")
    parser.add_argument("--reach", type=float, default=0.1,
                        help="half the picture's width, m")
    args = parser.parse_args(argv)
    if args.steps[1] < args.steps[0]:
        parser.error("--steps: LAST before FIRST")
    if args.picture and (args.shift_variants or args.stages):
        parser.error("--picture: not with --shift-variants or --stages")
    if args.stages and args.shift_variants:
        parser.error("--stages: not with --shift-variants")
    if not args.reach > 0.0:
        parser.error("--reach: must be > 0")
    (variants if args.shift_variants else by_stage if args.stages else trace)(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
