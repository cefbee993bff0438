"""Run one case into a run folder: manifest, snapshots, probe and step CSVs, progress lines."""

from __future__ import annotations

import csv
import io
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import meshio

from ..registry import default_registry
from ..scheme.health import Health
from ..scheme.simulation import single_threaded_blas
from .atomic import temporary_sibling, write_atomic
from .case_file import Case, build_simulation
from .manifest import build_manifest, dumps
from .plots import plot_run
from .probe_table import read_probes  # noqa: F401  (re-exported: the run folder's reader)
from .checkpoint import latest_checkpoint, restore_checkpoint, write_checkpoint
from .run_folder import RunFolder, check_folder, clock, prepare_folder, remove_temporaries
from .snapshots import SnapshotSeries, snapshot_mesh

WARNINGS_SHOWN = 10  # health warnings printed; all are counted in the manifest
STEP_COLUMNS = ("step", "time", "ms_per_step", "ppe_iterations", "ppe_residual", "surface",
                "escaped")


@dataclass
class RunResult:
    folder: Path
    steps: int
    wall_seconds: float
    simulation: object


class Progress:
    """One line every ``every`` wall seconds: step, time, ms per step, PPE iterations, time left."""

    def __init__(self, total_steps: int, every: float, stream=None):
        self.total, self.every, self.stream = total_steps, every, stream or sys.stderr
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
            f"{step_ms:7.1f} ms/step  PPE {iters:3d} it  left {clock(left)}\n")
        self.stream.flush()


def _header(path: Path) -> tuple[str, ...]:
    """The column names of an existing CSV (the default columns if it has none)."""
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            first = next(csv.reader(handle), None)
    except OSError:
        first = None
    return tuple(first) if first else STEP_COLUMNS


class _Table:
    """A CSV written in whole lines: rows gather in memory and reach the file in one write
    per flush, so a run killed at any moment leaves a file that is valid up to its last line."""

    def __init__(self, path: Path, header, append: bool):
        self.path = path
        self.file = open(path, "a" if append else "w", newline="")
        self.pending = io.StringIO()
        # one line ending for every row, whether written now or kept by a resume
        self.writer = csv.writer(self.pending, lineterminator="\n")
        if not append:
            self.writer.writerow(header)
            self.flush()

    def row(self, values) -> None:
        self.writer.writerow(values)

    def flush(self) -> None:
        text = self.pending.getvalue()
        if text:
            self.file.write(text)
            self.pending.seek(0)
            self.pending.truncate()
        self.file.flush()

    def close(self) -> None:
        try:
            self.flush()
        finally:
            self.file.close()


def _keep_rows_up_to(path: Path, step: int) -> None:
    """Cut a step-indexed CSV back to the rows of steps <= ``step`` (for a resume); a last
    line cut short by a kill is dropped with the rest. Lines are kept byte for byte (read
    without newline translation) and split by the csv module, as they were written."""
    if not path.exists():
        return
    with open(path, newline="", encoding="utf-8") as handle:
        lines = handle.read().splitlines(keepends=True)
    if not lines:
        return
    width = len(next(csv.reader([lines[0]])))
    kept = [lines[0]]
    for line in lines[1:]:
        fields = next(csv.reader([line]), [])
        if not line.endswith("\n") or len(fields) != width:
            break
        try:
            if int(fields[0]) > step:
                break
        except ValueError:
            break
        kept.append(line)
    write_atomic(path, "".join(kept).encode("utf-8"))


class _Signals:
    """SIGINT and SIGTERM set a flag that the step loop reads between steps (only in the
    main thread: a run inside a Dask worker thread keeps the process's handlers)."""

    def __init__(self):
        self.caught: str | None = None
        self._saved = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._saved[sig] = signal.signal(sig, self._catch)
        return self

    def _catch(self, number, frame) -> None:
        self.caught = signal.Signals(number).name

    def __exit__(self, *exc) -> None:
        for sig, handler in self._saved.items():
            signal.signal(sig, handler)


#: what ``--resume --set`` may change: nothing that moves the run's steps or particles
RESUME_OVERRIDABLE = ("health.", "output.", "time.end")


def resume_run(folder: str | Path, progress: bool = True, stream=None,
               overrides=()) -> RunResult:
    """Go on with the run in ``folder`` from its newest readable checkpoint to its end time.

    ``overrides`` (``path=value`` strings or a mapping) may change the health options, the
    output and the end time (e.g. go on past a CFL stop with ``health.on_cfl=warn``); anything
    else would not be the same run. They are added to the run's own overrides, so a later
    resume keeps them, and the manifest records what ran."""
    from ..core.errors import CaseError
    from .case_file import case_from_text, override_mapping

    folder = Path(folder)
    try:
        manifest = RunFolder(folder).manifest()
        text, previous = manifest["case_text"], manifest.get("overrides", {})
    except (CaseError, KeyError, TypeError):
        raise CaseError("--resume", f"{folder} holds no readable run (manifest.json)") from None
    added = override_mapping(overrides)
    for path in added:
        if not path.startswith(RESUME_OVERRIDABLE):
            raise CaseError(path, "a resumed run may only change "
                                  + ", ".join(RESUME_OVERRIDABLE))
    case = case_from_text(text, {**override_mapping(previous), **added},
                          source=manifest.get("case_source", "<manifest>"))
    return run_case(case, folder, progress=progress, stream=stream, resume=True,
                    resume_overrides=added)


def run_case(case: Case, out: str | Path, progress: bool = True, overwrite: bool = False,
             stream=None, resume: bool = False, resume_overrides=None) -> RunResult:
    """Run ``case`` into the folder ``out``; with ``resume``, go on from its last checkpoint.

    Checkpoints every ``output.checkpoint_every`` s of simulated time and every
    ``output.checkpoint_wall_every`` s of wall time; SIGINT or SIGTERM writes one, flushes the
    tables and raises :class:`RunInterrupted`; a failing step keeps the last checkpoint, writes
    ``failed_state.vtu`` and re-raises.
    """
    from ..core.errors import CaseError, RunInterrupted, SimulationError

    stream = stream or sys.stderr
    registry = default_registry()
    check_folder(out, overwrite=overwrite, resume=resume)  # refuse before any work
    sim = build_simulation(case)
    if progress:
        from .case_file import memory_bytes

        state = sim.state
        estimate = memory_bytes(state.count)
        stream.write(f"{state.count:,} particles ({int(sim.fluid.sum()):,} fluid), about "
                     f"{estimate / 1e6:,.0f} MB; {sim.steps_total:,} steps\n")
    folder = prepare_folder(Path(out), overwrite=overwrite, resume=resume)
    run_folder = RunFolder(folder)
    output = case.values["output"]
    names = [p.name for p in sim.probes]
    if resume:
        found = latest_checkpoint(folder)
        if found is None:
            raise CaseError("--resume", f"{folder / 'checkpoints'} holds no readable "
                                        f"checkpoint; run the case again with --overwrite")
        path, arrays = found
        try:
            restore_checkpoint(sim, arrays)
        except (ValueError, KeyError) as error:
            raise CaseError("--resume", f"{path}: {error}") from None
        manifest = run_folder.manifest()
        manifest.setdefault("resumed", []).append(
            {"from_step": int(sim.state.step), "checkpoint": path.name,
             "overrides": dict(resume_overrides or {})})
        # what runs from here on: the case with every override given so far
        manifest["overrides"], manifest["case"] = case.overrides, case.values
        for table in (run_folder.probes_path, run_folder.steps_path):
            _keep_rows_up_to(table, sim.state.step)
    else:
        manifest = build_manifest(case, sim, registry)
    manifest["status"] = "running"
    write_atomic(run_folder.manifest_path, dumps(manifest))
    snapshots = None
    if output["snapshots"]:
        snapshots = SnapshotSeries(folder, resume_at=sim.state.time if resume else None)
    snapshot_every = max(1, int(round(output["every"] / sim.settings.dt)))
    checkpoint_steps = (max(1, int(round(output["checkpoint_every"] / sim.settings.dt)))
                        if output["checkpoint_every"] > 0 else 0)
    wall_every = output["checkpoint_wall_every"]
    meter = Progress(sim.steps_total, output["progress_every"] if progress else 0.0, stream)
    health = Health.from_case(case.values["health"])
    started = time.perf_counter()
    probes = _Table(run_folder.probes_path, ["step", "time"] + names, append=resume)
    # a run folder written before a column was added keeps its own columns on resume
    step_columns = _header(run_folder.steps_path) if resume else STEP_COLUMNS
    steps = _Table(run_folder.steps_path, step_columns, append=resume)
    step_ms = 0.0

    def checkpoint() -> None:
        probes.flush(), steps.flush()  # the tables reach the checkpoint's step first
        write_checkpoint(folder, sim)

    status = "failed"
    try:
        with single_threaded_blas(), _Signals() as signals:
            if not resume:
                sim.read_probes()
                probes.row([0, 0.0] + [repr(v) for v in sim.probe_values])
                if snapshots:
                    snapshots.write(sim.state)
            last_flush = last_checkpoint = time.perf_counter()
            while not sim.finished:
                tick = time.perf_counter()
                try:
                    sim.step()
                    for warning in health.check(sim):
                        if sum(health.warnings.values()) <= WARNINGS_SHOWN:
                            stream.write(f"warning: {warning}\n")
                except SimulationError as error:
                    _write_failed_state(folder, sim)
                    manifest["error"] = str(error)
                    raise
                step_ms = (time.perf_counter() - tick) * 1e3
                state = sim.state
                probes.row([state.step, repr(state.time)] + [repr(v) for v in sim.probe_values])
                info = sim.solve_info
                row = {"step": state.step, "time": repr(state.time),
                       "ms_per_step": f"{step_ms:.3f}",
                       "ppe_iterations": info.iterations if info else 0,
                       "ppe_residual": f"{info.residual:.3e}" if info else "nan",
                       "surface": int(state.surface.sum()), "escaped": int(sim.removed.size)}
                steps.row([row.get(column, "") for column in step_columns])
                if snapshots and state.step % snapshot_every == 0:
                    snapshots.write(state)
                now = time.perf_counter()
                if ((checkpoint_steps and state.step % checkpoint_steps == 0)
                        or (wall_every > 0 and now - last_checkpoint >= wall_every)):
                    checkpoint()
                    last_checkpoint = now
                if now - last_flush > 1.0:
                    probes.flush(), steps.flush()
                    last_flush = now
                meter.update(sim, step_ms)
                if signals.caught:
                    checkpoint()
                    status = "interrupted"
                    raise RunInterrupted(
                        f"stopped by {signals.caught} at step {state.step} (t = "
                        f"{state.time:.6g} s); checkpoint written. Resume with: particleflow "
                        f"run --resume {folder}", signals.caught, folder)
            status = "finished"
    except OSError as error:  # disk full, a read-only or vanished folder: say so, keep the run
        manifest["error"] = f"cannot write the run folder: {error.strerror or error}"
        raise CaseError("--out", f"cannot write to {folder} ({error.strerror or error}, "
                                 f"{error.filename or 'a table'}); the run stopped at step "
                                 f"{sim.state.step}. Once there is room: particleflow run "
                                 f"--resume {folder}") from None
    finally:
        for table in (probes, steps):
            try:
                table.close()
            except OSError:
                pass  # the disk is full: the resume cuts the tables back to its checkpoint
        remove_temporaries(folder)
        manifest["status"] = status
        manifest["health_warnings"] = dict(health.warnings)
        manifest["escaped_particles"] = int(sim.removed.size)
        manifest["steps"] = int(sim.state.step)
        manifest["end_time_reached"] = float(sim.state.time)
        manifest["wall_seconds"] = (manifest.get("wall_seconds", 0.0) if resume else 0.0) \
            + time.perf_counter() - started
        try:
            write_atomic(run_folder.manifest_path, dumps(manifest))
        except OSError:
            try:  # a full disk has no room for a second copy: overwrite the old one in place
                run_folder.manifest_path.write_text(dumps(manifest))
            except OSError:
                pass  # nothing can be written; the error raised says why
    if progress:
        meter.update(sim, step_ms, force=True)
    if output["plots"]:
        plot_run(folder)
    return RunResult(folder, sim.state.step, time.perf_counter() - started, sim)


def _write_failed_state(folder: Path, sim) -> None:
    """The particles as the failing step left them, for a look in ParaView."""
    try:
        target = folder / "failed_state.vtu"
        tmp = temporary_sibling(target)
        meshio.write(tmp, snapshot_mesh(sim.state), file_format="vtu")
        os.replace(tmp, target)
    except Exception:  # noqa: BLE001 - the diagnostic of the failure matters more
        pass
