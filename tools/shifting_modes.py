"""Growth of lattice modes under a shifting model alone: dr . xi / |xi|^2 per step.

    python tools/shifting_modes.py                                   # the default shifting
    python tools/shifting_modes.py --set components.shifting.scale=fixed
    python tools/shifting_modes.py --speed 0.3                      # a uniform flow of 0.3 m/s

The still 8 mm tank (examples/sloshing_coarse.toml at rest, one step taken so that the
neighbours, number density and surface are those of the resting lattice) has its interior
(0.1 < x < 0.7 m, 0.05 < z < 0.15 m) displaced by 1e-4 l0 times a lattice mode xi, and the
shifting model's displacement dr is projected on it. A negative number is the fraction of
the mode removed in one step; a positive one is a mode the shifting amplifies, which turns a
resting square lattice over however small the start. ``--speed`` gives the fluid a uniform
velocity first (a shifting scaled by the speed does nothing at rest).
"""

from __future__ import annotations

import argparse

import numpy as np

from particleflow.io.case_file import build_simulation, load_case

EXAMPLE = "examples/sloshing_coarse.toml"


def modes(column, row, rng):
    """name -> xi (n x 2) from the particles' lattice column and row indices."""
    zero = np.zeros(column.size)
    checker = (-1.0) ** (column + row)
    return {
        "checkerboard, along x": np.stack([checker, zero], 1),
        "checkerboard, along z": np.stack([zero, checker], 1),
        "columns compressed (x by column)": np.stack([(-1.0) ** column, zero], 1),
        "rows compressed (z by row)": np.stack([zero, (-1.0) ** row], 1),
        "rows sheared (x by row)": np.stack([(-1.0) ** row, zero], 1),
        "columns sheared (z by column)": np.stack([zero, (-1.0) ** column], 1),
        "random": rng.uniform(-1.0, 1.0, (column.size, 2)),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default=EXAMPLE)
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    parser.add_argument("--speed", type=float, default=0.0, help="uniform fluid speed, m/s")
    args = parser.parse_args(argv)
    case = load_case(args.case, ["motion.amplitude=0", "time.end=1", "output.every=1",
                                 "components.shifting.type=fickian"] + args.set)
    sim = build_simulation(case)
    sim.step()
    spacing = sim.settings.spacing
    rest = sim.state.position.copy()
    sim.state.velocity[:] = 0.0
    sim.state.velocity[sim.fluid, 0] = args.speed
    x, z = rest[:, 0], rest[:, 1]
    inside = sim.fluid & (x > 0.1) & (x < 0.7) & (z > 0.05) & (z < 0.15)
    column = np.floor(x / spacing).astype(int)
    row = np.floor(z / spacing).astype(int)
    print(f"shifting: {sim.shifting.name} {sim.shifting.parameters}, fluid speed {args.speed} m/s")
    print(f"{'mode':36s}{'dr . xi / xi^2 per step':>26s}")
    for name, xi in modes(column, row, np.random.default_rng(0)).items():
        sim.state.position[:] = rest
        perturbation = 1e-4 * spacing * xi * inside[:, None]
        sim.state.position += perturbation
        shift = sim.shifting.displacement(sim)
        gain = (shift[inside] * perturbation[inside]).sum() / (perturbation[inside] ** 2).sum()
        print(f"{name:36s}{gain:+26.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
