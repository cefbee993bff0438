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
