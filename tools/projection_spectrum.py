"""The largest eigenvalues of M = -D G A^-1 (how much the PPE's pressure corrects each mode of
the velocity divergence in one step; docs/theory.md, "Why the pressure alternated").

    python tools/projection_spectrum.py --run RUNDIR [--step N] [--set PATH=VALUE ...]
    python tools/projection_spectrum.py --case CASE.toml --advance 0.05 [--set ...]

With ``--run`` the state is the run's checkpoint at step N (default: its newest), rebuilt from
the manifest's case and overrides, then ``--set`` (e.g. another projection) on top; with
``--case`` the case is run for ``--advance`` seconds first. Prints, for each projection given
by ``--projections`` (default: every registered one), the ``--count`` largest eigenvalues, the
growth factor per step 1 - (1 - gamma) mu of the largest, and where its mode lives.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from particleflow.analysis.projection_growth import prepare, projection_spectrum, where
from particleflow.io.case_file import build_simulation, case_from_text, load_case
from particleflow.io.checkpoint import checkpoints, read_checkpoint, restore_checkpoint
from particleflow.io.run_folder import RunFolder
from particleflow.registry import default_registry
from particleflow.scheme.simulation import single_threaded_blas


def _simulation(args, projection: str):
    extra = list(args.set) + [f"components.projection.type={projection}"]
    if args.run:
        folder = Path(args.run)
        manifest = RunFolder(folder).manifest()
        sim = build_simulation(case_from_text(manifest["case_text"],
                                              manifest.get("overrides", []) + extra))
        found = {int(p.stem.split("_")[1]): p for p in checkpoints(folder)}
        step = args.step if args.step is not None else max(found)
        restore_checkpoint(sim, read_checkpoint(found[step]))
        return sim
    sim = build_simulation(load_case(args.case, extra))
    for _ in range(int(round(args.advance / sim.settings.dt))):
        sim.step()
    return sim


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--run")
    source.add_argument("--case")
    parser.add_argument("--step", type=int)
    parser.add_argument("--advance", type=float, default=0.05)
    parser.add_argument("--set", action="append", default=[])
    parser.add_argument("--count", type=int, default=4)
    parser.add_argument("--projections", nargs="*",
                        default=default_registry().names("projection"))
    args = parser.parse_args()
    print("| projection | largest eigenvalues of -D G A^-1 | growth per step of the largest "
          "| its mode: wall / fluid next to a surface / inner fluid |")
    print("|---|---|---|---|")
    for projection in args.projections:
        with single_threaded_blas():
            sim = _simulation(args, projection)
            prepare(sim)
            spectrum = projection_spectrum(sim, count=args.count)
        values = ", ".join(f"{v.real:.3f}" for v in spectrum.eigenvalues)
        place = where(sim, spectrum, 0)
        print(f"| {projection} | {values} | {spectrum.growth[0].real:+.3f} | "
              f"{place['wall']:.2f} / {place['fluid_next_to_surface']:.2f} / "
              f"{place['fluid_inside']:.2f} |")
    print(f"\nstate: t = {sim.state.time:.4f} s, step {sim.state.step}, "
          f"{int(np.sum(sim.fluid))} fluid particles")


if __name__ == "__main__":
    main()
