"""Where a probe's step-to-step noise comes from: its steps sorted by how many surface flags
changed.

    python tools/flag_noise.py examples/sloshing_coarse.toml RUN/checkpoints/step_N.npz \\
        --steps 400 [--probe P1] [--set PATH=VALUE ...]

Resumes the case (with the run's own --set values) from a checkpoint and steps it, reading at
each step the probe's change and how many particles changed their surface, waterline or dry
flag. Prints the mean and median |change| of the probe in four classes of that count, and the
probe's alternation |P_k - (P_k-1 + P_k+1)/2| as read from the fluid alone, the first and the
second wall layer alone and all carriers (so a noisy layer shows as one that alternates more).
docs/validation.md, "What still alternates in the violent stage".
"""

from __future__ import annotations

import argparse

import numpy as np

from particleflow.analysis.run_metrics import alternation as alternation_index
from particleflow.core.state import WALL
from particleflow.io.case_file import build_simulation, load_case
from particleflow.io.checkpoint import read_checkpoint, restore_checkpoint
from particleflow.probes.loops import weighted_average
from particleflow.scheme.simulation import single_threaded_blas

CLASSES = ((0, 0), (1, 2), (3, 4), (5, None))


def _flags(sim) -> np.ndarray:
    state = sim.state
    wall = state.kind == WALL
    return np.stack([state.surface & sim.fluid, sim.waterline, state.surface & wall
                     & ~sim.waterline])


def _layers(sim, probe) -> dict[str, np.ndarray]:
    """Carriers by layer: the wall particles' depth behind the wall nearest the probe point."""
    state, l0 = sim.state, sim.settings.spacing
    wall = state.kind == WALL
    x = probe.position[0]
    outward = 1.0 if x > 0.5 * state.reference_position[:, 0].max() else -1.0
    depth = np.rint((state.reference_position[:, 0] - x) * outward / l0 + 0.5)
    return {"fluid only": sim.fluid, "first wall layer": wall & (depth == 1),
            "second wall layer": wall & (depth == 2), "all carriers": sim.carries}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case")
    parser.add_argument("checkpoint")
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--probe", default="P1")
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    args = parser.parse_args(argv)
    sim = build_simulation(load_case(args.case, args.set + ["output.progress_every=0"]))
    restore_checkpoint(sim, read_checkpoint(args.checkpoint))
    names = [probe.name for probe in sim.probes]
    if args.probe not in names:
        parser.error(f"no probe {args.probe!r} in the case (it has {', '.join(names)})")
    probe = sim.probes[names.index(args.probe)]
    layers = _layers(sim, probe)
    read = {name: [] for name in layers}
    changes, values = [], []
    before = _flags(sim)
    with single_threaded_blas():
        for _ in range(args.steps):
            if sim.finished:
                break
            sim.step()
            flags = _flags(sim)
            changes.append(int((flags != before).sum()))
            before = flags
            values.append(sim.probe_values[names.index(args.probe)])
            point = probe.point(sim)
            for name, mask in layers.items():
                read[name].append(weighted_average(sim.state.position, sim.state.pressure,
                                                   mask, point, probe.radius))
    step = np.abs(np.diff(values))
    counts = np.array(changes[1:])
    begin = sim.state.time - len(values) * sim.settings.dt
    print(f"# {args.probe}, {len(values)} steps from t = {begin:.4f} s")
    print("| flags changed | steps | mean abs change (Pa) | median (Pa) |\n|---|---|---|---|")
    for low, high in CLASSES:
        chosen = (counts >= low) & (counts <= (high if high is not None else counts.max()))
        label = f"{low}" if low == high else (f"{low}-{high}" if high else f"{low} or more")
        if chosen.any():
            print(f"| {label} | {chosen.sum()} | {step[chosen].mean():.1f} | "
                  f"{np.median(step[chosen]):.1f} |")
    print("\n| read from | mean (Pa) | alternation, mean (Pa) | largest (Pa) |\n|---|---|---|---|")
    for name, series in read.items():
        series = np.array(series)
        if series.size < 3 or not layers[name].any():
            continue
        alternation = alternation_index(series)
        print(f"| {name} | {series.mean():.1f} | {alternation.mean():.1f} | "
              f"{alternation.max():.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
