"""The symmetric pair renormalisation of eq. 4 (``correction = "symmetric"``): exact for linear
fields on a strained lattice, the same as eq. 4 on the regular lattice, still a sum of
antisymmetric pair terms, and minus its transpose is the divergence the exact projection uses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from particleflow.testing import component, find_neighbors, interior, lattice, neighbourhood

PAIR_FORMS = ["momentum-conserving", "wendland-pair"]
geometry = dict(spacing=st.floats(1e-3, 0.1), perturbation=st.floats(0.0, 0.1),
                seed=st.integers(0, 2**16))


def _setup(gradient_name, points, spacing, correction):
    kernel = component("kernel", "nonsingular")
    re = 2.1 * spacing
    gradient = component("gradient", gradient_name, correction=correction)
    return gradient, neighbourhood(points, spacing, re, kernel, gradient,
                                   find_neighbors(points, re)), re


@pytest.mark.parametrize("gradient_name", PAIR_FORMS)
@settings(max_examples=20, deadline=None)
@given(stretch=st.floats(0.85, 1.15), shear=st.floats(-0.1, 0.1),
       slope=st.tuples(st.floats(-10, 10), st.floats(-10, 10)), spacing=st.floats(1e-3, 0.1))
def test_renormalised_pair_gradient_is_exact_for_linear_fields_on_a_strained_lattice(
        gradient_name, stretch, shear, slope, spacing):
    # an area-preserving strain of the lattice, as a flow leaves it: eq. 4 reads a linear field
    # with the moment matrix's error, the renormalised pair exactly (its linear part: eq. 4's
    # pair sum (P_i + P_j) also holds P_i times the sum for a constant field)
    strain = np.array([[stretch, shear], [0.0, 1.0 / stretch]])
    unstrained = lattice(13, spacing)
    points = unstrained @ strain.T
    gradient, hood, re = _setup(gradient_name, points, spacing, "symmetric")
    # far enough from the edges that no neighbour of a neighbour has a cut neighbourhood
    inside = interior(unstrained, spacing, 2.0 * re)
    everyone = np.ones(len(points), bool)
    a = np.array(slope)
    field = points @ a
    linear = (gradient.apply(hood, field, everyone, everyone)
              - field[:, None] * gradient.apply(hood, np.ones(len(points)), everyone, everyone))
    assert np.abs(linear[inside] - a).max() <= 1e-9 * (np.abs(a).max() + 1.0)


@pytest.mark.parametrize("gradient_name", PAIR_FORMS)
@settings(max_examples=10, deadline=None)
@given(pressures=st.lists(st.floats(-1e5, 1e5), min_size=196, max_size=196),
       spacing=st.floats(1e-3, 0.1))
def test_renormalisation_changes_nothing_on_the_regular_lattice(gradient_name, pressures,
                                                                spacing):
    points = lattice(14, spacing)
    everyone = np.ones(len(points), bool)
    field = np.array(pressures)
    outs = []
    for correction in ("none", "symmetric"):
        gradient, hood, re = _setup(gradient_name, points, spacing, correction)
        outs.append(gradient.apply(hood, field, everyone, everyone))
    # C_i = I inside; next to the edge the cut neighbourhoods are (partly) corrected
    inside = interior(points, spacing, 2.0 * re)
    assert np.abs(outs[1] - outs[0])[inside].max() <= 1e-9 * (np.abs(outs[0]).max() + 1e-300)


@pytest.mark.parametrize("gradient_name", PAIR_FORMS)
@settings(max_examples=20, deadline=None)
@given(pressures=st.lists(st.floats(-1e5, 1e5), min_size=100, max_size=100), **geometry)
def test_renormalised_pair_forces_sum_to_zero(gradient_name, pressures, spacing, perturbation,
                                              seed):
    points = lattice(10, spacing, perturbation, seed)
    gradient, hood, _ = _setup(gradient_name, points, spacing, "symmetric")
    everyone = np.ones(len(points), bool)
    out = gradient.apply(hood, np.array(pressures), everyone, everyone)
    assert np.all(np.abs(out.sum(axis=0)) <= 1e-12 * (np.abs(out).sum() + 1e-300))


@pytest.mark.parametrize("correction", ["none", "symmetric"])
@settings(max_examples=15, deadline=None)
@given(**geometry)
def test_divergence_is_minus_the_transpose_of_the_gradient(correction, spacing, perturbation,
                                                           seed):
    points = lattice(10, spacing, perturbation, seed)
    gradient, hood, _ = _setup("wendland-pair", points, spacing, correction)
    rng = np.random.default_rng(seed)
    rows = rng.random(len(points)) < 0.7  # the fluid: only it has gradient rows
    carries = np.ones(len(points), bool)
    start, column, vector = gradient.matrix_rows(hood, rows, carries)
    owner = np.repeat(np.arange(len(points)), np.diff(start))
    pressure = rng.normal(size=len(points))
    by_rows = np.zeros_like(points)
    np.add.at(by_rows, owner, vector * pressure[column][:, None])
    applied = gradient.apply(hood, pressure, rows, carries)
    assert np.allclose(by_rows, applied, rtol=0, atol=1e-9 * np.abs(applied).max())
    # a velocity on the rows' particles only (the others', the walls', held at zero)
    velocity = np.where(rows[:, None], rng.normal(size=points.shape), 0.0)
    divergence = gradient.divergence(hood, velocity, carries, carries, rows)
    transpose = np.zeros(len(points))
    np.add.at(transpose, column, (vector * velocity[owner]).sum(axis=1))
    assert np.allclose(divergence, -transpose, rtol=0,
                       atol=1e-9 * np.abs(transpose).max())


def test_the_step_relaxes_the_correction_and_a_resumed_run_repeats_it(tmp_path):
    from particleflow.io.case_file import build_simulation, case_from_text
    from particleflow.io.checkpoint import checkpoints, read_checkpoint
    from particleflow.io.runner import resume_run, run_case
    from particleflow.models.gradient.renormalisation import renormalisation
    from particleflow.study.spec import case_with_overrides
    from particleflow.testing import TINY_DAM_BREAK

    # a renormalised pair is not defined across a mirror wall: the particle wall's
    correction = {"components.gradient": {"type": "wendland-pair", "correction": "symmetric",
                                          "relaxation_time": 0.01, "smoothing": 1},
                  "components.boundary.type": "wall-dummy"}
    sim = build_simulation(case_from_text(TINY_DAM_BREAK, [
        'components.gradient={ type = "wendland-pair", correction = "symmetric", '
        'relaxation_time = 0.01 }', "components.boundary.type=wall-dummy"]))
    for _ in range(30):
        sim.step()
    before = sim.state.renormalisation.copy()
    sim.pipeline.stage("move_walls")(sim)
    for name in ("explicit", "neighbors", "collision", "density", "surface"):
        sim.pipeline.stage(name)(sim)
    hood = sim.neighbourhood("gradient")
    target = renormalisation(hood, sim.gradient.pair_weight(sim.kernel), sim.fluid, sim.carries)
    sim.gradient.prepare_step(sim)
    share = sim.settings.dt / 0.01
    assert np.allclose(sim.state.renormalisation, before + share * (target - before), atol=1e-15)
    assert np.abs(before[sim.fluid]).max() > 1e-4 and not before[~sim.fluid].any()
    # the relaxed correction is state: checkpointed, so a resumed run repeats the whole one
    settings = {**correction, "output.plots": False, "output.checkpoint_every": 0.01}
    run_case(case_with_overrides(TINY_DAM_BREAK, "<tiny>", {**settings, "time.end": 0.04}),
             tmp_path / "whole", progress=False)
    folder = tmp_path / "run"
    run_case(case_with_overrides(TINY_DAM_BREAK, "<tiny>", {**settings, "time.end": 0.02}),
             folder, progress=False)
    assert "state.renormalisation" in read_checkpoint(checkpoints(folder)[-1])
    resume_run(folder, progress=False, overrides=["time.end=0.04"])
    assert (folder / "probes.csv").read_bytes() == (tmp_path / "whole" / "probes.csv").read_bytes()
