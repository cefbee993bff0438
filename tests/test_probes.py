"""Probes: the wall-pressure average reads a hydrostatic field, and probes move with the tank."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from particleflow.core.state import FLUID
from particleflow.io.case_file import build_simulation, case_from_text, load_case

from cases import EXAMPLES

RHO, G = 1000.0, 9.81


@pytest.fixture(scope="module")
def coarse_sloshing():
    return load_case(EXAMPLES / "sloshing_coarse.toml", ["output.snapshots=false"])


def hydrostatic(sim, depth):
    """rho g (d - z) on every pressure-carrying particle, in the tank frame; 0 above water."""
    z = sim.motion.to_tank_frame(sim.state.time, sim.state.position)[:, 1]
    return np.where(sim.carries, RHO * G * np.maximum(depth - z, 0.0), 0.0)


@pytest.mark.parametrize("name", ["P1", "P2"])
def test_wall_probe_reads_a_hydrostatic_field_within_3_percent(coarse_sloshing, name):
    sim = build_simulation(coarse_sloshing)
    depth = coarse_sloshing.values["geometry"]["tank"]["fill_depth"]
    sim.state.pressure = hydrostatic(sim, depth)
    probe = next(p for p in sim.probes if p.name == name)
    expected = RHO * G * (depth - probe.position[1])
    assert probe.read(sim) == pytest.approx(expected, rel=0.03)


def test_probes_move_with_the_tank(coarse_sloshing):
    # the particle wall's probes: mirror walls' images are those of the last PPE and carry the
    # tank's acceleration in their heads (tests/test_contracts.py holds them to a fluid at
    # rest in the accelerating tank), so a field carried rigidly without a step is not theirs
    from particleflow.api import with_overrides

    sim = build_simulation(with_overrides(coarse_sloshing, ["components.boundary.type="
                                                            "wall-dummy"]))
    depth = coarse_sloshing.values["geometry"]["tank"]["fill_depth"]
    sim.state.pressure = hydrostatic(sim, depth)
    at_rest = {p.name: p.read(sim) for p in sim.probes}
    # carry every particle with the tank to t = 0.3 s, as a rigid body
    sim.state.time = 0.3
    sim.state.position, _ = sim.motion.rigid_transform(0.3, sim.state.reference_position)
    sim.state.pressure = hydrostatic(sim, depth)
    shift = 0.02 * (1 - np.cos(5.39 * 0.3))
    assert shift > 0.5 * sim.settings.spacing
    for probe in sim.probes:
        if probe.probe_type == "pressure":
            assert np.allclose(probe.point(sim), probe.position + [shift, 0.0])
    moved = {p.name: p.read(sim) for p in sim.probes}
    for name, value in at_rest.items():
        assert moved[name] == pytest.approx(value, rel=1e-9, abs=1e-9), name


def test_elevation_gauge_reads_the_fill_depth_at_rest_and_in_the_tank_frame(coarse_sloshing):
    sim = build_simulation(coarse_sloshing)
    depth = coarse_sloshing.values["geometry"]["tank"]["fill_depth"]
    gauges = [p for p in sim.probes if p.probe_type in ("elevation", "runup")]
    assert len(gauges) == 4
    assert all(g.read(sim) == pytest.approx(depth, abs=0.15 * sim.settings.spacing)
               for g in gauges)
    fluid = sim.state.kind == FLUID
    sim.state.time = 0.3
    sim.state.position, _ = sim.motion.rigid_transform(0.3, sim.state.reference_position)
    close = 0.15 * sim.settings.spacing
    assert all(g.read(sim) == pytest.approx(depth, abs=close) for g in gauges)
    # raise the top by 1 cm: the water stretched upwards, as a crest is (no gap in it)
    sim.state.position[fluid, 1] *= (depth + 0.01) / depth
    assert all(g.read(sim) == pytest.approx(depth + 0.01, abs=close) for g in gauges)


def test_centroid_probe_reads_the_fluid_centre_in_the_tank_frame():
    text = (EXAMPLES / "sloshing_coarse.toml").read_text() + """
[[probes]]
type = "centroid"
name = "cx"
[[probes]]
type = "centroid"
name = "cz"
axis = 1
"""
    case = case_from_text(text)
    sim = build_simulation(case)
    values = case.values
    cx, cz = (next(p for p in sim.probes if p.name == name) for name in ("cx", "cz"))
    width, depth = 0.8, values["geometry"]["tank"]["fill_depth"]
    assert cx.read(sim) == pytest.approx(width / 2)
    assert cz.read(sim) == pytest.approx(depth / 2)
    sim.state.time = 0.3
    sim.state.position, _ = sim.motion.rigid_transform(0.3, sim.state.reference_position)
    assert cx.read(sim) == pytest.approx(width / 2)  # the tank moved, the fluid did not in it
    fluid = sim.state.kind == FLUID
    sim.state.position[fluid, 0] += 0.004
    assert cx.read(sim) == pytest.approx(width / 2 + 0.004)


def _gauges(sim, *names):
    return [next(p for p in sim.probes if p.name == name) for name in names]


@pytest.mark.parametrize("x", [0.004, 0.4, 0.796])
def test_elevation_gauge_reads_the_still_water_depth_at_walls_and_inside(coarse_sloshing, x):
    from particleflow.probes.elevation import ElevationProbe

    sim = build_simulation(coarse_sloshing)
    depth = coarse_sloshing.values["geometry"]["tank"]["fill_depth"]
    gauge = ElevationProbe({"name": "g", "x": x, "support": 3.0}, coarse_sloshing.values)
    assert gauge.read(sim) == pytest.approx(depth, abs=0.15 * coarse_sloshing.spacing)


def test_a_splashed_particle_moves_the_runup_gauge_but_not_the_elevation_gauge(coarse_sloshing):
    sim = build_simulation(coarse_sloshing)
    depth = coarse_sloshing.values["geometry"]["tank"]["fill_depth"]
    spacing = coarse_sloshing.spacing
    surface, runup = _gauges(sim, "right_surface", "right_wall")
    assert runup.read(sim) == pytest.approx(depth, abs=1e-9)
    # one particle from the top row at the left wall, thrown 6 cm above the right wall's crest
    fluid = np.flatnonzero(sim.state.kind == FLUID)
    top_row = fluid[np.isclose(sim.state.position[fluid, 1], sim.state.position[fluid, 1].max())]
    splash = top_row[np.argmin(sim.state.position[top_row, 0])]
    sim.state.position[splash] = [0.796, depth - 0.5 * spacing + 0.06]
    assert runup.read(sim) == pytest.approx(depth + 0.06, abs=1e-9)
    assert surface.read(sim) == pytest.approx(depth, abs=0.6 * spacing)


def test_the_wave_gauge_reads_no_higher_than_the_roof(coarse_sloshing):
    # the kernel sum counts the roof's particles as solid, so without the ceiling water
    # pressed against the roof read as a surface above it (0.509 m under a 0.496 m roof)
    from particleflow.probes.elevation import ElevationProbe

    sim = build_simulation(coarse_sloshing)
    (surface,) = _gauges(sim, "right_surface")
    assert surface.ceiling == coarse_sloshing.values["geometry"]["tank"]["height"]
    values = copy.deepcopy(coarse_sloshing.values)
    values["geometry"]["tank"]["height"] = 0.2
    low_roof = ElevationProbe({"name": "g", "x": 0.4, "support": 3.0}, values)
    assert low_roof.read(sim) == 0.2
