"""Fickian shifting: still water and rigid motion are left alone, a disordered flow is evened
out, and the surface's thin support draws no row up."""

import numpy as np
import pytest

from cases import COARSE_TANK, lattice_disorder
from particleflow.io.case_file import build_simulation, case_from_text

MOVING = COARSE_TANK + '\n[motion]\ntype = "harmonic"\namplitude = 0.02\nomega = 5.39\n'


def _tank(text, **params):
    block = "".join(f"\n{key} = {value!r}" for key, value in params.items()).replace("'", '"')
    sim = build_simulation(case_from_text(text + '\n[components.shifting]\ntype = "fickian"'
                                          + block + "\n"))
    sim.step()  # neighbours, number density and surface of the resting lattice
    return sim


def test_the_fixed_scale_draws_no_row_up_under_the_surface():
    # the second row's support is cut by the air: its concentration gradient points up,
    # and without the band it rose 1.7e-3 l0 a step (8 mm still water)
    sim = _tank(COARSE_TANK, scale="fixed")
    sim.state.velocity[:] = 0.0
    shift = sim.shifting.displacement(sim)
    x = sim.state.position[:, 0]
    away_from_walls = sim.fluid & (x > 0.1) & (x < 0.7)
    assert np.abs(shift[away_from_walls]).max() < 1e-5 * sim.settings.spacing


@pytest.mark.parametrize("scale", ["speed-squared", "speed"])
def test_the_speed_scales_leave_a_rigidly_moving_tank_alone(scale):
    sim = _tank(MOVING, scale=scale)
    state, s = sim.state, sim.settings
    t = state.time + s.dt
    assert t > 0.0
    _, carried = sim.motion.rigid_transform(t, sim.motion.to_tank_frame(t, state.position))
    assert np.abs(carried[sim.fluid]).max() > 1e-3  # the tank does move
    state.velocity[:] = carried
    assert np.abs(sim.shifting.displacement(sim)).max() == 0.0


@pytest.mark.parametrize("scale", ["speed-squared", "speed", "fixed"])
def test_a_disordered_flow_is_evened_out(scale):
    sim = _tank(COARSE_TANK, scale=scale)
    state, spacing = sim.state, sim.settings.spacing
    before = state.position.copy()
    inside = sim.fluid & (before[:, 1] < 0.12) & (before[:, 0] > 0.1) & (before[:, 0] < 0.7)
    state.position[inside] += 0.05 * spacing * np.random.default_rng(2).uniform(
        -1, 1, (inside.sum(), 2))
    state.velocity[sim.fluid] = [2.0, 0.0]  # at A = 0.1 the speed scale then gives the fixed D
    site = before[np.flatnonzero(inside)[0]]
    disorder = lattice_disorder(state.position[inside], site, spacing)
    for _ in range(20):
        sim.shifting.apply(sim)
    assert lattice_disorder(state.position[inside], site, spacing) < 0.9 * disorder
    assert np.allclose(state.velocity[sim.fluid], [2.0, 0.0], rtol=0, atol=1e-12)
