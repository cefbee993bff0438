"""The command line through a subprocess, as a user runs it."""

from __future__ import annotations

import json
import subprocess
import sys

from cases import TINY_DAM_BREAK


def particleflow(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "particleflow.cli", *args], capture_output=True,
                          text=True, timeout=timeout)


def test_run_writes_a_run_folder_and_shows_progress(tmp_path):
    case = tmp_path / "tiny.toml"
    case.write_text(TINY_DAM_BREAK.replace("progress_every = 0.0", "progress_every = 0.0001"))
    out = tmp_path / "run"
    done = particleflow("run", str(case), "--out", str(out), "--set", "time.end=0.02",
                        "--set", "components.source.type=pnd")
    assert done.returncode == 0, done.stderr
    assert "ms/step" in done.stderr and "PPE" in done.stderr and "left" in done.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["components"]["source"] == {"type": "pnd", "relaxation": 1.0}
    assert manifest["overrides"] == {"time.end": 0.02, "components.source.type": "pnd"}
    assert manifest["steps"] == 40
    again = particleflow("run", str(case), "--out", str(out))
    assert again.returncode == 2 and "--overwrite" in again.stderr
    # plots are drawn at the end of the run and redrawn on request
    assert (out / "plots" / "pressure.png").exists()
    (out / "plots" / "pressure.png").unlink()
    drawn = particleflow("plot", str(out), "--times", "0.01")
    assert drawn.returncode == 0, drawn.stderr
    assert "pressure.png" in drawn.stdout and (out / "plots" / "pressure.png").exists()
    missing = particleflow("plot", str(tmp_path / "nowhere"))
    assert missing.returncode == 2 and "no manifest.json" in missing.stderr
    assert "Traceback" not in missing.stderr


def test_plugins_lists_every_family_name_parameter_and_provider():
    done = particleflow("plugins")
    assert done.returncode == 0, done.stderr
    text = done.stdout
    for family in ("kernel", "gradient", "laplacian", "divergence", "source", "free_surface",
                   "boundary", "collision", "linear_solver", "motion"):
        assert f"{family}:" in text
    assert "nonsingular  [particleflow " in text
    assert "gamma = 0.01" in text
    assert "wendland  [particleflow-wendland" in text
