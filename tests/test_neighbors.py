"""The cell-list search against brute force, on spread and on clustered particle sets."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from particleflow.core.neighbors import find_neighbors


def brute_force(points, radius):
    distance2 = ((points[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)
    close = distance2 < radius * radius
    np.fill_diagonal(close, False)
    return [np.flatnonzero(row) for row in close]


@settings(max_examples=60, deadline=None)
@given(points=arrays(np.float64, st.tuples(st.integers(1, 120), st.sampled_from([2, 3])),
                     elements=st.floats(-1.0, 1.0)),
       radius=st.floats(0.05, 0.8),
       crowd=st.integers(0, 80))
def test_lists_are_exactly_the_close_pairs_sorted(points, radius, crowd):
    # a crowd piled into one cell overflows the first buffer and forces the wider second pass
    pile = np.repeat(points[:1], crowd, axis=0) + 1e-4 * np.arange(crowd)[:, None]
    points = np.concatenate([points, pile])
    neighbors = find_neighbors(points, radius)
    expected = brute_force(points, radius)
    assert neighbors.indptr.size == len(points) + 1
    for i, want in enumerate(expected):
        got = neighbors.of(i)
        assert np.array_equal(got, want), i


@settings(max_examples=40, deadline=None)
@given(points=arrays(np.float64, st.tuples(st.integers(1, 120), st.sampled_from([2, 3])),
                     elements=st.floats(-1.0, 1.0)),
       radius=st.floats(0.05, 0.8), share=st.floats(0.1, 0.99), crowd=st.integers(0, 80))
def test_the_shorter_radius_lists_are_the_close_pairs_of_it(points, radius, share, crowd):
    """The inner lists the search keeps and the lists :meth:`Neighbors.within` cuts are both
    exactly the pairs closer than the shorter radius, sorted; other positions get the whole
    lists back (they still hold every pair a loop needs)."""
    pile = np.repeat(points[:1], crowd, axis=0) + 1e-4 * np.arange(crowd)[:, None]
    points = np.concatenate([points, pile])
    inner = radius * share
    searched = find_neighbors(points, radius, inner)
    cut = find_neighbors(points, radius).within(inner, points.copy())
    kept = searched.within(inner, points)
    assert kept.radius == inner and cut.radius == inner
    for i, want in enumerate(brute_force(points, inner)):
        assert np.array_equal(kept.of(i), want), i
        assert np.array_equal(cut.of(i), want), i
    assert searched.within(radius, points) is searched
    moved = points.copy()
    moved[0, 0] += 1e-9
    assert searched.within(inner, moved) is searched


def test_a_loop_over_the_cut_lists_gives_the_same_sums_to_the_bit():
    from particleflow.core.loops import number_density
    from particleflow.testing import REGISTRY

    rng = np.random.default_rng(3)
    spacing = 0.01
    grid = np.stack(np.meshgrid(np.arange(30), np.arange(20)), axis=-1).reshape(-1, 2)
    points = spacing * (grid + 0.2 * rng.normal(size=grid.shape))
    kernel = REGISTRY.create("kernel", {"type": REGISTRY.names("kernel")[0]})
    full = find_neighbors(points, 2.8 * spacing)
    assert full.within(2.1 * spacing, points) is not full
    plain = number_density(points, full, 2.1 * spacing, kernel)
    full._within.clear()
    full.position = None  # as after a restart: the whole lists are used
    assert np.array_equal(number_density(points, full, 2.1 * spacing, kernel), plain)
