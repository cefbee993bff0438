"""Health checks: a blown-up run stops with a diagnostic and a non-zero exit, keeps its last
good checkpoint, and resumes from it; soft checks stop or warn as the case asks."""

from __future__ import annotations

import json

import numpy as np
import pytest

from particleflow.cli import main
from particleflow.core.errors import SimulationError
from particleflow.io.case_file import build_simulation, case_from_text
from particleflow.io.checkpoint import checkpoints
from particleflow.io.probe_table import read_probes
from particleflow.solver.health import Health

from cases import TINY_DAM_BREAK


@pytest.fixture
def case_file(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_DAM_BREAK.replace("end = 0.5", "end = 0.3")
                    + "plots = false\nsnapshots = false\n")
    return path


def run(case_file, out, *settings):
    args = ["run", str(case_file), "--out", str(out), "--quiet"]
    for item in settings:
        args += ["--set", item]
    return main(args)


def test_a_blow_up_stops_with_the_diagnostic_and_keeps_the_bad_state(case_file, tmp_path,
                                                                    capsys):
    out = tmp_path / "run"
    # dt 40 times the case's: the column falls through itself within ten steps
    assert run(case_file, out, "time.dt=0.02") == 3
    message = capsys.readouterr().err
    assert "the run failed: step" in message and "t = " in message
    assert "particles" in message
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "failed" and manifest["error"] in message
    assert (out / "failed_state.vtu").stat().st_size > 0


def test_a_cfl_stop_keeps_the_last_checkpoint_and_the_run_resumes_from_it(case_file, tmp_path,
                                                                         capsys):
    out = tmp_path / "run"
    assert run(case_file, out, "health.courant=0.05", "health.on_cfl=stop",
               "output.checkpoint_every=0.05") == 3
    message = capsys.readouterr().err
    assert "above the CFL bound" in message and "Courant number" in message
    stopped = json.loads((out / "manifest.json").read_text())["steps"]
    saved = [int(p.stem.split("_")[1]) for p in checkpoints(out)]
    assert saved and max(saved) < stopped
    assert main(["run", "--resume", str(out), "--quiet", "--set", "health.on_cfl=warn"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "finished" and manifest["health_warnings"]["cfl"] > 0
    table = read_probes(out)
    assert np.isclose(table["time"][-1], 0.3) and np.all(np.diff(table["step"]) == 1)


def test_a_resume_may_not_change_the_steps_or_the_particles(case_file, tmp_path, capsys):
    out = tmp_path / "run"
    assert run(case_file, out, "time.end=0.05", "output.checkpoint_every=0.025") == 0
    assert main(["run", "--resume", str(out), "--set", "time.dt=1e-4"]) == 2
    assert "may only change" in capsys.readouterr().err


@pytest.mark.parametrize("choice, code", [("stop", 3), ("warn", 0)])
def test_a_ppe_that_does_not_converge_stops_or_warns(case_file, tmp_path, capsys, choice, code):
    out = tmp_path / choice
    assert run(case_file, out, "time.end=0.02", "components.linear_solver.max_iterations=1",
               f"health.on_ppe={choice}") == code
    if choice == "stop":
        assert "the PPE did not converge" in capsys.readouterr().err
    else:
        assert json.loads((out / "manifest.json").read_text())["health_warnings"]["ppe"] > 0


def test_a_particle_outside_the_domain_is_named():
    sim = build_simulation(case_from_text(TINY_DAM_BREAK))
    lost = int(np.flatnonzero(sim.fluid)[7])
    sim.state.position[lost] = [50.0, 0.1]
    with pytest.raises(SimulationError, match=f"1 fluid particles left the domain .*#{lost} "
                                              f"at \\(50, 0.1\\)"):
        Health().check(sim)
