"""Studies on Dask distributed: a tiny study runs, a rerun does no work, one failing case
leaves the others alone, and --scheduler runs on a separately started scheduler."""

from __future__ import annotations

import io
import json
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from particleflow.cli import main
from particleflow.study.execute import finished_before, run_one, run_study
from particleflow.study.spec import load_study
from particleflow.study.table import read_table

from cases import TINY_DAM_BREAK

distributed = pytest.importorskip("distributed")

#: a tenth of a second of the tiny dam break, no snapshots or run plots: each case ~1 s
BASE = TINY_DAM_BREAK.replace("end = 0.5", "end = 0.1") + "snapshots = false\nplots = false\n"


def write_study(folder: Path, body: str, name: str = "tiny") -> Path:
    (folder / "base.toml").write_text(BASE)
    path = folder / f"{name}.toml"
    path.write_text(f'[study]\nname = "{name}"\nbase = "base.toml"\n' + body)
    return path


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0")
    with distributed.Client(cluster) as connected:
        yield connected
    cluster.close()


def test_two_case_study_writes_table_and_plots_and_a_rerun_does_no_work(tmp_path, client):
    path = write_study(tmp_path, 'include_base = false\n[swaps]\n'
                                 '"components.collision" = ["koshizuka", "none"]\n')
    out = tmp_path / "out"
    shown = io.StringIO()
    # progress every 0.1 s: the wait for the first case times out several times first
    first = run_study(load_study(path), out, client=client, progress_every=0.1, stream=shown)
    lines = shown.getvalue().splitlines()
    assert lines[0] == "study tiny: 2 cases, 0 finished before, 2 to run"
    assert any("0/2 done" in line and "2 running" in line for line in lines)
    assert "2/2 done (0 failed), 0 running, 0 queued" in lines[-1]
    assert sorted(first.ran) == ["collision=koshizuka", "collision=none"] and not first.failed
    rows = read_table(out / "results.csv")
    assert [r["status"] for r in rows] == ["finished", "finished"]
    for row in rows:
        assert float(row["peak_corner_Pa"]) > 0.0 and float(row["ms_per_step"]) > 0.0
        assert float(row["mean_ppe_iterations"]) >= 1.0
        assert (out / "cases" / row["id"] / "probes.csv").exists()
    assert (out / "plots" / "histories.png").stat().st_size > 0
    assert "collision=none" in (out / "plots" / "ablation.md").read_text()
    manifests = {p: p.stat().st_mtime_ns for p in out.glob("cases/*/manifest.json")}
    again = run_study(load_study(path), out, client=client, progress=False)
    assert again.ran == [] and sorted(again.skipped) == sorted(first.ran)
    assert {p: p.stat().st_mtime_ns for p in out.glob("cases/*/manifest.json")} == manifests
    assert [r["status"] for r in read_table(out / "results.csv")] == ["finished", "finished"]
    # report only, from the folders: one case's run folder gone makes it pending, no work done
    (out / "results.csv").unlink()
    (out / "plots" / "ablation.md").unlink()
    shutil.rmtree(out / "cases" / "collision=none")
    report = run_study(load_study(path), out, client=None, progress=False, run=False)
    assert report.ran == [] and report.skipped == ["collision=koshizuka"]
    assert [r["status"] for r in read_table(out / "results.csv")] == ["finished", "pending"]
    assert "| collision=none | pending |" in (out / "plots" / "ablation.md").read_text()


def test_a_failing_case_is_in_the_table_and_the_other_finishes(tmp_path, client):
    # dt = 0.02 s is forty times the base's: the Courant number passes 1 at step 6 (t = 0.12 s),
    # and with the health check set to stop the case fails there (with the paper's models the
    # particles also scattered at step 9; the default models survive the 0.2 s)
    path = write_study(tmp_path, 'include_base = false\n[set]\n"time.end" = 0.2\n'
                                 '"health.on_cfl" = "stop"\n'
                                 '[grid]\n"time.dt" = [5.0e-4, 0.02]\n')
    out = tmp_path / "out"
    result = run_study(load_study(path), out, client=client, progress=False)
    rows = {r["id"]: r for r in read_table(out / "results.csv")}
    assert rows["dt=0.0005"]["status"] == "finished"
    assert rows["dt=0.02"]["status"] == "failed" and result.failed == ["dt=0.02"]
    assert "SimulationError" in rows["dt=0.02"]["error"]
    assert "Traceback" in (out / "cases" / "dt=0.02" / "error.txt").read_text()
    # a rerun leaves the finished case alone and tries the failed one again
    again = run_study(load_study(path), out, client=client, progress=False)
    assert again.skipped == ["dt=0.0005"] and again.ran == ["dt=0.02"]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_scheduler_option_runs_on_a_separately_started_scheduler(tmp_path):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    scheduler = subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", str(port),
                                         "--no-dashboard"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                               "--nthreads", "1", "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        with distributed.Client(address, timeout="60s") as probe:
            probe.wait_for_workers(1, timeout=60)
        path = write_study(tmp_path, '[grid]\n"fluid.density" = [998.0]\n', name="remote")
        out = tmp_path / "out"
        assert main(["study", str(path), "--out", str(out), "--scheduler", address,
                     "--quiet"]) == 0
        rows = read_table(out / "results.csv")
        assert [(r["id"], r["status"]) for r in rows] == [("base", "finished"),
                                                         ("density=998", "finished")]
        asked = json.loads((out / "cases" / "density=998" / "study_case.json").read_text())
        assert asked["overrides"] == {"fluid.density": 998.0}
    finally:
        for process in (worker, scheduler):
            process.terminate()
        for process in (worker, scheduler):
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()


def test_a_rerun_resumes_an_unfinished_case_from_its_checkpoint(tmp_path, client):
    path = write_study(tmp_path, 'include_base = false\n[set]\n'
                                 '"output.checkpoint_every" = 0.05\n'
                                 '[grid]\n"fluid.density" = [1000.0]\n')
    out = tmp_path / "out"
    run_study(load_study(path), out, client=client, progress=False)
    folder = out / "cases" / "density=1000"
    whole = (folder / "probes.csv").read_text()
    # as a worker lost at t = 0.075 s would leave it: status running, checkpoint of step 100
    manifest = json.loads((folder / "manifest.json").read_text())
    manifest["status"] = "running"
    (folder / "manifest.json").write_text(json.dumps(manifest))
    (folder / "checkpoints" / "step_000000200.npz").unlink()
    again = run_study(load_study(path), out, client=client, progress=False)
    assert again.ran == ["density=1000"]
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["status"] == "finished" and manifest["resumed"][0]["from_step"] == 100
    assert (folder / "probes.csv").read_text() == whole


def test_a_case_counts_as_finished_by_what_its_manifest_says_it_ran(tmp_path):
    # a worker with other defaults once ran the same overrides at another PPE tolerance: the
    # folder must not pass for the case the study asks for
    path = write_study(tmp_path, 'include_base = false\n[grid]\n"fluid.density" = [1000.0]\n')
    case = load_study(path).cases[0]
    folder = tmp_path / "case"
    folder.mkdir()
    values = json.loads(json.dumps(case.case.values, default=str))
    (folder / "manifest.json").write_text(json.dumps({"status": "finished", "case": values}))
    assert finished_before(folder, case)
    values["components"]["linear_solver"]["tolerance"] = 1e-3
    (folder / "manifest.json").write_text(json.dumps({"status": "finished", "case": values}))
    assert not finished_before(folder, case)


def test_a_worker_that_validates_a_case_differently_refuses_to_run_it(tmp_path):
    path = write_study(tmp_path, 'include_base = false\n[grid]\n"fluid.density" = [1000.0]\n')
    study = load_study(path)
    case = study.cases[0]
    record = {"id": case.id, "fingerprint": "0" * 16}
    row = run_one(study.base_text, str(study.base_path), case.overrides, str(tmp_path / "c"),
                  record, study.metrics)
    assert row["status"] == "failed" and "validates the case differently" in row["error"]
    assert not (tmp_path / "c" / "probes.csv").exists()


def test_a_local_study_cluster_listens_on_loopback_only():
    import psutil

    from particleflow.study.execute import _client

    def listening():
        processes = [psutil.Process()] + psutil.Process().children(recursive=True)
        return {(c.laddr.ip, c.laddr.port) for p in processes
                for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}

    before = listening()  # other tests' servers in this process are not the cluster's
    client, cluster = _client(None, 1)
    try:
        opened = listening() - before
        assert opened and all(ip in ("127.0.0.1", "::1") for ip, _ in opened), opened
        assert "127.0.0.1" in client.dashboard_link
    finally:
        client.close()
        cluster.close()


@pytest.mark.parametrize("scheduler", ["not a url", "tcp://127.0.0.1:9"])
def test_an_unreachable_or_bad_scheduler_and_no_workers_are_case_errors(scheduler):
    from particleflow.core.errors import CaseError
    from particleflow.study.execute import _client

    with pytest.raises(CaseError, match="--scheduler"):
        _client(scheduler, None, timeout="2s")
    with pytest.raises(CaseError, match="--workers"):
        _client(None, -1)


def test_runs_made_by_hand_are_adopted_as_the_cases_they_ran(tmp_path, capsys):
    path = write_study(tmp_path, 'include_base = false\n[grid]\n"fluid.density" = [1000.0, 1100.0]\n')
    hand = tmp_path / "hand"
    assert main(["run", str(tmp_path / "base.toml"), "--out", str(hand), "--quiet",
                 "--set", "fluid.density=1100.0"]) == 0
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out), "--report", "--adopt", str(hand)]) == 0
    assert "1 run folder(s) taken in as cases: density=1100" in capsys.readouterr().err
    linked = out / "cases" / "density=1100"
    assert linked.is_symlink() and linked.resolve() == hand.resolve()
    rows = {r["id"]: r for r in read_table(out / "results.csv")}
    assert rows["density=1100"]["status"] == "finished" and rows["density=1000"]["status"] == "pending"
    assert float(rows["density=1100"]["peak_corner_Pa"]) > 0.0
    # the same run again is no change; a run of other values, a second run of one case and a
    # case the folder already holds are refused before anything is linked
    assert main(["study", str(path), "--out", str(out), "--report", "--adopt", str(hand)]) == 0
    values = json.loads((hand / "manifest.json").read_text())
    other = tmp_path / "other"
    other.mkdir()
    values["case"]["fluid"]["density"] = 1200.0
    (other / "manifest.json").write_text(json.dumps(values))
    twin = tmp_path / "twin"
    shutil.copytree(hand, twin)
    capsys.readouterr()
    assert main(["study", str(path), "--out", str(out), "--report", "--adopt", str(other)]) == 2
    assert "matches none of the 2 cases of study 'tiny'" in capsys.readouterr().err
    assert main(["study", str(path), "--out", str(out), "--report", "--adopt", str(twin)]) == 2
    assert "already holds case 'density=1100'" in capsys.readouterr().err
    fresh = tmp_path / "fresh"
    assert main(["study", str(path), "--out", str(fresh), "--report", "--adopt", str(hand),
                 str(twin)]) == 2
    assert "is already taken from" in capsys.readouterr().err
    assert not (fresh / "cases" / "density=1100").exists()
    assert main(["study", str(path), "--out", str(fresh), "--report", "--adopt",
                 str(tmp_path / "none")]) == 2
    assert "holds no readable run" in capsys.readouterr().err
