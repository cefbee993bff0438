"""Median cost per time step, by stage, of the MPS pipeline on a benchmark case.

    python benchmarks/step_cost.py                # dam break, ~13,400 particles
    python benchmarks/step_cost.py --steps 500 --warmup 10
    python benchmarks/step_cost.py --case sloshing  # the paper's case, 14,386 particles
    python benchmarks/step_cost.py --case sloshing_coarse  # 8 mm, the studies' base case
    python benchmarks/step_cost.py --case sloshing --checkpoint RUN   # from RUN's last checkpoint
    python benchmarks/step_cost.py --case sloshing --load 1          # next to one busy process

``--scaling`` times the dam break at l0 = 6, 4, 3 and 2 mm (about 6,000 to 49,000 particles),
the mean per step of each (every step counted), and prints the fitted exponent of cost ~ N^p.

``--checkpoint`` times a representative stretch instead of the first steps from rest (the
cheapest of a run): a run folder of the same case (its newest checkpoint) or one checkpoint
file, e.g. one written in the violent stage by ``particleflow run examples/sloshing.toml
--set checkpoint.every=0.5``. ``--load N`` starts N processes that keep one core busy each
for the timed steps (a user's laptop is rarely quiet; a study runs cases side by side), so the
figure says how the step holds up next to other work.

The dam break is the one PolyMPS is timed on: tank 1.608 m x 0.6 m inner (1.61 m rounded down to
a whole number of spacings), water 0.6 m x 0.3 m at the left wall, l0 = 0.004 m, dt = 2e-4 s,
one wall layer and two dummy layers, with PolyMPS's quasi-compressibility alpha = 1e-6 1/Pa
solved by Jacobi-CG. The paper's incompressible PPE is
``--set scheme.compressibility=0 --set components.linear_solver.type=amg-cg``.
The last line is machine-readable: ``particles=N steps=S total_ms_per_step=X``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numba

from particleflow.io.case_file import build_simulation, case_from_text, load_case
from particleflow.io.checkpoint import latest_checkpoint, read_checkpoint, restore_checkpoint
from particleflow.scheme.simulation import single_threaded_blas

DAM_BREAK = """
[case]
name = "benchmark_dam_break"
spacing = 0.004
[time]
dt = 2.0e-4
end = 10.0
[scheme]
compressibility = 1.0e-6
[components.linear_solver]
type = "cg"
[geometry.tank]
width = 1.608
height = 0.6
[[geometry.blocks]]
origin = [0.0, 0.0]
size = [0.6, 0.3]
"""

#: the paper's sloshing case exactly as examples/sloshing.toml gives it (l0 = 4 mm, dt = 1e-4 s)
SLOSHING = Path(__file__).resolve().parents[1] / "examples" / "sloshing.toml"

#: the coarse one (l0 = 8 mm, dt = 2e-4 s), the base of the example studies
SLOSHING_COARSE = SLOSHING.with_name("sloshing_coarse.toml")

CASES = {"dam_break": DAM_BREAK, "sloshing": SLOSHING, "sloshing_coarse": SLOSHING_COARSE}

#: the issue's stage names, and the pipeline entries that make each up
GROUPS = {
    "neighbours": ("neighbors",),
    "explicit part": ("move_walls", "explicit", "collision"),
    "density": ("density",),
    "surface": ("surface",),
    "PPE assembly": ("ppe_assembly",),
    "preconditioner setup": ("preconditioner",),
    "solve": ("solve",),
    "correction": ("correction",),
    "probes": ("probes",),
}


#: a competitor: one core kept busy in pure Python until it is killed
BUSY = "while True:\n    pass\n"


@contextmanager
def competing_load(count: int):
    """``count`` busy processes for the duration of the block."""
    busy = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(count)]
    try:
        yield
    finally:
        for process in busy:
            process.kill()
            process.wait()


def start_from_checkpoint(sim, source: str) -> None:
    """Restore a checkpoint file, or a run folder's newest checkpoint, into ``sim``."""
    path = Path(source)
    if path.is_dir():
        found = latest_checkpoint(path)
        if found is None:
            raise SystemExit(f"--checkpoint: {path} holds no readable checkpoint")
        path, arrays = found
    else:
        arrays = read_checkpoint(path)
    try:
        restore_checkpoint(sim, arrays)
    except ValueError as error:
        raise SystemExit(f"--checkpoint: {path}: {error}") from None


#: the dam break's spacings for --scaling: every length of the case a whole number of each
SCALING_SPACINGS = (0.006, 0.004, 0.003, 0.002)


def time_steps(sim, warmup: int, steps: int, load: int = 0):
    """Per-step stage seconds (with "total") and PPE iterations of ``steps`` steps after
    ``warmup`` untimed ones, next to ``load`` busy processes."""
    rows: list[dict[str, float]] = []
    iterations: list[int] = []
    with single_threaded_blas():
        for _ in range(warmup):
            sim.step()
        with competing_load(load):
            for _ in range(steps):
                start = time.perf_counter()
                seconds = sim.step()
                seconds["total"] = time.perf_counter() - start
                rows.append(seconds)
                iterations.append(sim.solve_info.iterations)
    return rows, iterations


def scaling(args) -> int:
    import numpy as np

    print(f"{'l0 (mm)':>8}{'particles':>11}{'mean ms/step':>14}{'median':>10}")
    counts, means = [], []
    for spacing in SCALING_SPACINGS:
        case = case_from_text(DAM_BREAK, [f"case.spacing={spacing}", *args.set])
        sim = build_simulation(case)
        rows, _ = time_steps(sim, args.warmup, args.steps, args.load)
        totals = [r["total"] * 1e3 for r in rows]
        counts.append(sim.state.count)
        means.append(statistics.fmean(totals))
        print(f"{spacing * 1e3:>8.1f}{sim.state.count:>11}{means[-1]:>14.2f}"
              f"{statistics.median(totals):>10.2f}", flush=True)
    exponent = np.polyfit(np.log(counts), np.log(means), 1)[0]
    print(f"fitted exponent (mean ms per step ~ N^p): p = {exponent:.3f}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", choices=sorted(CASES), default="dam_break")
    parser.add_argument("--steps", type=int, default=500, help="timed steps (>= 200)")
    parser.add_argument("--warmup", type=int, default=10, help="untimed steps first")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                        help="case override, e.g. components.linear_solver.type=cg")
    parser.add_argument("--checkpoint", metavar="PATH",
                        help="start from this checkpoint (file, or a run folder's newest)")
    parser.add_argument("--load", type=int, default=0, metavar="N",
                        help="busy competing processes during the timed steps")
    parser.add_argument("--scaling", action="store_true",
                        help="the dam break at four sizes, and the fitted exponent")
    args = parser.parse_args(argv)
    if args.scaling:
        return scaling(args)
    source = CASES[args.case]
    case = (load_case(source, args.set) if isinstance(source, Path)
            else case_from_text(source, args.set))
    sim = build_simulation(case)
    if args.checkpoint:
        start_from_checkpoint(sim, args.checkpoint)
    started = sim.state.time
    lists = sim.neighbor_lists
    rows, iterations = time_steps(sim, args.warmup, args.steps, args.load)
    pressure_total = [r["pressure"] for r in rows]
    print(f"# {args.case}: {sim.state.count} particles ({int(sim.fluid.sum())} fluid), "
          f"{args.steps} steps after {args.warmup} warm-up, from t = {started:.3f} s to "
          f"{sim.state.time:.3f} s")
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {sys.version.split()[0]}, numba {numba.get_num_threads()} threads "
          f"({numba.threading_layer()} layer), {args.load} competing processes; overrides: "
          f"{args.set or 'none'}")
    print(f"{'stage':<22}{'median ms':>10}")
    for label, keys in GROUPS.items():
        median = statistics.median(sum(r.get(k, 0.0) for k in keys) for r in rows) * 1e3
        print(f"{label:<22}{median:>10.2f}")
    other = statistics.median(r["pressure"] - r.get("ppe_assembly", 0) - r.get("preconditioner", 0)
                              - r.get("solve", 0) for r in rows) * 1e3
    print(f"{'(PPE other)':<22}{other:>10.2f}")
    total = statistics.median(r["total"] for r in rows) * 1e3
    print(f"{'total':<22}{total:>10.2f}")
    mean = statistics.fmean(r["total"] for r in rows) * 1e3
    print(f"{'total (mean)':<22}{mean:>10.2f}   (the mean counts the steps that rebuild the AMG "
          f"hierarchy)")
    print(f"PPE iterations: median {statistics.median(iterations):.0f}, "
          f"max {max(iterations)}; pressure stage median "
          f"{statistics.median(pressure_total) * 1e3:.2f} ms")
    # a skin's searches fall on some steps only: their mean is what a run pays
    neighbours = statistics.fmean(sum(r.get(k, 0.0) for k in GROUPS["neighbours"])
                                  for r in rows) * 1e3
    print(f"neighbour searches: {lists.searches} in {lists.calls} calls (warm-up included; "
          f"skin {sim.settings.neighbor_skin / sim.settings.spacing:g} l0); neighbours mean "
          f"{neighbours:.2f} ms")
    print(f"particles={sim.state.count} steps={args.steps} total_ms_per_step={total:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
