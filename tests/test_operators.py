"""Operator consistency on particle sets drawn by hypothesis.

Lattices have a random spacing and each particle is moved by up to ``perturbation`` l0. MPS
operators are exact for linear (gradient, divergence) and quadratic (Laplacian) fields on a
regular lattice, and lose that exactness at first order in the perturbation. The tolerances below
say so: a round-off floor on the lattice, plus a term linear in the perturbation scaled by the
field's size at the particle. The slopes bound every kernel shipped here with a margin of about
two: measured worst cases over 40 random lattices (`python tools/operator_error_scan.py`) were 4.6-8.7 (gradient)
and 1.5 (Laplacian) for the built-in kernels, up to 16.8 and 6.3 for the plugin's quintic spline,
whose small tail amplifies the disorder.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, example, given, settings, strategies as st


from particleflow.core.interfaces import Neighbourhood
from particleflow.testing import (component, find_neighbors, interior, lattice, neighbourhood,
                                 registered)

FLOOR = 1e-9
#: error per unit of lattice perturbation, relative: the steep quintic spline at 2.1 l0 with the
#: min-based pair terms (cmps, corrected) reached 32 in 150 random lattices and 37.5 in a case
#: hypothesis found (2026-12-21); a wrong gradient misses the unperturbed FLOOR by far
GRADIENT_SLOPE = 60.0
LAPLACIAN_SLOPE = 12.0

geometry = dict(spacing=st.floats(1e-3, 0.1), perturbation=st.one_of(st.just(0.0),
                                                                   st.floats(0.0, 0.1)),
                seed=st.integers(0, 2**16))


@pytest.mark.parametrize("kernel_name", registered("kernel"))
@pytest.mark.parametrize("gradient_name", registered("gradient"))
@settings(max_examples=25, deadline=None)
@given(slope=st.tuples(st.floats(-10, 10), st.floats(-10, 10)).filter(
    lambda a: np.hypot(*a) > 1e-3), offset=st.floats(-10, 10), **geometry)
def test_gradient_of_a_linear_field(kernel_name, gradient_name, slope, offset, spacing,
                                    perturbation, seed):
    kernel = component("kernel", kernel_name)
    points = lattice(11, spacing, perturbation, seed)
    re = 2.1 * spacing
    neighbors = find_neighbors(points, re)
    gradient = component("gradient", gradient_name)
    hood = neighbourhood(points, spacing, re, kernel, gradient, neighbors)
    inside = interior(points, spacing, re)
    a = np.array(slope)
    field = points @ a + offset * spacing * np.hypot(*a)
    out = gradient.apply(hood, field, inside, np.ones(len(points), bool))
    error = np.linalg.norm(out[inside] - a, axis=1)
    scale = np.linalg.norm(a) + np.abs(field[inside]) / spacing
    assert np.all(error <= (FLOOR + GRADIENT_SLOPE * perturbation) * scale + 1e-12)


@pytest.mark.parametrize("kernel_name", registered("kernel"))
@pytest.mark.parametrize("laplacian_name", registered("laplacian"))
@settings(max_examples=25, deadline=None)
@given(coefficients=st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-5, 5)),
       ratio=st.sampled_from([2.1, 3.1, 4.0]), **geometry)
def test_laplacian_of_a_quadratic_field(kernel_name, laplacian_name, coefficients, ratio,
                                        spacing, perturbation, seed):
    # higher-order's pair weight (the kernel's derivatives) does not vanish at re, so the
    # operator jumps as a neighbour crosses re; at 4 l0 lattice neighbours sit exactly there
    assume(not (laplacian_name == "higher-order" and ratio == 4.0))
    kernel = component("kernel", kernel_name)
    points = lattice(13, spacing, perturbation, seed)
    re = ratio * spacing
    neighbors = find_neighbors(points, re)
    laplacian = component("laplacian", laplacian_name)
    hood = neighbourhood(points, spacing, re, kernel, laplacian, neighbors)
    inside = interior(points, spacing, re)
    a, b, c = coefficients
    centre = points.mean(axis=0)
    x, y = (points - centre).T
    field = a * x**2 + b * y**2 + c * x * y
    exact = 2 * (a + b)
    out = laplacian.apply(hood, field[:, None], inside, np.ones(len(points), bool))[:, 0]
    grad = np.hypot(2 * a * x + c * y, 2 * b * y + c * x)
    scale = abs(exact) + np.abs(a) + np.abs(b) + np.abs(c) + grad[inside] / spacing
    assert np.all(np.abs(out[inside] - exact) <= (FLOOR + LAPLACIAN_SLOPE * perturbation) * scale + 1e-12)


@pytest.mark.parametrize("gradient_name", ["momentum-conserving", "wendland-pair"])
@settings(max_examples=25, deadline=None)
@given(pressures=st.lists(st.floats(-1e5, 1e5), min_size=100, max_size=100), **geometry)
def test_pair_form_gradients_sum_to_zero(gradient_name, pressures, spacing, perturbation, seed):
    kernel = component("kernel", "nonsingular")
    points = lattice(10, spacing, perturbation, seed)
    re = 2.1 * spacing
    neighbors = find_neighbors(points, re)
    everyone = np.ones(len(points), bool)
    field = np.array(pressures)
    hood = Neighbourhood(points, neighbors, re, 1.0, kernel)
    out = component("gradient", gradient_name).apply(hood, field, everyone, everyone)
    magnitude = np.abs(out).sum() + 1e-300
    assert np.all(np.abs(out.sum(axis=0)) <= 1e-12 * magnitude)


@settings(max_examples=20, deadline=None)
@given(slope=st.tuples(st.floats(-10, 10), st.floats(-10, 10)).filter(
    lambda a: np.hypot(*a) > 1e-3), offset=st.floats(-10, 10), **geometry)
@example(slope=(0.0, 1.0), offset=0.0, spacing=0.0625, perturbation=0.09375, seed=14161)
def test_the_corrected_gradient_is_exact_for_linear_fields_up_to_the_edge(
        slope, offset, spacing, perturbation, seed):
    """Where the plain forms lose a neighbourhood side (walls, the free surface), the correction
    matrix restores first-order consistency: at every particle where it exists, edges and
    corners included. It does not exist where the neighbours hardly span the plane (the
    model's own determinant test): a corner particle whose two nearest neighbours were
    perturbed away (found by hypothesis: 3 neighbours, det below the bound) keeps the plain
    form, so the test allows the four corners that."""
    kernel = component("kernel", "nonsingular")
    points = lattice(9, spacing, perturbation, seed)
    re = 2.1 * spacing
    neighbors = find_neighbors(points, re)
    everyone = np.ones(len(points), bool)
    a = np.array(slope)
    field = points @ a + offset * spacing * np.hypot(*a)
    gradient = component("gradient", "corrected", pair="difference")
    hood = neighbourhood(points, spacing, re, kernel, gradient, neighbors)
    out = gradient.apply(hood, field, everyone, everyone)
    corrected = gradient.corrected(hood, everyone, everyone)
    corners = np.isin(np.arange(len(points)), [0, 8, 72, 80])
    assert np.all(corrected | corners)
    assert np.allclose(out[corrected], a, rtol=0.0, atol=1e-8 * np.linalg.norm(a))
    plain = component("gradient", "momentum-conserving").apply(hood, field, everyone, everyone)
    assert np.linalg.norm(plain - a, axis=1).max() > 0.1 * np.linalg.norm(a)


def test_the_literal_cmps_pair_term_cancels_a_linear_gradient():
    """Why `cmps` uses (P_i + P_j) - 2 Phat_i: with Phat_i + Phat_j the pair term is constant for
    a linear field on a lattice and the gradient of hydrostatic pressure vanishes inside."""
    from particleflow.models.gradient.koshizuka import neighbourhood_minimum

    spacing, re = 0.01, 0.021
    points = lattice(11, spacing)
    neighbors = find_neighbors(points, re)
    everyone = np.ones(len(points), bool)
    inside = interior(points, spacing, re)
    field = 9810.0 * (1.0 - points[:, 1])
    low = neighbourhood_minimum(points, field, neighbors.indptr, neighbors.indices, everyone,
                                everyone, re, np.empty((field.size, 2)))[:, 1]
    literal = np.zeros(2)
    i = np.flatnonzero(inside)[len(np.flatnonzero(inside)) // 2]
    for j in neighbors.indices[neighbors.indptr[i]:neighbors.indptr[i + 1]]:
        r = points[j] - points[i]
        if 0.0 < r @ r < re * re:
            literal += (field[i] + field[j] - low[i] - low[j]) * r / (r @ r)
    assert np.linalg.norm(literal) < 1e-9 * 9810.0
    kernel = component("kernel", "nonsingular")
    cmps = component("gradient", "cmps")
    hood = neighbourhood(points, spacing, re, kernel, cmps, neighbors)
    registered_form = cmps.apply(hood, field, inside, everyone)
    assert np.allclose(registered_form[inside], [0.0, -9810.0], rtol=1e-9, atol=1e-6)
