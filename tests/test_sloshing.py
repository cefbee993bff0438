"""The paper's sloshing case: the examples build, and a short forced run writes a full folder."""

from __future__ import annotations

import meshio
import numpy as np
import pytest

from particleflow.io.case_file import build_simulation, load_case
from particleflow.io.runner import read_probes, run_case

from cases import EXAMPLES

#: the coarse example at 20 mm and dt = 1 ms, about one excitation period (1.17 s)
ONE_PERIOD = ["case.spacing=0.02", "geometry.tank.height=0.5", "geometry.tank.fill_depth=0.24",
              "time.dt=1e-3", "time.end=1.2", "output.every=0.1", "output.progress_every=0"]


@pytest.mark.parametrize("path", sorted(p.relative_to(EXAMPLES).as_posix()
                                        for p in EXAMPLES.rglob("*.toml")
                                        if "studies" not in p.parts))
def test_every_example_validates_and_builds(path):
    """Every example case file (the study files are tests/test_study_spec.py's)."""
    sim = build_simulation(load_case(EXAMPLES / path))
    assert sim.state.count > 0


def test_the_paper_case_has_the_paper_particle_count():
    # the paper: 14,312 particles, 12,338 of them water (its depth is 250 mm, ours 248 mm),
    # with one wall layer and two dummy layers, as its preset lays them out
    paper = build_simulation(load_case(EXAMPLES / "sloshing.toml", ["scheme.preset=paper"]))
    assert paper.state.count == 14386 and int(paper.fluid.sum()) == 12400
    # the defaults' 2.8 l0 gradient: two carrying layers and two dummies, the same water
    sim = build_simulation(load_case(EXAMPLES / "sloshing.toml"))
    assert sim.state.count == 15064 and int(sim.fluid.sum()) == 12400


@pytest.fixture(scope="module")
def one_period(tmp_path_factory):
    case = load_case(EXAMPLES / "sloshing_coarse.toml", ONE_PERIOD)
    return case, run_case(case, tmp_path_factory.mktemp("sloshing"), progress=False)


def test_forced_run_folder_has_probes_plots_and_snapshots(one_period):
    case, result = one_period
    folder = result.folder
    probes = read_probes(folder)
    assert {"P1", "P2", "P3", "right_wall", "left_wall"} <= set(probes)
    assert probes["time"][-1] == pytest.approx(1.2)
    for name in ("pressure.png", "elevation.png", "snapshots.png"):
        assert (folder / "plots" / name).stat().st_size > 10_000
    snapshots = sorted((folder / "snapshots").glob("*.vtu"))
    assert len(snapshots) == 13
    assert meshio.read(snapshots[-1]).points.shape[0] == result.simulation.state.count


def test_forced_run_pressures_are_finite_and_bounded(one_period):
    case, result = one_period
    probes = read_probes(result.folder)
    scale = 1000.0 * 9.81 * 0.24
    for name in ("P1", "P2", "P3"):
        assert np.all(np.isfinite(probes[name]))
        assert probes[name].min() >= 0.0 and probes[name].max() < 5 * scale
    # the forcing moves water up the walls: the gauges see the surface rise and fall
    assert probes["right_wall"].max() > 0.24 + 0.02 and probes["right_wall"].min() < 0.24
