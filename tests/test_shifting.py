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


@pytest.mark.parametrize("operator", ["kernel", "pressure-gradient"])
def test_the_fixed_scale_draws_no_row_up_under_the_surface(operator):
    # the second row's support is cut by the air: its concentration gradient points up,
    # and without the band it rose 1.7e-3 l0 a step (8 mm still water)
    sim = _tank(COARSE_TANK, scale="fixed", operator=operator)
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


@pytest.mark.parametrize("scale, operator, speed", [
    ("speed-squared", "kernel", 0.5), ("speed", "kernel", 2.0), ("fixed", "kernel", 2.0),
    ("speed", "pressure-gradient", 2.0), ("fixed", "pressure-gradient", 2.0)])
def test_a_disordered_flow_is_evened_out(scale, operator, speed):
    # the speeds give each scale's default A the fixed one's D = 0.01 l0^2 (l0 = 20 mm, dt =
    # 1 ms); sixteen times that, the kernel's pair sum shears the lattice out within 20 shifts
    sim = _tank(COARSE_TANK, scale=scale, operator=operator)
    state, spacing = sim.state, sim.settings.spacing
    before = state.position.copy()
    inside = sim.fluid & (before[:, 1] < 0.12) & (before[:, 0] > 0.1) & (before[:, 0] < 0.7)
    state.position[inside] += 0.05 * spacing * np.random.default_rng(2).uniform(
        -1, 1, (inside.sum(), 2))
    state.velocity[sim.fluid] = [speed, 0.0]
    site = before[np.flatnonzero(inside)[0]]
    disorder = lattice_disorder(state.position[inside], site, spacing)
    for _ in range(20):
        sim.shifting.apply(sim)
    assert lattice_disorder(state.position[inside], site, spacing) < 0.9 * disorder
    assert np.allclose(state.velocity[sim.fluid], [speed, 0.0], rtol=0, atol=1e-12)


def _row_shear_gain(sim):
    """dr . xi / |xi|^2 of one shift for alternate rows of the resting lattice displaced
    along x (tools/shifting_modes.py's "rows sheared"): > 0 is a mode the shift feeds."""
    state, spacing = sim.state, sim.settings.spacing
    rest = state.position.copy()
    x, z = rest[:, 0], rest[:, 1]
    inside = sim.fluid & (x > 0.2) & (x < 0.6) & (z > 0.04) & (z < 0.12)
    perturbation = np.zeros_like(rest)
    perturbation[inside, 0] = 1e-4 * spacing * (-1.0) ** np.floor(z[inside] / spacing)
    state.position += perturbation
    shift = sim.shifting.displacement(sim)
    state.position[:] = rest
    return float((shift[inside] * perturbation[inside]).sum() / (perturbation ** 2).sum())


def test_the_pressure_gradients_weight_does_not_shear_the_lattice_out():
    # the kernel's pair sum amplifies the rows' shear (+0.0075 a step at 8 mm, A = 0.01);
    # the default pressure gradient (quintic-pair at 2.8 l0) keeps a lattice under pressure
    # stable in every mode, and with C for P so does the shift
    kernel = _row_shear_gain(_tank(COARSE_TANK, scale="fixed"))
    pressure_gradient = _row_shear_gain(_tank(COARSE_TANK, scale="fixed",
                                              operator="pressure-gradient"))
    assert kernel > 2e-3
    assert pressure_gradient < 0.0


@pytest.mark.parametrize("operator", ["kernel", "pressure-gradient"])
def test_the_contact_line_is_held(operator):
    # where the surface meets a side wall the surface's normal leans towards the wall above
    # the water: the top particles at the walls were shifted 1e-3 l0 a step at rest
    def largest(contact_line):
        sim = _tank(COARSE_TANK, scale="fixed", operator=operator, contact_line=contact_line)
        sim.state.velocity[:] = 0.0
        return np.abs(sim.shifting.displacement(sim)).max() / sim.settings.spacing

    assert largest("free") > 1e-4
    assert largest("held") < 1e-5
