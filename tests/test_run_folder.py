"""A run writes only its own files: a folder that is not a run's is refused, and --overwrite
removes what a run wrote and nothing else (never through a symbolic link)."""

from __future__ import annotations

import pytest

from particleflow.core.errors import CaseError
from particleflow.io.case_file import case_from_text
from particleflow.io.run_folder import clear_owned, prepare_folder
from particleflow.io.run_lock import LOCK_NAME
from particleflow.io.runner import run_case
from particleflow.io.snapshots import read_index

from cases import TINY_DAM_BREAK


def _case(*overrides):
    return case_from_text(TINY_DAM_BREAK, ["output.plots=false", *overrides])


def test_a_plain_run_refuses_a_folder_that_holds_files_but_no_run(tmp_path):
    # the reported loss: checkpoints/ of a folder without manifest.json was deleted
    out = tmp_path / "u"
    (out / "checkpoints").mkdir(parents=True)
    (out / "checkpoints" / "e.pt").write_text("w")
    (out / "probes.csv").write_text("mine")
    with pytest.raises(CaseError, match="not empty and holds no run"):
        run_case(_case("time.end=0.001"), out, progress=False)
    assert (out / "checkpoints" / "e.pt").read_text() == "w"
    assert (out / "probes.csv").read_text() == "mine"


def test_out_at_a_file_is_refused(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    for overwrite in (False, True):
        with pytest.raises(CaseError, match="is a file"):
            prepare_folder(target, overwrite=overwrite)
    assert target.read_text() == "x"


def test_overwrite_removes_only_the_run_layout_and_never_follows_a_link(tmp_path):
    out, elsewhere = tmp_path / "run", tmp_path / "elsewhere"
    (out / "checkpoints").mkdir(parents=True)
    elsewhere.mkdir()
    (elsewhere / "step_000000001.npz").write_text("not the run's")
    (out / "snapshots").symlink_to(elsewhere, target_is_directory=True)
    (out / "manifest.json").write_text("{}")
    (out / "checkpoints" / "step_000000010.npz").write_text("old")
    (out / "checkpoints" / "e.pt").write_text("user")
    (out / "notes.txt").write_text("user")
    prepare_folder(out, overwrite=True)
    assert (elsewhere / "step_000000001.npz").read_text() == "not the run's"
    assert not (out / "snapshots").exists()  # the link itself is gone, its target kept
    assert not (out / "manifest.json").exists()
    assert not (out / "checkpoints" / "step_000000010.npz").exists()
    assert (out / "checkpoints" / "e.pt").read_text() == "user"
    assert (out / "notes.txt").read_text() == "user"
    assert clear_owned(out) == 0


def test_a_shorter_rerun_leaves_no_stale_snapshots_and_keeps_other_files(tmp_path):
    out = tmp_path / "run"
    run_case(_case("time.end=0.1"), out, progress=False)
    (out / "notes.txt").write_text("user")
    assert len(list((out / "snapshots").glob("*.vtu"))) == 3
    with pytest.raises(CaseError, match="already holds a run"):
        run_case(_case("time.end=0.05"), out, progress=False)
    run_case(_case("time.end=0.05"), out, progress=False, overwrite=True)
    listed = {name for _, name in read_index(out)}
    written = {f"snapshots/{p.name}" for p in (out / "snapshots").glob("*.vtu")}
    assert written == listed and len(listed) == 2
    assert (out / "notes.txt").read_text() == "user"


def test_a_checkpoint_of_another_case_is_refused_on_resume(tmp_path):
    from particleflow.io.runner import resume_run

    one, other = tmp_path / "one", tmp_path / "other"
    run_case(_case("time.end=0.01", "output.checkpoint_every=0.005"), one, progress=False)
    run_case(_case("time.end=0.01", "output.checkpoint_every=0.005",
                   "geometry.blocks.0.size=[0.146, 0.146]"), other, progress=False)
    for checkpoint in (one / "checkpoints").glob("*.npz"):
        checkpoint.unlink()
    for checkpoint in (other / "checkpoints").glob("*.npz"):
        checkpoint.rename(one / "checkpoints" / checkpoint.name)
    with pytest.raises(CaseError, match="--resume"):
        resume_run(one, progress=False, overrides=["time.end=0.02"])


@pytest.mark.parametrize("damage", ["indices", "indptr", "step", "shape"])
def test_a_crafted_checkpoint_is_refused_not_crashed_on(tmp_path, damage):
    import numpy as np

    from particleflow.io.checkpoint import checkpoints, read_checkpoint
    from particleflow.io.runner import resume_run

    folder = tmp_path / "run"
    run_case(_case("time.end=0.01", "output.checkpoint_every=0.005"), folder, progress=False)
    for path in checkpoints(folder):
        arrays = read_checkpoint(path)
        if damage == "indices":
            arrays["neighbors.indices"] = arrays["neighbors.indices"] + np.uint32(10**6)
        elif damage == "indptr":
            arrays["neighbors.indptr"] = arrays["neighbors.indptr"][::-1].copy()
        elif damage == "step":
            arrays["state.step"] = np.asarray(-5)
        else:
            arrays["state.position"] = arrays["state.position"][:-1]
        with open(path, "wb") as handle:
            np.savez(handle, **arrays)
    with pytest.raises(CaseError, match="--resume"):
        resume_run(folder, progress=False, overrides=["time.end=0.02"])


def test_a_full_disk_stops_the_run_cleanly_and_the_resume_goes_on(tmp_path, monkeypatch):
    import errno
    import json

    from particleflow.io import snapshots
    from particleflow.io.runner import resume_run

    settings = ("time.end=0.04", "output.every=0.01", "output.checkpoint_every=0.005")
    whole = tmp_path / "whole"
    run_case(_case(*settings), whole, progress=False)
    real_write, calls = snapshots.SnapshotSeries.write, []

    def full_disk(series, state):
        calls.append(state.step)
        if len(calls) == 4:  # a temporary snapshot half written, then no space
            (series.folder / "snapshots" / f".snapshot_{state.step:07d}.tmp.vtu").write_text("x")
            raise OSError(errno.ENOSPC, "No space left on device", "snapshot")
        return real_write(series, state)

    folder = tmp_path / "run"
    monkeypatch.setattr(snapshots.SnapshotSeries, "write", full_disk)
    with pytest.raises(CaseError, match="No space left on device"):
        run_case(_case(*settings), folder, progress=False)
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["status"] == "failed" and "No space left" in manifest["error"]
    # no temporary left (the one-writer lock is not one: it stays, released)
    assert not [p for p in folder.rglob(".*") if p.is_file() and p.name != LOCK_NAME]
    monkeypatch.setattr(snapshots.SnapshotSeries, "write", real_write)
    resume_run(folder, progress=False)
    assert (folder / "probes.csv").read_bytes() == (whole / "probes.csv").read_bytes()


def test_the_run_folder_reads_a_run_and_names_its_layout(tmp_path):
    from particleflow.io.case_file import case_from_text
    from particleflow.io.run_folder import RunFolder
    from particleflow.io.runner import run_case

    from cases import TINY_DAM_BREAK

    result = run_case(case_from_text(TINY_DAM_BREAK, ["time.end=0.05", "output.plots=true"]),
                      tmp_path / "run", progress=False)
    run = RunFolder(result.folder)
    assert run.exists() and run.manifest()["status"] == "finished"
    assert run.probes()["time"][-1] == pytest.approx(0.05)
    assert run.steps()["step"][-1] == 100 and "escaped" in run.steps()
    assert [t for t, _ in run.snapshots()] == pytest.approx([0.0, 0.05])
    assert all(path.is_file() for _, path in run.snapshots())
    assert run.plot("pressure").is_file() and run.checkpoints_dir == run.path / "checkpoints"


def test_the_run_folder_reads_a_folder_an_older_version_wrote(tmp_path):
    import json

    from particleflow.io.run_folder import RunFolder

    # a manifest without the later keys (stages, escaped_particles), steps.csv without the
    # escaped column: read as they are
    (tmp_path / "manifest.json").write_text(json.dumps(
        {"status": "finished", "case": {"case": {"name": "old"}}, "case_text": ""}))
    (tmp_path / "steps.csv").write_text(
        "step,time,ms_per_step,ppe_iterations,ppe_residual,surface\n1,0.001,2.0,3,1e-9,10\n")
    (tmp_path / "probes.csv").write_text("step,time,P1\n0,0.0,0.0\n1,0.001,12.5\n")
    run = RunFolder(tmp_path)
    assert run.manifest().get("escaped_particles", 0) == 0
    assert "escaped" not in run.steps() and run.steps()["surface"][0] == 10
    assert run.probes()["P1"].tolist() == [0.0, 12.5] and run.snapshots() == []


@pytest.mark.parametrize("content", [None, "{not json", "[1, 2]", '{"status": "finished"}'])
def test_a_folder_that_is_not_a_run_is_refused_clearly(tmp_path, content):
    from particleflow.core.errors import CaseError
    from particleflow.io.run_folder import RunFolder

    if content is not None:
        (tmp_path / "manifest.json").write_text(content)
    with pytest.raises(CaseError, match="holds no readable run"):
        RunFolder(tmp_path).manifest()


def test_snapshot_at_finds_the_snapshot_of_a_time_and_names_the_nearest_otherwise(tmp_path):
    from particleflow.io.run_folder import RunFolder

    (tmp_path / "snapshots.pvd").write_text(
        '<VTKFile type="Collection"><Collection>'
        '<DataSet timestep="0.0" part="0" file="snapshots/snapshot_0000000.vtu"/>'
        '<DataSet timestep="0.02" part="0" file="snapshots/snapshot_0000200.vtu"/>'
        '</Collection></VTKFile>')
    folder = RunFolder(tmp_path)
    assert folder.snapshot_at(0.02) == tmp_path / "snapshots/snapshot_0000200.vtu"
    with pytest.raises(ValueError, match="nearest 0.02 s"):
        folder.snapshot_at(0.03)
