"""Whole runs checked against numbers: still water (rho g h) and a dam break."""

from __future__ import annotations

import meshio
import numpy as np
import pytest

from particleflow.core.state import FLUID
from particleflow.io.case_file import build_simulation, case_from_text, load_case
from particleflow.io.runner import read_probes, run_case

from cases import EXAMPLES, TINY_DAM_BREAK


def _inside_tank(position, kind, width, height, spacing):
    """No fluid particle has passed the centre line of a wall layer (half a spacing beyond the
    wall surface: a compressed particle may touch the surface, not cross the wall), nor risen
    more than 10 spacings above the open tank."""
    fluid = position[kind == FLUID]
    half = 0.5 * spacing
    return (np.all(fluid[:, 0] > -half) and np.all(fluid[:, 0] < width + half)
            and np.all(fluid[:, 1] > -half) and np.all(fluid[:, 1] < height + 10 * spacing))


@pytest.fixture(scope="module", params=[["scheme.compressibility=0"],
                                        ["scheme.compressibility=1e-6"],
                                        ["components.boundary.type=extrapolated"]],
                ids=["incompressible", "quasi-compressible", "extrapolated-wall"])
def still_water(tmp_path_factory, request):
    # the quasi-compressible PPE and the extrapolated wall must also come to rest at rho g h,
    # uncompressed
    case = load_case(EXAMPLES / "hydrostatic.toml", ["output.snapshots=false",
                                                     "output.progress_every=0"] + request.param)
    return case, run_case(case, tmp_path_factory.mktemp("still"), progress=False)


def test_still_water_bottom_pressure_is_hydrostatic(still_water):
    case, result = still_water
    probes = read_probes(result.folder)
    depth = case.values["geometry"]["tank"]["fill_depth"]
    expected = case.values["fluid"]["density"] * 9.81 * depth
    settled = probes["time"] >= 0.5
    mean = probes["bottom"][settled].mean()
    assert abs(mean - expected) <= 0.05 * expected


def test_still_water_stays_in_the_tank_and_flat(still_water):
    case, result = still_water
    sim, tank = result.simulation, case.values["geometry"]["tank"]
    spacing = case.spacing
    assert _inside_tank(sim.state.position, sim.state.kind, tank["width"], tank["height"],
                        spacing)
    fluid = sim.state.position[sim.state.kind == FLUID]
    top_row = tank["fill_depth"] - 0.5 * spacing
    # the surface height at x: the highest particle within one spacing of x (windows overlap, so
    # a particle drifting sideways never leaves a gap), at every lattice column of the tank
    columns = (np.arange(round(tank["width"] / spacing)) + 0.5) * spacing
    tops = np.array([fluid[np.abs(fluid[:, 0] - x) < spacing, 1].max() for x in columns])
    assert np.all(np.abs(tops - top_row) <= 2 * spacing)
    assert int((sim.state.kind == FLUID).sum()) == fluid.shape[0]


def test_still_water_keeps_its_volume(still_water):
    # incompressible: the fluid's centroid stays at d/2 (measured: 0.04-0.12 mm of 100 mm with
    # the default and the paper's PPE)
    case, result = still_water
    sim, depth = result.simulation, case.values["geometry"]["tank"]["fill_depth"]
    fluid = sim.state.position[sim.state.kind == FLUID]
    assert abs(fluid[:, 1].mean() - 0.5 * depth) < 0.005 * depth


@pytest.fixture(scope="module")
def dam_break(tmp_path_factory):
    case = case_from_text(TINY_DAM_BREAK)
    return case, run_case(case, tmp_path_factory.mktemp("dam"), progress=False)


def test_dam_break_front_advances_monotonically(dam_break):
    case, result = dam_break
    front = read_probes(result.folder)["front"]
    spacing, width = case.spacing, case.values["geometry"]["tank"]["width"]
    # until the surge reaches the far wall; its leading particle jitters by far less than l0
    arrived = np.flatnonzero(front > width - spacing)
    assert arrived.size, "the surge never reached the far wall"
    surge = front[: arrived[0]]
    assert np.all(surge >= np.maximum.accumulate(surge) - 0.1 * spacing)
    assert surge[-1] > surge[0] + 20 * spacing


def test_dam_break_keeps_every_particle_in_the_tank_through_the_impact(dam_break):
    # the surge hits the far wall at t = 0.29 s; from about 0.4 s the jet up that wall throws
    # single particles high above the open tank with every model set (docs/validation.md),
    # which the health check removes once they leave the domain: the snapshots until 0.4 s
    case, result = dam_break
    tank = case.values["geometry"]["tank"]
    snapshots = sorted((result.folder / "snapshots").glob("*.vtu"))
    for path in snapshots[:9]:  # t = 0, 0.05, ..., 0.4 s
        mesh = meshio.read(path)
        assert _inside_tank(mesh.points[:, :2], mesh.point_data["kind"], tank["width"],
                            tank["height"], case.spacing), path.name
    assert np.isfinite(result.simulation.state.position).all()
    assert result.simulation.removed.size <= 0.01 * (result.simulation.state.kind == FLUID).sum()


def test_dam_break_run_folder(dam_break):
    import json

    case, result = dam_break
    folder = result.folder
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["status"] == "finished"
    assert manifest["components"]["kernel"]["type"] == "nonsingular"
    assert manifest["components"]["source"] == {"type": "divergence"}
    assert "numba" in manifest["versions"] and manifest["case_text"] == case.text
    series = sorted((folder / "snapshots").glob("*.vtu"))
    assert len(series) == 11  # t = 0, 0.05, ..., 0.5
    mesh = meshio.read(series[-1])
    assert mesh.points.shape[0] == result.simulation.state.count
    for name in ("velocity", "pressure", "number_density", "kind", "surface"):
        assert name in mesh.point_data
    assert np.allclose(mesh.points[:, :2], result.simulation.state.position)
    pvd = (folder / "snapshots.pvd").read_text()
    assert pvd.count("<DataSet") == len(series)
    probes = read_probes(folder)
    assert probes["step"].size == result.steps + 1 and {"front", "corner"} <= set(probes)


def test_two_runs_of_one_case_are_identical_to_the_last_bit(tmp_path):
    series = []
    for k in range(2):
        case = case_from_text(TINY_DAM_BREAK, ["time.end=0.05", "output.snapshots=false"])
        series.append(read_probes(run_case(case, tmp_path / str(k), progress=False).folder))
    for name in series[0]:
        assert np.array_equal(series[0][name], series[1][name], equal_nan=True), name


def test_two_simulations_of_one_case_share_no_component():
    case = case_from_text(TINY_DAM_BREAK)
    first, second = build_simulation(case), build_simulation(case)
    for family in first.components:
        assert first.components[family] is not second.components[family], family
        assert first.components[family].describe() == second.components[family].describe()
