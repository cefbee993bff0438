"""Where in the tank a forced run's response departs from linear in the amplitude.

    python tools/nonlinear_field.py runs/split4mm --time 1.0 --cell 0.04

Reads the snapshots of a ``tools/linear_forcing.py --split --keep DIR`` run (DIR/forced at A,
DIR/half at A/2, DIR/still) at ``--time``, averages each run's fluid particles' dynamic
pressure p - rho g (d - z) over square cells of the tank frame (the tank's displacement taken
off), and prints the non-linear part R(A) - 2 R(A/2) = forced - 2 half + still by cell (Pa, top
row first) beside the same of the non-linear potential flow
(particleflow.analysis.nonlinear_sloshing) at the cells' centres. Potential flow's part is
mirror-symmetric (even in A); an antisymmetric part of a run is odd in A and not linear, which
no quadratic physics makes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from particleflow.analysis.linear_sloshing import DEPTH, WIDTH
from particleflow.analysis.nonlinear_sloshing import simulate
from particleflow.io.run_folder import RunFolder

DENSITY, GRAVITY = 1000.0, 9.81


def forcing(run: Path) -> tuple[float, float]:
    """A forced run's harmonic motion: (amplitude in m, omega in rad/s)."""
    motion = RunFolder(run).manifest()["components"]["motion"]
    return float(motion["amplitude"]), float(motion["omega"])


def cell_means(run: Path, time: float, cell: float) -> np.ndarray:
    """The fluid's dynamic pressure averaged by cell (rows bottom up; NaN where empty)."""
    import meshio

    amplitude, omega = forcing(run)
    mesh = meshio.read(RunFolder(run).snapshot_at(time))
    fluid = mesh.point_data["kind"] == 0
    x = mesh.points[fluid, 0] - amplitude * (1.0 - np.cos(omega * time))
    z = mesh.points[fluid, 1]
    dynamic = mesh.point_data["pressure"][fluid] - DENSITY * GRAVITY * (DEPTH - z)
    columns, rows = int(round(WIDTH / cell)), int(round(DEPTH / cell))
    i = np.clip((x / cell).astype(int), 0, columns - 1)
    j = np.clip((z / cell).astype(int), 0, rows - 1)
    total, count = np.zeros((rows, columns)), np.zeros((rows, columns))
    np.add.at(total, (j, i), dynamic)
    np.add.at(count, (j, i), 1.0)
    return np.where(count > 0, total / np.maximum(count, 1.0), np.nan)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("keep", type=Path, help="DIR of linear_forcing.py --split --keep DIR")
    parser.add_argument("--time", type=float, required=True, help="s, a snapshot's time")
    parser.add_argument("--cell", type=float, default=0.04, help="m (default 0.04)")
    args = parser.parse_args(argv)
    if args.cell <= 0.0:
        parser.error("--cell must be positive")
    try:
        fields = [cell_means(args.keep / name, args.time, args.cell)
                  for name in ("forced", "half", "still")]
        amplitude, omega = forcing(args.keep / "forced")
    except (OSError, ValueError, KeyError) as error:
        parser.error(str(error))
    run_part = fields[0] - 2.0 * fields[1] + fields[2]
    rows, columns = run_part.shape
    centres = [((c + 0.5) * args.cell, (r + 0.5) * args.cell)
               for r in range(rows) for c in range(columns)]
    end = args.time + 0.01
    full, half = (simulate(WIDTH, DEPTH, a, omega, end, probes=centres, modes=96)
                  for a in (amplitude, 0.5 * amplitude))
    k = int(np.argmin(np.abs(full.time - args.time)))
    theory_part = (full.pressure[k] - 2.0 * half.pressure[k]).reshape(rows, columns)

    def show(title, field):
        print(title)
        for r in range(rows - 1, -1, -1):
            print(" ".join(f"{v:5.1f}" if np.isfinite(v) else "    ." for v in field[r]))

    show(f"# the run's R(A) - 2 R(A/2) at t = {args.time} s, A = {amplitude} m, cells of "
         f"{args.cell * 1e3:g} mm (Pa, top row first)", run_part)
    show("# the non-linear potential flow's", theory_part)
    mirrored = run_part[:, ::-1]
    symmetric = np.nanmean(np.abs(run_part + mirrored)) / 2.0
    antisymmetric = np.nanmean(np.abs(run_part - mirrored)) / 2.0
    print(f"# the run's part: mirror-symmetric half {symmetric:.2f} Pa, antisymmetric half "
          f"{antisymmetric:.2f} Pa (mean magnitudes over the cells)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
