"""One writer per run folder: while a run writes a folder, another run, resume or overwrite of
it is refused before it touches a file, and a lock whose process died is no lock."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from particleflow.cli import main
from particleflow.core.errors import CaseError
from particleflow.io.case_file import case_from_text
from particleflow.io.run_lock import LOCK_NAME, run_lock
from particleflow.io.runner import run_case

from cases import TINY_DAM_BREAK


def _case(*overrides):
    return case_from_text(TINY_DAM_BREAK, ["output.plots=false", "output.snapshots=false",
                                           "time.end=0.002", *overrides])


def _files(folder):
    return {p.relative_to(folder): p.read_bytes() for p in folder.rglob("*")
            if p.is_file() and p.name != LOCK_NAME}


def test_a_folder_being_written_refuses_overwrite_resume_and_a_new_run(tmp_path, capsys):
    out = tmp_path / "run"
    run_case(_case(), out, progress=False)
    before = _files(out)
    with run_lock(out):  # another run, as far as the folder can tell
        with pytest.raises(CaseError, match=rf"is being written by another run \(process "
                                            rf"{os.getpid()} on .* since "):
            run_case(_case(), out, progress=False, overwrite=True)
        assert main(["run", "--resume", str(out), "--quiet"]) == 2
        assert "is being written by another run" in capsys.readouterr().err
        assert _files(out) == before  # nothing cleared, nothing appended
    run_case(_case(), out, progress=False, overwrite=True)  # the writer gone: allowed again
    assert (out / "manifest.json").exists() and (out / LOCK_NAME).exists()


def test_a_fresh_folder_with_only_a_lock_file_is_still_empty_for_a_run(tmp_path):
    out = tmp_path / "fresh"
    with run_lock(out):
        pass
    assert [p.name for p in out.iterdir()] == [LOCK_NAME]
    run_case(_case(), out, progress=False)
    assert (out / "probes.csv").exists()


@pytest.mark.skipif(sys.platform == "win32", reason="no SIGKILL")
def test_the_lock_of_a_killed_process_does_not_outlive_it(tmp_path):
    out = tmp_path / "killed"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom particleflow.io.run_lock import run_lock\n"
         f"with run_lock({str(out)!r}):\n    print('held', flush=True)\n    time.sleep(60)\n"],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(CaseError, match=f"process {holder.pid} on"):
            run_case(_case(), out, progress=False)
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    run_case(_case(), out, progress=False)  # no stale lock to remove by hand
    assert (out / "manifest.json").exists()
