"""The plates' soft waterline counted by the fluid's PPE rows (``components.boundary.
waterline_weight = "rows"``): a surface flag turning inside the soft band, where the fluid's
own row changes gradually, must not make a plate particle's pull jump (with the flags it fell
from 0.5 to 0 in one step and the plate's pressure jumped by 11 kPa at 4 mm)."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.core.loops import surface_neighbours
from particleflow.io.case_file import build_simulation, load_case
from particleflow.scheme import stages
from particleflow.testing import component, find_neighbors

from cases import EXAMPLES

SPACING = 0.01


def _lattice_pairs(seed):
    rng = np.random.default_rng(seed)
    side = np.arange(8) * SPACING
    position = np.array(np.meshgrid(side, side)).reshape(2, -1).T.copy()
    position += rng.uniform(-0.2, 0.2, position.shape) * SPACING
    reach = 3.1 * SPACING
    return position, find_neighbors(position, reach), reach, rng


def _direct_sum(position, neighbors, reach, kernel, weights):
    """sum_j s_j w(r_ij) / w(l0) over each particle's listed neighbours, pair by pair."""
    within = neighbors.within(reach, position)
    out = np.zeros(position.shape[0])
    for i in range(position.shape[0]):
        for j in within.indices[within.indptr[i]:within.indptr[i + 1]]:
            r = np.linalg.norm(position[j] - position[i])
            if j != i and r < reach:
                out[i] += weights[j] * kernel.weight(r, reach)
    return out / kernel.weight(SPACING, reach)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_surface_neighbours_weigh_each_neighbour_by_its_flag_or_its_weight(seed):
    position, neighbors, reach, rng = _lattice_pairs(seed)
    kernel = component("kernel", "nonsingular")
    flags = rng.random(position.shape[0]) < 0.3
    counted = surface_neighbours(position, neighbors, reach, kernel, flags, SPACING)
    expected = _direct_sum(position, neighbors, reach, kernel, flags.astype(float))
    assert np.allclose(counted, expected, rtol=1e-12) and (counted > 0.0).any()
    weights = rng.random(position.shape[0])
    weighted = surface_neighbours(position, neighbors, reach, kernel, weights, SPACING)
    assert np.allclose(weighted, _direct_sum(position, neighbors, reach, kernel, weights),
                       rtol=1e-12)
    # a neighbour of weight 0.5 counts half a flagged one
    assert np.allclose(surface_neighbours(position, neighbors, reach, kernel,
                                          0.5 * flags, SPACING), 0.5 * counted, rtol=1e-12)


def _plate_at_the_surface(weight):
    # a plate whose top row is level with the still water's top row: its top face is short of
    # neighbours, with surface and band particles in reach
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", [
        "geometry.tank.baffles.h_over_d=0.95", "geometry.tank.baffles.w_over_L=0.2",
        "output.progress_every=0", "motion.amplitude=0.0",
        f"components.boundary.waterline_weight={weight}"]))
    for _ in range(3):
        sim.step()
    # the top rows of the water (level with the plate's top face) disordered, so some of it is in the band
    state = sim.state
    rng = np.random.default_rng(4)
    top = state.position[sim.fluid, 1].max()
    near = sim.fluid & (state.position[:, 1] > top - 4 * sim.settings.spacing)
    state.position[near] += rng.uniform(-0.25, 0.25, (near.sum(), 2)) * sim.settings.spacing
    stages.neighbors(sim)
    stages.density(sim)
    return sim


@pytest.mark.parametrize("weight", ["flags", "rows"])
def test_turning_the_band_particles_flags_moves_the_waterline_only_when_counted_by_flags(
        weight, monkeypatch):
    sim = _plate_at_the_surface(weight)
    stages.surface(sim)
    before = sim.wall_share.copy()
    band = sim.surface_share > 0.0
    band &= sim.fluid
    assert band.any() and (before > 0.0).any()
    detect = sim.free_surface.detect
    # the same positions, every band particle's flag turned: the PPE's rows are unchanged
    monkeypatch.setattr(sim.free_surface, "detect",
                        lambda inputs: np.asarray(detect(inputs)) ^ band)
    stages.surface(sim)
    if weight == "rows":
        assert np.array_equal(sim.wall_share, before)
    else:
        assert np.abs(sim.wall_share - before).max() > 0.05
