"""The cell-list search against brute force, on spread and on clustered particle sets."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings, strategies as st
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


@settings(max_examples=40, deadline=None)
@given(points=arrays(np.float64, st.tuples(st.integers(2, 120), st.sampled_from([2, 3])),
                     elements=st.floats(-1.0, 1.0)),
       radius=st.floats(0.05, 0.8), share=st.floats(0.1, 0.9), margin=st.floats(0.0, 0.1),
       move=st.floats(0.0, 3.0), seed=st.integers(0, 1000))
@example(points=np.array([[0.0, 0.8125]] + [[0.0, 0.0]] * 9), radius=0.796875, share=0.890625,
         margin=0.09375, move=2.0, seed=0)  # moved beyond the whole lists' reach
def test_inner_lists_with_a_margin_serve_loops_after_small_moves(points, radius, share,
                                                                 margin, move, seed):
    """Lists kept at r (1 + m) hold every pair closer than r after each particle moved by at
    most d, as long as r + 2 d stays within r (1 + m): within() hands them out then, in the
    lists' order, and the whole lists beyond."""
    inner = radius * share
    searched = find_neighbors(points, radius, inner * (1.0 + margin))
    rng = np.random.default_rng(seed)
    step = rng.normal(size=points.shape)
    step *= (move * inner * margin / 2.0) / np.maximum(
        np.sqrt((step * step).sum(axis=1)), 1e-300)[:, None]
    moved = points + step
    largest = np.sqrt(((moved - points) ** 2).sum(axis=1)).max()  # as rounded
    lists = searched.within(inner, moved)
    fits = (inner + 2.0 * largest) * (1.0 + 1e-9) <= inner * (1.0 + margin)
    assert (lists is not searched) == (fits and margin > 0.0) or largest == 0.0
    # the whole lists reach r only while r + 2 d stays within the search's radius: a farther
    # move is the caller's to search again after
    reached = fits or (inner + 2.0 * largest) * (1.0 + 1e-9) <= radius
    for i, want in enumerate(brute_force(moved, inner)):
        got = lists.of(i)
        assert np.isin(want, got).all() or not reached, i  # every close pair is there
        full = searched.of(i)
        assert np.array_equal(got, full[np.isin(full, got)]), i  # in the lists' order
    broken = moved.copy()
    broken[0, 0] = np.nan
    assert searched.within(inner, broken) is searched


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
    # and over lists kept with a margin, after the particles moved within it
    margined = find_neighbors(points, 2.8 * spacing, 2.1 * spacing * 1.03)
    moved = points + 0.01 * spacing * rng.uniform(-1.0, 1.0, size=points.shape)
    assert margined.within(2.1 * spacing, moved) is not margined
    full = find_neighbors(points, 2.8 * spacing)
    full.position = None
    assert np.array_equal(number_density(moved, margined, 2.1 * spacing, kernel),
                          number_density(moved, full, 2.1 * spacing, kernel))


def test_the_collision_over_the_kept_lists_moves_as_over_the_whole_lists():
    from particleflow.core.bundles import CollisionInputs
    from particleflow.core.state import FLUID, WALL
    from particleflow.models.collision.koshizuka import KoshizukaCollision

    rng = np.random.default_rng(11)
    spacing = 0.01
    grid = np.stack(np.meshgrid(np.arange(30), np.arange(20)), axis=-1).reshape(-1, 2)
    points = spacing * (grid + 0.3 * rng.normal(size=grid.shape))  # many pairs under 0.8 l0
    velocity = rng.normal(size=points.shape)
    kind = np.where(grid[:, 1] < 2, WALL, FLUID).astype(np.int8)
    results = []
    for inner in (2.1 * spacing * 1.03, 0.0):
        neighbors = find_neighbors(points, 2.8 * spacing, inner)
        position, moved = points.copy(), velocity.copy()
        KoshizukaCollision().apply(CollisionInputs(position, moved, kind, neighbors, 1e-4,
                                                   spacing))
        results.append((position, moved))
    assert not np.array_equal(results[0][1], velocity)  # pairs did collide
    assert np.array_equal(results[0][0], results[1][0])
    assert np.array_equal(results[0][1], results[1][1])


@settings(max_examples=30, deadline=None)
@given(points=arrays(np.float64, st.tuples(st.integers(2, 80), st.just(2)),
                     elements=st.floats(-1.0, 1.0)),
       radius=st.floats(0.05, 0.8), share=st.floats(0.0, 1.0), seed=st.integers(0, 1000))
def test_the_neighbours_of_a_set_are_where_its_weight_sum_is_positive(points, radius, share,
                                                                      seed):
    """``neighbours_of`` stops at a particle's first member within re: the same particles as
    a pair sum of the kernel weight over the members being > 0, for every registered kernel
    (whose weights are >= 0)."""
    from particleflow.core.loops import neighbours_of
    from particleflow.core.specialise import specialise
    from particleflow.core.templates import scalar_pair_sum, weight_term
    from particleflow.testing import REGISTRY

    members = np.random.default_rng(seed).random(len(points)) < share
    neighbors = find_neighbors(points, radius)
    for name in REGISTRY.names("kernel"):
        kernel = REGISTRY.create("kernel", {"type": name})
        total = np.empty(len(points))
        specialise(scalar_pair_sum, kernel.weight, term=weight_term)(
            points, points, neighbors.indptr, neighbors.indices,
            np.ones(len(points), dtype=np.bool_), members, radius, 1.0, total)
        assert np.array_equal(neighbours_of(points, neighbors, radius, kernel, members),
                              (total > 0.0) | members), name


def _same_lists(got, want, inner):
    assert np.array_equal(got.indptr, want.indptr) and np.array_equal(got.indices, want.indices)
    assert got.indptr.dtype == want.indptr.dtype and got.indices.dtype == want.indices.dtype
    if inner:
        assert np.array_equal(got._within[inner].indptr, want._within[inner].indptr)
        assert np.array_equal(got._within[inner].indices, want._within[inner].indices)


@settings(max_examples=40, deadline=None)
@given(points=arrays(np.float64, st.tuples(st.integers(2, 120), st.sampled_from([2, 3])),
                     elements=st.floats(-1.0, 1.0)),
       radius=st.floats(0.05, 0.8), share=st.sampled_from([0.0, 0.75]),
       skin=st.floats(0.01, 0.5), moves=st.lists(st.floats(0.0, 1.5), min_size=1, max_size=4),
       seed=st.integers(0, 1000))
def test_skin_lists_are_the_searchs_lists_after_any_moves(points, radius, share, skin, moves,
                                                          seed):
    """Lists searched with a skin and cut at later positions are a fresh search's there, the
    inner lists too, to the bit; they are searched again exactly when some particle moved
    past half the skin (up to the rounding room), and reused otherwise."""
    from particleflow.core.neighbors import SkinLists

    inner = radius * share
    skin = skin * radius
    lists = SkinLists(skin)
    rng = np.random.default_rng(seed)
    searched_at = points.copy()
    assert lists.find(points, radius, inner).radius == radius and lists.searches == 1
    for move in moves:
        step = rng.normal(size=points.shape)
        step *= (move * skin / 2.0) / np.maximum(np.sqrt((step * step).sum(axis=1)),
                                                 1e-300)[:, None]
        points = points + step
        largest = np.sqrt(((points - searched_at) ** 2).sum(axis=1)).max()
        before = lists.searches
        got = lists.find(points, radius, inner)
        searched = lists.searches > before
        # reused only while it may be; searched again where a move could bring a pair in
        assert searched == (not (radius + 2.0 * largest) * (1.0 + 1e-9) < radius + skin)
        if searched:
            searched_at = points.copy()
        _same_lists(got, find_neighbors(points, radius, inner), inner)


def test_skin_lists_search_again_when_one_particle_moves_far():
    """One particle crossing the skin towards another: reusing the lists would miss the new
    pair, so they are searched again; NaN positions are refused as by the search."""
    import pytest

    from particleflow.core.neighbors import SkinLists

    points = np.array([[0.0, 0.0], [0.3, 0.0], [1.0, 0.0]])
    lists = SkinLists(0.1)
    assert lists.find(points, 0.5).of(0).tolist() == [1]
    points[2, 0] = 0.45  # moved 0.55: the pair (0, 2) is new
    assert lists.find(points, 0.5).of(0).tolist() == [1, 2] and lists.searches == 2
    points[1, 0] = 0.32  # 0.02 < 0.05: reused
    assert lists.find(points, 0.5).of(0).tolist() == [1, 2] and lists.searches == 2
    points[0, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        lists.find(points, 0.5)
    with pytest.raises(ValueError, match="skin"):
        SkinLists(-1.0)
