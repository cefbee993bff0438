"""How the fluid next to a wall moves along it, and the pressure jump from it to the wall layer.

    python tools/wall_column.py runs/split4mm --times 0.4 0.6 0.8 1.0 1.2 1.4

Reads the snapshots of a ``tools/linear_forcing.py --split --keep DIR`` run (DIR/forced at A,
DIR/half at A/2, DIR/still) and, for the right wall between ``--low`` and ``--high`` above the
floor, prints at each time: the mean vertical displacement of the fluid particles that started
in the column next to the wall, in l0, against the linear potential flow's for the same
particles (free slip: the water slides along the wall); and the mean of the first wall layer's
pressure less that of the fluid particle nearest to it in the same row (corrected by rho g dz):
zero when the wall layer continues the fluid's field.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from particleflow.analysis.linear_sloshing import DEPTH, WIDTH, modal_rates
from particleflow.io.run_folder import RunFolder

from nonlinear_field import forcing  # tools/, beside this file

DENSITY, GRAVITY = 1000.0, 9.81
FLUID, WALL = 0, 1


def _case(run: Path):
    """(amplitude in m, omega in rad/s, spacing in m) of a forced run."""
    amplitude, omega = forcing(run)
    return amplitude, omega, float(RunFolder(run).manifest()["case"]["case"]["spacing"])


def _mesh(run: Path, time: float):
    import meshio

    return meshio.read(RunFolder(run).snapshot_at(time))


def potential_slide(heights, times, amplitude, omega, dt=1e-4):
    """Linear potential flow's vertical displacement at the wall, averaged over ``heights``
    (m above the floor), at ``times``: the integral of phi_z at x = L."""
    t = np.arange(0.0, max(times) + dt, dt)
    rate, _, k, _ = modal_rates(t, WIDTH, DEPTH, amplitude, omega, modes=200)
    modes = np.cumsum(rate, axis=0) * dt  # R_n(t), R_n(0) = 0
    shape = (k * np.cos(k * WIDTH) * np.sinh(np.outer(heights, k)) / np.cosh(k * DEPTH)).mean(0)
    slide = np.cumsum(modes @ shape) * dt
    return np.interp(times, t, slide)


def column(run: Path, times, low, high):
    """(mean slide in l0, wall-layer jump in Pa) at each time, and the column's heights."""
    amplitude, omega, spacing = _case(run)
    start = _mesh(run, 0.0)
    kind, x0, z0 = start.point_data["kind"], start.points[:, 0], start.points[:, 1]
    first = np.where((kind == FLUID) & (x0 > WIDTH - spacing) & (z0 > low) & (z0 < high))[0]
    slides, jumps = [], []
    for time in times:
        mesh = _mesh(run, time)
        x = mesh.points[:, 0] - amplitude * (1.0 - np.cos(omega * time))
        z, pressure, kind = mesh.points[:, 1], mesh.point_data["pressure"], mesh.point_data["kind"]
        slides.append(float(np.mean(z[first] - z0[first])) / spacing)
        layer = np.where((kind == WALL) & (np.abs(x - WIDTH - 0.5 * spacing) < 0.3 * spacing)
                         & (z > low) & (z < high))[0]
        fluid = np.where(kind == FLUID)[0]
        jump = []
        for w in layer:
            row = fluid[np.abs(z[fluid] - z[w]) < 0.5 * spacing]
            if row.size:
                j = row[np.argmax(x[row])]
                jump.append(pressure[w] - pressure[j] - DENSITY * GRAVITY * (z[j] - z[w]))
        jumps.append(float(np.mean(jump)) if jump else float("nan"))
    return np.array(slides), np.array(jumps), z0[first]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("keep", type=Path, help="DIR of linear_forcing.py --split --keep DIR")
    parser.add_argument("--times", type=float, nargs="+", required=True, help="s, snapshots'")
    parser.add_argument("--low", type=float, default=0.03, help="m above the floor")
    parser.add_argument("--high", type=float, default=0.12, help="m above the floor")
    args = parser.parse_args(argv)
    print("| run | quantity | " + " | ".join(f"{t:g} s" for t in args.times) + " |")
    print("|---|---|" + "---|" * len(args.times))
    try:
        for name in ("forced", "half", "still"):
            run = args.keep / name
            slides, jumps, heights = column(run, args.times, args.low, args.high)
            amplitude, omega, spacing = _case(run)
            theory = potential_slide(heights, args.times, amplitude, omega) / spacing
            label = f"{name} (A = {amplitude * 1e3:g} mm)"
            print(f"| {label} | slide (l0) | " + " | ".join(f"{v:.2f}" for v in slides) + " |")
            print(f"| {label} | potential flow's slide (l0) | "
                  + " | ".join(f"{v:.2f}" for v in theory) + " |")
            print(f"| {label} | wall layer - fluid (Pa) | "
                  + " | ".join(f"{v:.1f}" for v in jumps) + " |")
    except (OSError, ValueError, KeyError) as error:
        parser.error(str(error))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
