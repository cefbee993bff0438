"""Run a study's cases as Dask distributed tasks, one case per task, one run folder per case.

A local cluster by default (one worker process per core, one thread each: a case is already
compiled code and owns its core), or any running scheduler by address. The study folder:

    DIR/cases/<case id>/     a run folder, as ``particleflow run`` writes it, plus
                             study_case.json (what the study asked for) and, if it failed,
                             error.txt (the traceback)
    DIR/results.csv          one row per case, rewritten (atomically) whenever a case ends
    DIR/plots/               the study's plots

A rerun skips every case whose folder holds a finished run of the same case (same
fingerprint of its validated values), resumes an unfinished one from its last checkpoint, and
runs the rest from the start. One failing case never stops the
others: its error goes into its row. With ``--scheduler`` the workers write the run folders,
so DIR must be a path the workers see (a shared file system).
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from ..core.errors import CaseError
from ..io.atomic import write_atomic
from ..io.run_folder import RunFolder, clock
from .folders import FAILED, FINISHED, PENDING, case_folder
from .spec import Study, StudyCase, values_fingerprint
from .table import write_table

def finished_before(folder: Path, case: StudyCase) -> bool:
    """A finished run of exactly this case is already in its folder: judged by what the run's
    manifest says it ran, not by what the study asked for, since a worker with other code
    (another version, other defaults) may have validated the same overrides differently."""
    try:
        manifest = RunFolder(folder).manifest()
    except CaseError:
        return False
    return (manifest.get("status") == FINISHED
            and values_fingerprint(manifest.get("case", {})) == case.fingerprint)


def run_one(base_text: str, base_source: str, overrides: dict, folder: str,
            record: dict, metrics: dict) -> dict:
    """One case, on a worker: run it into ``folder`` and return its metrics, or its error.

    Exceptions are caught here, so a failing case comes back as a row like any other."""
    import numba

    from ..analysis.run_metrics import run_metrics
    from ..io.runner import resume_run, run_case
    from .spec import case_with_overrides

    numba.set_num_threads(1)  # one case per core; the worker's other cases queue behind it
    folder_path = Path(folder)
    folder_path.mkdir(parents=True, exist_ok=True)
    resumable = _resumable(folder_path, record["fingerprint"])
    (folder_path / "error.txt").unlink(missing_ok=True)
    write_atomic(folder_path / "study_case.json", json.dumps(record, indent=1, default=str))
    started = time.perf_counter()
    try:
        if resumable:
            resume_run(folder_path, progress=False)
        else:
            case = case_with_overrides(base_text, base_source, overrides)
            if values_fingerprint(case.values) != record["fingerprint"]:
                raise CaseError(
                    "", "this worker validates the case differently from the study's client "
                    f"(fingerprint {values_fingerprint(case.values)} against "
                    f"{record['fingerprint']}): it runs another version of particleflow or of "
                    "a plugin; give every worker the client's")
            run_case(case, folder_path, progress=False, overwrite=True)
        return {"status": FINISHED, **run_metrics(folder_path, **metrics)}
    except Exception as error:  # noqa: BLE001 - any failure of one case becomes its row
        write_atomic(folder_path / "error.txt", traceback.format_exc())
        return {"status": FAILED, "error": f"{type(error).__name__}: {error}",
                "wall_seconds": time.perf_counter() - started}


def _resumable(folder: Path, fingerprint: str) -> bool:
    """An unfinished run of this very case (stopped, or its worker lost) with a checkpoint:
    the rerun goes on from there instead of from the start."""
    from ..io.checkpoint import checkpoints

    try:
        manifest = RunFolder(folder).manifest()
    except CaseError:
        return False
    return (manifest.get("status") in ("running", "interrupted")
            and values_fingerprint(manifest.get("case", {})) == fingerprint
            and bool(checkpoints(folder)))


@dataclass
class StudyResult:
    out: Path
    rows: dict[str, dict]
    ran: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)

    @property
    def failed(self) -> list[str]:
        return [i for i, row in self.rows.items() if row["status"] == FAILED]


def _client(scheduler: str | None, workers: int | None, timeout: str = "30s"):
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout=timeout), None
        except (OSError, TimeoutError, ValueError, TypeError) as error:
            raise CaseError("--scheduler", f"no Dask scheduler answered at {scheduler!r}: "
                                           f"{type(error).__name__}: {error}") from None
    if workers is not None and workers < 1:
        raise CaseError("--workers", f"got {workers}; give at least 1")
    # everything on loopback: a local study serves nobody else (":0" put the dashboard on
    # every interface while the link printed said 127.0.0.1)
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                           processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0")
    return Client(cluster), cluster


def run_study(study: Study, out: str | Path, scheduler: str | None = None,
              workers: int | None = None, client=None, progress: bool = True,
              progress_every: float = 30.0, stream=None, run: bool = True) -> StudyResult:
    """Run every case not already finished; write results.csv and the plots. With
    ``run=False`` nothing runs: the table and plots are made from the cases finished so far
    (the others are pending), e.g. to look at a study that is still running elsewhere."""
    from distributed import wait

    stream = stream or sys.stderr
    out = Path(out)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    write_atomic(out / "study.toml", study.source.read_text())
    result = StudyResult(out, {})
    todo = []
    for case in study.cases:
        folder = case_folder(out, case)
        if finished_before(folder, case):
            from ..analysis.run_metrics import run_metrics

            result.rows[case.id] = {"status": FINISHED, **run_metrics(folder, **study.metrics)}
            result.skipped.append(case.id)
        else:
            result.rows[case.id] = {"status": PENDING}
            todo.append(case)
    write_table(out / "results.csv", study, result.rows)
    if progress:
        print(f"study {study.name}: {len(study.cases)} cases, {len(result.skipped)} finished "
              f"before, {len(todo)} to run" if run else
              f"study {study.name}: {len(study.cases)} cases, {len(result.skipped)} finished, "
              f"{len(todo)} not (report only)", file=stream)
    if todo and run:
        own_client = client is None
        cluster = None
        if own_client:
            client, cluster = _client(scheduler, workers)
            if progress:
                print(f"study {study.name}: Dask dashboard at {client.dashboard_link}",
                      file=stream)
        try:
            _run_cases(client, study, out, todo, result, progress, progress_every, stream, wait)
        finally:
            if own_client:
                client.close()
                if cluster is not None:
                    cluster.close()
    from .plots import plot_study

    plot_study(study, out, result.rows)
    return result


def _task_key(study: Study, case: StudyCase) -> str:
    """Unique to what the task will do: Dask gives a new submission under a key it already
    holds the old task's arguments, so the key covers the overrides sent, not only the
    fingerprint the client computed from them."""
    sent = json.dumps(case.overrides, sort_keys=True, default=str)
    digest = hashlib.sha256(sent.encode()).hexdigest()[:12]
    return f"particleflow-{study.name}-{case.id}-{case.fingerprint}-{digest}"


def _run_cases(client, study, out, todo, result, progress, progress_every, stream, wait):
    futures = {}
    for case in todo:
        record = {"id": case.id, "variation": case.variation, "varied": case.varied,
                  "overrides": case.overrides, "fingerprint": case.fingerprint,
                  "study": study.name}
        future = client.submit(run_one, study.base_text, str(study.base_path), case.overrides,
                               str(case_folder(out, case)), record, study.metrics,
                               key=_task_key(study, case),
                               pure=False)
        futures[future] = case
    started = time.perf_counter()
    pending = set(futures)
    last_report = 0.0
    while pending:
        try:
            done, pending = wait(pending, timeout=progress_every,
                                 return_when="FIRST_COMPLETED")
        except TimeoutError:  # nothing ended within progress_every: report, keep waiting
            done = set()
        for future in done:
            case = futures[future]
            try:
                row = future.result()
            except Exception as error:  # noqa: BLE001 - a lost worker, a cancelled task
                row = {"status": FAILED, "error": f"{type(error).__name__}: {error}"}
            result.rows[case.id] = row
            result.ran.append(case.id)
        if done:
            write_table(out / "results.csv", study, result.rows)
        now = time.perf_counter()
        if progress and (done or now - last_report >= progress_every):
            _report(client, study, result, pending, now - started, stream)
            last_report = now


def _report(client, study, result, pending, elapsed, stream) -> None:
    ended = len(result.ran)
    failed = len(result.failed)
    try:
        # a worker holds more tasks than it runs: count at most its threads as running; and
        # only this study's tasks (a shared cluster also runs other clients' studies)
        threads = client.nthreads()
        ours = {future.key for future in pending}
        running = min(len(pending), sum(
            min(sum(1 for key in keys if key in ours), threads.get(worker, 1))
            for worker, keys in client.processing().items()))
    except Exception:  # noqa: BLE001 - the report must never stop a study
        running = 0
    left = ""
    if ended:  # cases end at the cluster's rate, so the rate so far sets the time left
        left = f", about {clock(elapsed / ended * len(pending))} left"
    print(f"study {study.name}: {ended + len(result.skipped)}/{len(study.cases)} done "
          f"({failed} failed), {running} running, {len(pending) - running} queued; "
          f"{clock(elapsed)} elapsed{left}", file=stream, flush=True)
