"""The free-surface pressure: a lattice of still water is in equilibrium under the hydrostatic
field only when the surface particles carry the pressure at their centres (docs/theory.md,
"The free-surface pressure")."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from particleflow.io.case_file import build_simulation, load_case
from particleflow.scheme import stages
from particleflow.testing import registered

from cases import EXAMPLES


def _still_water(overrides=(), perturbation=0.0, seed=0):
    """The hydrostatic example (l0 = 10 mm, 20 rows of water) at its first step's positions,
    with the surface found; fluid positions optionally jittered by ``perturbation`` l0."""
    sim = build_simulation(load_case(EXAMPLES / "hydrostatic.toml",
                                     ["output.progress_every=0", *overrides]))
    if perturbation:
        rng = np.random.default_rng(seed)
        fluid = sim.fluid
        sim.state.position[fluid] += perturbation * sim.settings.spacing * rng.uniform(
            -1.0, 1.0, (fluid.sum(), 2))
    for stage in (stages.neighbors, stages.density, stages.surface):
        stage(sim)
    return sim


def _rows(sim):
    rows = sim.pressure_particles
    surface = sim.state.surface & sim.fluid
    dirichlet = sim.state.surface & ~sim.fluid
    return rows, surface, dirichlet


@pytest.mark.parametrize("name", registered("surface_pressure"))
@settings(max_examples=6, deadline=None)
@given(perturbation=st.floats(0.0, 0.2), seed=st.integers(0, 1000))
def test_surface_pressure_contract(name, perturbation, seed):
    # None (P = 0 on the surface), or S over the pressure rows: the identity on the rows that
    # are neither surface nor Dirichlet, weights >= 0 adding up to at most 1 on a surface row
    # over such rows only (the surface never amplifies what lies beneath), nothing on P = 0
    sim = _still_water([f"components.surface_pressure.type={name}"], perturbation, seed)
    rows, surface, dirichlet = _rows(sim)
    found = sim.surface_pressure.extrapolation(sim, surface, dirichlet)
    if found is None:
        return
    dense = found.toarray()
    assert dense.shape == (rows.size, rows.size)
    own = ~surface[rows] & ~dirichlet[rows]
    assert np.array_equal(dense[np.ix_(own, own)], np.eye(own.sum()))
    assert not dense[own][:, ~own].any()
    assert not dense[:, ~own].any() and not dense[dirichlet[rows]].any()
    assert (dense >= 0.0).all() and (dense.sum(axis=1) <= 1.0 + 1e-12).all()


def _hydrostatic(sim, depth):
    """P = rho g (d - z) on the fluid, d the fill depth (the top of the top cells)."""
    z = sim.state.position[:, 1]
    return sim.settings.density * 9.81 * (depth - z)


def test_extrapolated_surface_takes_the_pressure_at_its_centre():
    sim = _still_water(["components.surface_pressure.type=extrapolated"])
    rows, surface, dirichlet = _rows(sim)
    field = np.where(sim.fluid, _hydrostatic(sim, 0.2), 0.0)[rows]
    implied = sim.surface_pressure.extrapolation(sim, surface, dirichlet) @ np.where(
        surface[rows], 0.0, field)
    top = surface[rows]
    assert top.sum() == 20
    # rho g l0/2 = 49.05 Pa at the centre of the top row (l0 = 10 mm): exact for a linear field
    # away from the walls; the corner particles' normal leans off the wall (1.2 % high)
    away = top & (np.abs(sim.state.position[rows, 0] - 0.1) < 0.07)
    assert np.allclose(field[top], 49.05, rtol=1e-9)
    assert np.allclose(implied[away], field[away], rtol=1e-9)
    assert np.allclose(implied[top], field[top], rtol=0.02)


@pytest.mark.parametrize("surface_pressure, bound", [("extrapolated", 0.02), ("zero", 0.04)])
def test_the_pair_gradient_holds_still_water_only_with_the_surface_at_its_place(
        surface_pressure, bound):
    # five steps from rest (dt = 1 ms): the mean vertical acceleration of each of the top two
    # rows (away from the walls) as a share of g; measured +0.014 and 0.000 (extrapolated),
    # -0.078 and +0.075 (zero: the two rows are pushed together)
    sim = _still_water([f"components.surface_pressure.type={surface_pressure}"])
    start = sim.state.position[:, 1].copy()
    for _ in range(5):
        sim.step()
    middle = sim.fluid & (np.abs(sim.state.position[:, 0] - 0.1) < 0.06)
    shares = [sim.state.velocity[middle & (np.abs(start - z) < 1e-6), 1].mean()
              / sim.state.time / 9.81 for z in (0.195, 0.185)]
    if surface_pressure == "zero":
        assert shares[0] < -bound and shares[1] > bound
    else:
        assert max(abs(share) for share in shares) < bound


@pytest.mark.parametrize("name", registered("surface_pressure"))
def test_a_surface_pressure_follows_a_neighbour_continuously(name):
    # the particle beneath the middle of the surface row lifted through twice the surface
    # particle's depth (where `extrapolated` takes a neighbour in): the surface pressure may not
    # jump there (it did by 0.2 P_j before the taper, and moved the whole field with it)
    values = []
    for lift in (0.5 - 1e-6, 0.5 + 1e-6):
        sim = _still_water([f"components.surface_pressure.type={name}"])
        state, spacing = sim.state, sim.settings.spacing
        rows, surface, dirichlet = _rows(sim)
        fluid_surface = np.flatnonzero(surface & sim.fluid)
        middle = fluid_surface[np.argmin(np.abs(state.position[fluid_surface, 0]
                                                - np.median(state.position[fluid_surface, 0])))]
        beneath = np.flatnonzero(sim.fluid & (np.hypot(*(state.position - state.position[middle]
                                                          - [0.0, -spacing]).T) < 1e-9))[0]
        state.position[beneath, 1] = state.position[middle, 1] - lift * spacing
        found = sim.surface_pressure.extrapolation(sim, surface, dirichlet)
        if found is None:
            return
        pressure = 1000.0 + 100.0 * np.arange(rows.size) / rows.size
        values.append((found @ pressure)[sim.pressure_row[middle]])
    assert values[0] > 0.0
    assert abs(values[1] - values[0]) < 1e-3 * values[0]


def test_extrapolated_rows_are_canonical_whatever_the_neighbours_order():
    # the compiled rows come out in column order straight from index-ordered lists; lists in
    # another order (a plugin's search) are sorted after, as a COO's conversion would
    sim = _still_water(["components.surface_pressure.type=extrapolated"], 0.1, 3)
    rows, surface, dirichlet = _rows(sim)
    ordered = sim.surface_pressure.extrapolation(sim, surface, dirichlet)
    lists = sim.neighbors
    reversed_indices = np.concatenate([lists.of(i)[::-1] for i in range(lists.indptr.size - 1)])
    sim.neighbors = type(lists)(lists.indptr, reversed_indices.astype(lists.indices.dtype),
                                lists.radius)
    shuffled = sim.surface_pressure.extrapolation(sim, surface, dirichlet)
    for found in (ordered, shuffled):
        assert found.has_canonical_format
        assert all((np.diff(found.indices[found.indptr[r]:found.indptr[r + 1]]) > 0).all()
                   for r in range(rows.size))
    assert np.array_equal(ordered.indptr, shuffled.indptr)
    assert np.array_equal(ordered.indices, shuffled.indices)
    # the sums over a row's pairs run in the other order: equal to round-off
    assert np.allclose(ordered.data, shuffled.data, rtol=1e-12, atol=0.0)
    assert surface.sum() > 0 and (ordered.indptr[1:] - ordered.indptr[:-1] > 1).any()
