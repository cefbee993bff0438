"""Run one case into a run folder: manifest, snapshots, probe and step CSVs, progress lines."""

from __future__ import annotations

import csv
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ..core.registry import default_registry
from ..solver.simulation import single_threaded_blas
from .atomic import write_atomic
from .case_file import Case, build_simulation
from .manifest import build_manifest, dumps
from .plots import plot_run
from .probe_table import read_probes  # noqa: F401  (re-exported: the run folder's reader)
from .snapshots import SnapshotSeries

STEP_COLUMNS = ("step", "time", "ms_per_step", "ppe_iterations", "ppe_residual", "surface")


@dataclass
class RunResult:
    folder: Path
    steps: int
    wall_seconds: float
    simulation: object


class Progress:
    """One line every ``every`` wall seconds: step, time, ms per step, PPE iterations, time left."""

    def __init__(self, total_steps: int, every: float, stream=sys.stderr):
        self.total, self.every, self.stream = total_steps, every, stream
        self.started = self.last = time.perf_counter()
        self.first_step = None

    def update(self, sim, step_ms: float, force: bool = False) -> None:
        now = time.perf_counter()
        if self.first_step is None:
            # the first step carries the compile or cache-load time: the rate starts after it
            self.first_step, self.started, self.last = sim.state.step, now, now
            return
        if not force and (self.every <= 0 or now - self.last < self.every):
            return
        self.last = now
        done = sim.state.step - self.first_step
        rate = (now - self.started) / max(done, 1)
        left = rate * (self.total - sim.state.step)
        iters = sim.solve_info.iterations if sim.solve_info else 0
        self.stream.write(
            f"step {sim.state.step:>8d}/{self.total}  t = {sim.state.time:.4f} s  "
            f"{step_ms:7.1f} ms/step  PPE {iters:3d} it  left {_clock(left)}\n")
        self.stream.flush()


def _clock(seconds: float) -> str:
    seconds = int(max(seconds, 0))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


def prepare_folder(out: Path, overwrite: bool) -> Path:
    out = Path(out)
    if (out / "manifest.json").exists() and not overwrite:
        from ..core.errors import CaseError

        raise CaseError("--out", f"{out} already holds a run; choose another folder or pass "
                                 f"--overwrite")
    out.mkdir(parents=True, exist_ok=True)
    return out


def run_case(case: Case, out: str | Path, progress: bool = True, overwrite: bool = False,
             stream=sys.stderr) -> RunResult:
    registry = default_registry()
    folder = prepare_folder(Path(out), overwrite)
    sim = build_simulation(case)
    manifest = build_manifest(case, sim, registry)
    write_atomic(folder / "manifest.json", dumps(manifest))
    output = case.values["output"]
    snapshots = SnapshotSeries(folder) if output["snapshots"] else None
    snapshot_every = max(1, int(round(output["every"] / sim.settings.dt)))
    meter = Progress(sim.steps_total, output["progress_every"] if progress else 0.0, stream)
    started = time.perf_counter()
    names = [p.name for p in sim.probes]
    with open(folder / "probes.csv", "w", newline="") as probe_file, \
            open(folder / "steps.csv", "w", newline="") as step_file, single_threaded_blas():
        probe_csv, step_csv = csv.writer(probe_file), csv.writer(step_file)
        probe_csv.writerow(["step", "time"] + names)
        step_csv.writerow(STEP_COLUMNS)
        sim.read_probes()
        probe_csv.writerow([0, 0.0] + [repr(v) for v in sim.probe_values])
        if snapshots:
            snapshots.write(sim.state)
        last_flush = time.perf_counter()
        status = "failed"
        try:
            while not sim.finished:
                tick = time.perf_counter()
                sim.step()
                step_ms = (time.perf_counter() - tick) * 1e3
                state = sim.state
                probe_csv.writerow([state.step, repr(state.time)]
                                   + [repr(v) for v in sim.probe_values])
                info = sim.solve_info
                step_csv.writerow([state.step, repr(state.time), f"{step_ms:.3f}",
                                   info.iterations if info else 0,
                                   f"{info.residual:.3e}" if info else "nan",
                                   int(state.surface.sum())])
                if snapshots and state.step % snapshot_every == 0:
                    snapshots.write(state)
                if time.perf_counter() - last_flush > 1.0:
                    probe_file.flush(), step_file.flush()
                    last_flush = time.perf_counter()
                meter.update(sim, step_ms)
            status = "finished"
        finally:
            probe_file.flush(), step_file.flush()
            manifest["status"] = status
            manifest["steps"] = int(sim.state.step)
            manifest["end_time_reached"] = float(sim.state.time)
            manifest["wall_seconds"] = time.perf_counter() - started
            write_atomic(folder / "manifest.json", dumps(manifest))
    if progress:
        meter.update(sim, step_ms if sim.state.step else 0.0, force=True)
    if output["plots"]:
        plot_run(folder)
    return RunResult(folder, sim.state.step, time.perf_counter() - started, sim)
