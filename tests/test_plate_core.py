"""A baffle plate's core (``components.boundary.plate_core``): the carrying plate particles no
fluid can stand beside, which fluid sees only at the edge of its reach. As PPE unknowns their
least-squares pressures came out ten times the water's (docs/validation.md, "Where the baffled
tanks' noise is made"); extrapolated, each is its face neighbours' pressure plus the head."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.core.state import FLUID
from particleflow.io.case_file import build_simulation, load_case

from cases import EXAMPLES

BAFFLED = ["geometry.tank.baffles.h_over_d=0.4", "geometry.tank.baffles.w_over_L=0.2",
           "output.progress_every=0", "motion.amplitude=0.0"]


def _tank(core="extrapolated", baffled=True):
    return build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml",
                                      (BAFFLED if baffled else BAFFLED[2:])
                                      + [f"components.boundary.plate_core={core}"]))


def test_the_core_is_the_plates_middle_row_and_inner_tip_each_fed_by_its_own_face():
    sim = _tank()
    state, spacing = sim.state, sim.settings.spacing
    core, source, share = sim.boundary._core
    ref, face = state.reference_position, state.face
    # two plates of 20 columns x 3 rows: the middle row laid out once per face (18 columns
    # off the two tip columns, twice) and the inner tip column's middle particle
    assert np.unique(core).size == 2 * (2 * 18 + 1)
    assert np.allclose(np.bincount(core, weights=share)[np.unique(core)], 1.0)
    assert np.allclose(np.linalg.norm(ref[core] - ref[source], axis=1), spacing)
    twins = np.abs(face[core]) == 2
    assert (face[source[twins]] == np.sign(face[core[twins]])).all()
    assert (face[source[~twins]] == 0).all() and not np.isin(source, core).any()
    # no fluid particle stands beside a core particle at the start
    fluid = ref[state.kind == FLUID]
    gaps = np.linalg.norm(fluid[:, None, :] - ref[np.unique(core)][None, :, :], axis=2)
    assert gaps.min() > 1.9 * spacing


def test_extrapolated_cores_carry_their_sources_pressure_plus_the_head():
    sim = _tank()
    for _ in range(20):
        sim.step()
    state, s = sim.state, sim.settings
    core, source, share = sim.boundary._core
    head = s.density * (state.position[core] - state.position[source]) @ s.gravity
    dry = state.surface & ~sim.fluid & ~sim.waterline
    expected = np.bincount(core, weights=share * (np.where(dry[source], 0.0,
                                                           state.pressure[source]) + head),
                           minlength=state.count)[np.unique(core)]
    assert np.allclose(state.pressure[np.unique(core)], np.maximum(expected, 0.0),
                       rtol=1e-9, atol=1e-6)
    # the middle row's cores: a spacing of water's head below their top face's row (+2) and
    # above their bottom face's (-2)
    twins = share == 1.0
    assert np.allclose(head[twins] * np.sign(state.face[core[twins]]),
                       s.density * 9.81 * s.spacing, rtol=1e-9)


@pytest.mark.parametrize("core", ["unknown", "extrapolated"])
def test_without_plates_or_as_unknowns_there_is_no_extrapolation(core):
    sim = _tank(core, baffled=core == "unknown")
    for _ in range(2):
        sim.step()
    assert sim.boundary.pressure_extrapolation(sim, sim.state.surface & ~sim.fluid) is None
    if core == "extrapolated":  # the unbaffled tank: no soft waterline, nor its pass
        assert sim.wall_share is None


@pytest.mark.parametrize("options", [
    ["components.boundary.waterline_test=soft"],
    ["components.boundary.waterline_test=near-surface",
     "components.boundary.plate_core=extrapolated"]])
def test_the_plate_options_keep_a_tank_at_rest_still(options):
    # a plate whose top row is level with the still water's top row (its top face short of
    # neighbours, with surface particles in reach): the soft waterline pulls those rows, and
    # the water stays at rest
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", [
        "geometry.tank.baffles.h_over_d=0.95", "geometry.tank.baffles.w_over_L=0.2",
        "output.progress_every=0", "motion.amplitude=0.0", *options]))
    for _ in range(100):
        sim.step()
    if "soft" in options[0]:
        assert (sim.wall_share > 0.0).any()
    speed = np.linalg.norm(sim.state.velocity[sim.fluid], axis=1)
    assert speed.mean() < 1e-3 and speed.max() < 2e-2


def _gently_forced_plate(core):
    """The narrow plate at l0 = 10 mm, forced as the paper's tank, 0.15 s from rest (750 steps of
    0.2 ms): the flow is still small, within a few hundred Pa of hydrostatic."""
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", [
        "case.spacing=0.01", "geometry.tank.height=0.5", "geometry.tank.fill_depth=0.24",
        "geometry.tank.baffles.h_over_d=0.4", "geometry.tank.baffles.w_over_L=0.2",
        "output.progress_every=0", "time.dt=2e-4", f"components.boundary.plate_core={core}"]))
    for _ in range(750):
        sim.step()
    state, s = sim.state, sim.settings
    plate = np.flatnonzero(sim.carries & ~sim.fluid)
    tank = sim.motion.to_tank_frame(state.time, state.position[plate])
    hydrostatic = s.density * 9.81 * (0.24 - tank[:, 1])
    return state.pressure[plate] - hydrostatic, np.isin(plate, sim.boundary._core[0])


@pytest.mark.parametrize("core", ["unknown", "extrapolated"])
def test_a_gently_forced_plate_stays_near_hydrostatic(core):
    # as unknowns the core's level is pinned only by what the fluid sees of it at 2-2.8 l0,
    # and the increment blend lets it creep to that ill-determined value: here the core came
    # to -1.4 to +4.4 kPa off hydrostatic in 750 steps, the faces within 230 Pa; extrapolated,
    # the core within 170 Pa and the faces 260 (the tips, where the flow turns)
    # (docs/validation.md, "The plates' core drifts")
    excess, core_rows = _gently_forced_plate(core)
    assert np.abs(excess[~core_rows]).max() < 400.0  # the tank accelerates at 0.4 m/s^2
    if core == "unknown":
        assert excess[core_rows].max() > 1000.0
    else:
        assert np.abs(excess[core_rows]).max() < 400.0
