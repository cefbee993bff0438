"""Median cost per time step, by stage, of the MPS pipeline on a benchmark case.

    python benchmarks/step_cost.py                # dam break, ~13,400 particles
    python benchmarks/step_cost.py --steps 500 --warmup 10
    python benchmarks/step_cost.py --case sloshing  # the paper's case, 14,386 particles
    python benchmarks/step_cost.py --case sloshing_coarse  # 8 mm, the studies' base case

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
import sys
import time
from pathlib import Path

from particleflow.io.case_file import build_simulation, case_from_text, load_case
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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", choices=sorted(CASES), default="dam_break")
    parser.add_argument("--steps", type=int, default=500, help="timed steps (>= 200)")
    parser.add_argument("--warmup", type=int, default=10, help="untimed steps first")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                        help="case override, e.g. components.linear_solver.type=cg")
    args = parser.parse_args(argv)
    source = CASES[args.case]
    case = (load_case(source, args.set) if isinstance(source, Path)
            else case_from_text(source, args.set))
    sim = build_simulation(case)
    rows: list[dict[str, float]] = []
    iterations: list[int] = []
    with single_threaded_blas():
        for k in range(args.warmup + args.steps):
            start = time.perf_counter()
            seconds = sim.step()
            seconds["total"] = time.perf_counter() - start
            if k >= args.warmup:
                rows.append(seconds)
                iterations.append(sim.solve_info.iterations)
    pressure_total = [r["pressure"] for r in rows]
    print(f"# {args.case}: {sim.state.count} particles ({int(sim.fluid.sum())} fluid), "
          f"{args.steps} steps after {args.warmup} warm-up, t = {sim.state.time:.3f} s")
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {sys.version.split()[0]}; overrides: {args.set or 'none'}")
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
    print(f"particles={sim.state.count} steps={args.steps} total_ms_per_step={total:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
