"""Run one case into a run folder: manifest, snapshots, probe and step CSVs, progress lines."""

from __future__ import annotations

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
from .manifest import build_manifest, dumps, probe_notices
from .plots import plot_run
from .probe_table import read_probes  # noqa: F401  (re-exported: the run folder's reader)
from .checkpoint import latest_checkpoint, restore_checkpoint, write_checkpoint
from .run_folder import RunFolder, check_folder, clock, prepare_folder, remove_temporaries
from .run_lock import run_lock
from .snapshots import SnapshotSeries, snapshot_mesh
from .tables import Table, header_of, keep_rows_up_to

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


def recorded_case(manifest: dict, added: dict | None = None) -> Case:
    """The case a run folder's manifest describes, with ``added`` overrides on top: its case
    text, its overrides, and the component tables it recorded when the run started (a package
    whose defaults changed since would otherwise rebuild it with other models)."""
    from .case_file import case_from_text, override_mapping

    pinned = {f"components.{family}": table
              for family, table in manifest.get("components", {}).items()
              if family != "motion" and isinstance(table, dict)}
    return case_from_text(manifest["case_text"],
                          {**override_mapping(manifest.get("overrides", {})), **pinned,
                           **(added or {})},
                          source=manifest.get("case_source", "<manifest>"))


def resume_run(folder: str | Path, progress: bool = True, stream=None,
               overrides=()) -> RunResult:
    """Go on with the run in ``folder`` from its newest readable checkpoint to its end time.

    ``overrides`` (``path=value`` strings or a mapping) may change the health options, the
    output and the end time (e.g. go on past a CFL stop with ``health.on_cfl=warn``); anything
    else would not be the same run. They are added to the run's own overrides, so a later
    resume keeps them, and the manifest records what ran. The models are the ones the
    manifest recorded when the run started, whatever the package's defaults are now."""
    from ..core.errors import CaseError
    from .case_file import override_mapping

    folder = Path(folder)
    try:
        manifest = RunFolder(folder).manifest()
        if not isinstance(manifest.get("case_text"), str):
            raise KeyError("case_text")
    except (CaseError, KeyError, TypeError, AttributeError):
        raise CaseError("--resume", f"{folder} holds no readable run (manifest.json)") from None
    added = override_mapping(overrides)
    for path in added:
        if not path.startswith(RESUME_OVERRIDABLE):
            raise CaseError(path, "a resumed run may only change "
                                  + ", ".join(RESUME_OVERRIDABLE))
    return run_case(recorded_case(manifest, added), folder, progress=progress, stream=stream,
                    resume=True, resume_overrides=added)


def _resumed(case, sim, run_folder, resume_overrides) -> dict:
    """Put the newest readable checkpoint into ``sim``, cut the tables back to its step, and
    return the manifest with the resume recorded."""
    from ..core.errors import CaseError

    found = latest_checkpoint(run_folder.path)
    if found is None:
        raise CaseError("--resume", f"{run_folder.checkpoints_dir} holds no readable "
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
        keep_rows_up_to(table, sim.state.step)
    return manifest


def _checked_step(sim, health, stream, run_folder, manifest) -> None:
    """One step and the health checks after it; a failure leaves the state for a look."""
    from ..core.errors import SimulationError

    try:
        sim.step()
        for warning in health.check(sim):
            if sum(health.warnings.values()) <= WARNINGS_SHOWN:
                stream.write(f"warning: {warning}\n")
    except SimulationError as error:
        _write_failed_state(run_folder.path, sim)
        manifest["error"] = str(error)
        raise
    except Exception as error:  # a fault of the code, not of the case: keep what a report needs
        _write_failed_state(run_folder.path, sim)
        manifest["error"] = (f"internal error at step {sim.state.step + 1} (t = "
                             f"{sim.state.time:.6g} s): {type(error).__name__}: {error}; the "
                             f"run folder keeps its last checkpoint and failed_state.vtu")
        raise


def _write_manifest(run_folder, manifest) -> None:
    try:
        write_atomic(run_folder.manifest_path, dumps(manifest))
    except OSError:
        try:  # a full disk has no room for a second copy: overwrite the old one in place
            run_folder.manifest_path.write_text(dumps(manifest))
        except OSError:
            pass  # nothing can be written; the error raised says why


class _Recorder:
    """What a run writes as it goes: a row of each table per step, snapshots every
    ``output.every`` s, checkpoints every ``output.checkpoint_every`` s of simulated and
    ``output.checkpoint_wall_every`` s of wall time, the tables flushed every second."""

    def __init__(self, run_folder, sim, output, resume: bool):
        dt = sim.settings.dt
        self.run_folder = run_folder
        self.snapshots = (SnapshotSeries(run_folder.path, resume_at=sim.state.time if resume
                                         else None) if output["snapshots"] else None)
        self.snapshot_every = max(1, int(round(output["every"] / dt)))
        self.checkpoint_steps = (max(1, int(round(output["checkpoint_every"] / dt)))
                                 if output["checkpoint_every"] > 0 else 0)
        self.wall_every = output["checkpoint_wall_every"]
        self.kept = output["checkpoints_kept"]
        names = [p.name for p in sim.probes]
        self.probes = Table(run_folder.probes_path, ["step", "time"] + names, append=resume)
        # a run folder written before a column was added keeps its own columns on resume
        self.step_columns = (header_of(run_folder.steps_path, STEP_COLUMNS) if resume
                             else STEP_COLUMNS)
        self.steps = Table(run_folder.steps_path, self.step_columns, append=resume)
        self.last_flush = self.last_checkpoint = time.perf_counter()

    def record_start(self, sim) -> None:
        sim.read_probes()
        self.probes.row([0, 0.0] + [repr(v) for v in sim.probe_values])
        if self.snapshots:
            self.snapshots.write(sim.state)

    def record(self, sim, step_ms: float) -> None:
        state, info = sim.state, sim.solve_info
        self.probes.row([state.step, repr(state.time)] + [repr(v) for v in sim.probe_values])
        row = {"step": state.step, "time": repr(state.time), "ms_per_step": f"{step_ms:.3f}",
               "ppe_iterations": info.iterations if info else 0,
               "ppe_residual": f"{info.residual:.3e}" if info else "nan",
               "surface": int(state.surface.sum()), "escaped": int(sim.removed.size)}
        self.steps.row([row.get(column, "") for column in self.step_columns])
        if self.snapshots and state.step % self.snapshot_every == 0:
            sim.boundary.show_pressure(sim)  # walls that carry none show the fluid's
            self.snapshots.write(state)

    def checkpoint(self, sim) -> None:
        self.probes.flush(), self.steps.flush()  # the tables reach the checkpoint's step first
        write_checkpoint(self.run_folder.path, sim, keep=self.kept)

    def checkpoint_if_due(self, sim) -> None:
        now = time.perf_counter()
        if ((self.checkpoint_steps and sim.state.step % self.checkpoint_steps == 0)
                or (self.wall_every > 0 and now - self.last_checkpoint >= self.wall_every)):
            self.checkpoint(sim)
            self.last_checkpoint = now
        if now - self.last_flush > 1.0:
            self.probes.flush(), self.steps.flush()
            self.last_flush = now

    def close(self) -> None:
        for table in (self.probes, self.steps):
            try:
                table.close()
            except OSError:
                pass  # the disk is full: the resume cuts the tables back to its checkpoint


def run_case(case: Case, out: str | Path, progress: bool = True, overwrite: bool = False,
             stream=None, resume: bool = False, resume_overrides=None) -> RunResult:
    """Run ``case`` into the folder ``out``; with ``resume``, go on from its last checkpoint.

    Checkpoints every ``output.checkpoint_every`` s of simulated time and every
    ``output.checkpoint_wall_every`` s of wall time; SIGINT or SIGTERM writes one, flushes the
    tables and raises :class:`RunInterrupted`; a failing step keeps the last checkpoint, writes
    ``failed_state.vtu`` and re-raises. One run at a time writes a folder
    (:func:`~particleflow.io.run_lock.run_lock`): another one still writing ``out`` is a
    CaseError here, before anything of its is touched.
    """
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
        for notice in probe_notices(sim):
            stream.write(f"note: {notice}\n")
    with run_lock(out):  # one writer: a second run into this folder is refused, not mixed in
        return _write_run(case, sim, Path(out), progress, overwrite, stream, resume,
                          resume_overrides, registry)


def _write_run(case, sim, out, progress, overwrite, stream, resume, resume_overrides,
               registry) -> RunResult:
    """The run itself, under the folder's lock (:func:`run_case`)."""
    from ..core.errors import CaseError, RunInterrupted

    folder = prepare_folder(out, overwrite=overwrite, resume=resume)
    run_folder = RunFolder(folder)
    output = case.values["output"]
    manifest = (_resumed(case, sim, run_folder, resume_overrides) if resume
                else build_manifest(case, sim, registry))
    manifest["status"] = "running"
    write_atomic(run_folder.manifest_path, dumps(manifest))
    meter = Progress(sim.steps_total, output["progress_every"] if progress else 0.0, stream)
    health = Health.from_case(case.values["health"])
    started = time.perf_counter()
    recorder = _Recorder(run_folder, sim, output, resume)
    step_ms = 0.0
    status = "failed"
    try:
        with single_threaded_blas(), _Signals() as signals:
            if not resume:
                recorder.record_start(sim)
            while not sim.finished:
                tick = time.perf_counter()
                _checked_step(sim, health, stream, run_folder, manifest)
                step_ms = (time.perf_counter() - tick) * 1e3
                recorder.record(sim, step_ms)
                recorder.checkpoint_if_due(sim)
                meter.update(sim, step_ms)
                if signals.caught:
                    recorder.checkpoint(sim)
                    status = "interrupted"
                    raise RunInterrupted(
                        f"stopped by {signals.caught} at step {sim.state.step} (t = "
                        f"{sim.state.time:.6g} s); checkpoint written. Resume with: "
                        f"particleflow run --resume {folder}", signals.caught, folder)
            status = "finished"
    except OSError as error:  # disk full, a read-only or vanished folder: say so, keep the run
        manifest["error"] = f"cannot write the run folder: {error.strerror or error}"
        raise CaseError("--out", f"cannot write to {folder} ({error.strerror or error}, "
                                 f"{error.filename or 'a table'}); the run stopped at step "
                                 f"{sim.state.step}. Once there is room: particleflow run "
                                 f"--resume {folder}") from None
    finally:
        recorder.close()
        remove_temporaries(folder)
        manifest.update(status=status, health_warnings=dict(health.warnings),
                        escaped_particles=int(sim.removed.size), steps=int(sim.state.step),
                        end_time_reached=float(sim.state.time))
        manifest["wall_seconds"] = (manifest.get("wall_seconds", 0.0) if resume else 0.0) \
            + time.perf_counter() - started
        _write_manifest(run_folder, manifest)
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
