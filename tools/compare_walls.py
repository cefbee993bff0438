"""The same case with different boundary models, side by side: each probe's mean over windows of
time and the scatter of its step-to-step change there (raw values, every step).

    python tools/compare_walls.py examples/sloshing_coarse.toml --set case.spacing=0.016 \
        --set time.dt=4e-4 --set geometry.tank.fill_depth=0.24 --set time.end=2 \
        --set motion.type=roll --set motion.amplitude=0.05 --set motion.omega=3 \
        --boundaries mirror wall-dummy --probes P1 P2

Runs in memory (no run folder), one thread for BLAS around the solver.
"""

from __future__ import annotations

import argparse

import numpy as np

from particleflow.io.case_file import build_simulation, load_case
from particleflow.scheme.simulation import single_threaded_blas


def probe_history(case_path: str, overrides: list[str], names: list[str]):
    """Time and the named probes' values after every step."""
    sim = build_simulation(load_case(case_path, [*overrides, "output.progress_every=0"]))
    known = [p.name for p in sim.probes]
    missing = [name for name in names if name not in known]
    if missing:
        raise SystemExit(f"no probe {missing}; the case has {known}")
    columns = [known.index(name) for name in names]
    times, values = [], []
    with single_threaded_blas():
        while not sim.finished:
            sim.step()
            times.append(sim.state.time)
            values.append([sim.probe_values[c] for c in columns])
    return np.array(times), np.array(values)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    parser.add_argument("--boundaries", nargs="+", default=["mirror", "wall-dummy"])
    parser.add_argument("--probes", nargs="+", default=["P1"])
    parser.add_argument("--window", type=float, default=0.2, help="window length (s)")
    args = parser.parse_args(argv)
    runs = {name: probe_history(args.case, [*args.set, f"components.boundary.type={name}"],
                                args.probes) for name in args.boundaries}
    times = next(iter(runs.values()))[0]
    header = ["window (s)"] + [f"{probe} mean, {name}" for probe in args.probes
                               for name in args.boundaries] + [
        f"{probe} step change scatter, {name}" for probe in args.probes
        for name in args.boundaries]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    start = 0.0
    while start < times[-1] - 1e-12:
        cells = [f"{start:.2f}-{start + args.window:.2f}"]
        means, scatters = [], []
        for k in range(len(args.probes)):
            for name in args.boundaries:
                t, values = runs[name]
                inside = (t >= start) & (t < start + args.window)
                means.append(f"{values[inside, k].mean():.1f}")
                scatters.append(f"{np.std(np.diff(values[inside, k])):.1f}")
        print("| " + " | ".join(cells + means + scatters) + " |")
        start += args.window


if __name__ == "__main__":
    main()
