"""A PPE matrix kept as its factors (core/sparse.py: U^T U + V + diag(d)) behaves as the matrix
it stands for: products, diagonal, the reduction T^T M T and the unanchored rows."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings, strategies as st

from particleflow.core.sparse import FactoredMatrix, assembled, factored_product
from particleflow.scheme.stages import _floating


def _factored(seed: int, density: float, n: int = 30, gram_rows: int = 45):
    rng = np.random.default_rng(seed)
    gram = sp.random(gram_rows, n, density=density, format="csr", random_state=rng)
    rest = sp.random(n, n, density=density / 2, format="csr", random_state=rng)
    rest = (rest + rest.T).tocsr()
    return FactoredMatrix(gram, rest, rng.random(n) * (rng.random(n) < 0.3)), rng


def _formed(m: FactoredMatrix) -> np.ndarray:
    return (m.gram.T @ m.gram + m.rest).toarray() + np.diag(m.diagonal_part)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.02, 0.4))
def test_a_factored_matrix_is_the_matrix_it_stands_for(seed, density):
    factored, rng = _factored(seed, density)
    expected = _formed(factored)
    x = rng.normal(size=factored.shape[0])
    scale = np.abs(expected).max() * np.abs(x).sum() + 1e-300
    assert np.allclose(factored @ x, expected @ x, rtol=0, atol=1e-13 * scale)
    assert np.allclose(factored.product(x), expected @ x, rtol=0, atol=1e-13 * scale)
    assert np.allclose(factored.diagonal(), np.diag(expected), rtol=0, atol=1e-13 * scale)
    formed = assembled(factored)
    assert sp.isspmatrix_csr(formed) and formed.has_sorted_indices
    assert np.allclose(formed.toarray(), expected, rtol=0, atol=1e-13 * scale)
    transfer = (sp.random(30, 30, density=0.1, format="csr", random_state=rng)
                + sp.identity(30)).tocsr()
    expected_reduced = transfer.T @ expected @ transfer
    for plain in (False, True):  # composed with T, and a plain matrix reduced by products
        reduced = (FactoredMatrix(None, sp.csr_matrix(expected)) if plain
                   else factored).reduced(transfer)
        assert (reduced.transfer is None) == plain
        shift = rng.random(30)
        reduced.add_diagonal(shift)
        want = expected_reduced + np.diag(shift)
        tolerance = 1e-12 * np.abs(want).max() * np.abs(x).sum()
        assert np.allclose(reduced @ x, want @ x, rtol=0, atol=tolerance)
        assert np.allclose(reduced.product(x), want @ x, rtol=0, atol=tolerance)
        assert np.allclose(reduced.tocsr().toarray(), want, rtol=0, atol=tolerance)
        assert np.allclose(reduced.diagonal(), np.diag(want), rtol=0, atol=tolerance)
        y = np.empty(30)
        total = factored_product(*reduced.arrays(), x, y)
        assert np.allclose(y, want @ x, rtol=0, atol=tolerance)
        assert np.isclose(total, x @ y, rtol=1e-12)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.02, 0.4))
def test_a_given_gram_diagonal_is_what_the_matrix_and_its_reduction_read(seed, density):
    factored, rng = _factored(seed, density)
    summed = factored.gram_diagonal()  # summed from U once, then kept
    assert np.array_equal(summed, np.diag((factored.gram.T @ factored.gram).toarray()))
    assert factored.gram_diagonal() is summed
    given_diagonal = rng.random(factored.shape[0])  # not U's: shows it is the one read
    marked = FactoredMatrix(factored.gram, factored.rest, factored.diagonal_part,
                            gram_diagonal=given_diagonal)
    assert np.array_equal(marked.diagonal(),
                          factored.rest.diagonal() + factored.diagonal_part + given_diagonal)
    transfer = sp.identity(factored.shape[0], format="csr")
    assert marked.reduced(transfer).gram_diagonal() is marked.gram_diagonal()
    with pytest.raises(ValueError, match="diagonal has shape"):
        FactoredMatrix(factored.gram, factored.rest, gram_diagonal=given_diagonal[1:])


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.005, 0.1))
def test_unanchored_rows_are_those_no_coupling_links_to_an_anchor(seed, density):
    factored, rng = _factored(seed, density, n=40, gram_rows=10)
    anchored = rng.random(40) < 0.1
    formed = _formed(factored) != 0.0
    np.fill_diagonal(formed, False)
    reached = anchored.copy()
    for _ in range(40):  # transitive closure by repeated steps
        reached |= formed[reached].any(axis=0)
    assert np.array_equal(factored.unanchored(anchored), ~reached)
    assert np.array_equal(_floating(factored, anchored), ~reached)
    assert np.array_equal(_floating(factored.tocsr(), anchored), ~reached)


def test_a_csr_matrix_applies_as_itself_to_the_bit():
    """The defaults' own CSR systems (no U, d = 0) run the compiled CG as before the factoring."""
    rng = np.random.default_rng(2)
    matrix = sp.random(50, 50, density=0.2, format="csr", random_state=rng)
    x = rng.normal(size=50)
    y = np.empty(50)
    factored_product(*FactoredMatrix.of(matrix).arrays(), x, y)
    assert np.array_equal(y, matrix @ x)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.02, 0.4), scale=st.floats(1.0, 20.0))
def test_the_surrogate_is_the_scaled_rest_through_the_same_reduction(seed, density, scale):
    factored, rng = _factored(seed, density)
    assert factored.surrogate() is None  # offered only where the PPE says what it is
    offered = FactoredMatrix(factored.gram, factored.rest, factored.diagonal_part,
                             surrogate_scale=scale)
    transfer = (sp.random(30, 30, density=0.1, format="csr", random_state=rng)
                + sp.identity(30)).tocsr()
    reduced = offered.reduced(transfer)
    shift = rng.random(30)
    reduced.add_diagonal(shift)
    inner = scale * factored.rest.toarray() + np.diag(factored.diagonal_part)
    want = transfer.T @ inner @ transfer + np.diag(shift)
    surrogate = reduced.surrogate()
    assert sp.isspmatrix_csr(surrogate) and surrogate.has_sorted_indices
    assert np.allclose(surrogate.toarray(), want, rtol=0, atol=1e-12 * np.abs(want).max())
    # the surrogate leaves the matrix itself alone
    assert np.allclose(reduced.tocsr().toarray(), transfer.T @ _formed(factored) @ transfer
                       + np.diag(shift), rtol=0, atol=1e-12 * np.abs(want).max())


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.05, 0.5),
       threshold=st.floats(0.0, 0.5))
def test_the_filtered_matrix_drops_weak_couplings_and_keeps_row_sums(seed, density, threshold):
    from particleflow.core.sparse import filtered

    rng = np.random.default_rng(seed)
    n = 25
    half = sp.random(n, n, density=density, format="csr", random_state=rng,
                     data_rvs=lambda k: rng.normal(size=k))
    matrix = (half + half.T + sp.diags(rng.random(n) * 5 + 1.0)).tocsr()
    out = filtered(matrix, threshold)
    dense, kept = matrix.toarray(), out.toarray()
    assert out.has_sorted_indices and np.allclose(kept, kept.T, rtol=0, atol=1e-14)
    assert np.allclose(kept.sum(axis=1), dense.sum(axis=1), rtol=0, atol=1e-12)
    scale = np.sqrt(np.abs(np.outer(np.diag(dense), np.diag(dense))))
    off = ~np.eye(n, dtype=bool)
    weak = off & (np.abs(dense) < threshold * scale)
    assert np.all(kept[weak] == 0.0)
    assert np.array_equal(kept[off & ~weak], dense[off & ~weak])
    if threshold == 0.0:
        assert np.array_equal(kept, dense)


def _grouped_gram(rng, n, groups, block, density, repeats=False):
    """U with its rows in ``groups`` groups of ``block`` rows of one random column pattern
    each (a particle's gradient components), and the patterns; ``repeats``: two columns met
    twice in a row, as image pairs make them."""
    indptr, indices, data, patterns = [0], [], [], []
    for _ in range(groups):
        pattern = np.flatnonzero(rng.random(n) < density)
        if repeats and pattern.size:
            pattern = np.concatenate([pattern, rng.choice(pattern, 2)])
        patterns.append(pattern)
        for _ in range(block):
            indices.extend(pattern)
            data.extend(rng.normal(size=pattern.size))
            indptr.append(len(indices))
    gram = sp.csr_matrix((np.asarray(data), np.asarray(indices, dtype=np.int32),
                          np.asarray(indptr, dtype=np.int32)), shape=(groups * block, n))
    return gram, patterns


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.05, 0.5), block=st.sampled_from([2, 3]),
       repeats=st.booleans())
def test_rows_in_groups_of_one_pattern_apply_to_the_bit(seed, density, block, repeats):
    """U's rows in groups of one column pattern (a particle's gradient components) are
    applied a group at a time, with the one-row loop's sums to the bit, a column met twice in
    a row (as image pairs make it) included; a false claim is refused."""
    rng = np.random.default_rng(seed)
    n = 25
    gram, _ = _grouped_gram(rng, n, 12, block, density, repeats)
    rest = sp.random(n, n, density=0.1, format="csr", random_state=rng)
    diagonal = rng.random(n)
    plain = FactoredMatrix(gram, rest, diagonal)
    blocked = FactoredMatrix(gram, rest, diagonal, gram_block=block)
    x = rng.normal(size=n)
    assert np.array_equal(blocked.product(x), plain.product(x))
    transfer = (sp.random(n, n, density=0.1, format="csr", random_state=rng)
                + sp.identity(n)).tocsr()
    assert blocked.reduced(transfer).gram_block == block
    assert np.array_equal(blocked.reduced(transfer).product(x),
                          plain.reduced(transfer).product(x))
    if gram.nnz:
        broken = gram.copy()
        broken.indices[0] = (broken.indices[0] + 1) % n
        with pytest.raises(ValueError, match="groups"):
            FactoredMatrix(broken, rest, diagonal, gram_block=block)
    with pytest.raises(ValueError, match="groups"):
        FactoredMatrix(gram[:-1], rest, diagonal, gram_block=block)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.05, 0.5), block=st.sampled_from([1, 2]))
def test_the_gram_factors_own_products_are_scipys_to_the_bit(seed, density, block):
    """The exact projection's right-hand side takes U^T h and U^T U x from U alone (a
    factored matrix with an empty V): scipy's ``gram.T @ h`` and ``gram.T @ (gram @ x)``,
    sum for sum (a zero's sign aside, which == does not see)."""
    rng = np.random.default_rng(seed)
    n = 25
    gram, _ = _grouped_gram(rng, n, 12, block, density)
    alone = FactoredMatrix(gram, sp.csr_matrix((n, n)), gram_block=block)
    values, x = rng.normal(size=gram.shape[0]), rng.normal(size=n)
    assert np.array_equal(alone.gram_transposed(values), gram.T @ values)
    assert np.array_equal(alone.product(x), gram.T @ (gram @ x))


def test_the_kept_diagonal_of_v_follows_its_changes():
    factored, rng = _factored(7, 0.2)
    first = factored.diagonal().copy()
    assert np.array_equal(first, np.diag(_formed(factored)))
    extra = sp.random(30, 30, density=0.1, format="csr", random_state=rng)
    factored.add_rest(extra + extra.T)
    assert np.allclose(factored.diagonal(), np.diag(_formed(factored)), rtol=0, atol=1e-12)
    factored.rest.data += 1.0  # in place, as the quasi-compressible shift does
    factored.rest_changed()
    assert np.allclose(factored.diagonal(), np.diag(_formed(factored)), rtol=0, atol=1e-12)
    transfer = (sp.random(30, 30, density=0.1, format="csr", random_state=rng)
                + sp.identity(30)).tocsr()
    reduced = factored.reduced(transfer)
    assert np.array_equal(reduced.rest_diagonal(), factored.rest.diagonal())


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.02, 0.3), share=st.floats(0.0, 0.3))
def test_covered_rows_leave_the_unanchored_rows_as_they_are(seed, density, share):
    """V's rows whose couplings lie inside a group of U that holds the row (the exact
    projection's fluid rows) are not read by the floating-group search: the same rows."""
    rng = np.random.default_rng(seed)
    n, block = 40, 2
    gram, patterns = _grouped_gram(rng, n, 15, block, density)
    rest_rows, rest_cols = [], []
    covered = np.zeros(n, dtype=np.bool_)
    for pattern in patterns:
        if pattern.size:
            own = rng.choice(pattern)
            if not covered[own]:
                covered[own] = True
                inside = pattern[rng.random(pattern.size) < 0.5]
                rest_rows.extend([own] * inside.size)
                rest_cols.extend(inside)
    for row in np.flatnonzero(~covered):  # the others: any couplings
        cols = np.flatnonzero(rng.random(n) < density / 3)
        rest_rows.extend([row] * cols.size)
        rest_cols.extend(cols)
    rest = sp.csr_matrix((np.ones(len(rest_rows)), (rest_rows, rest_cols)), shape=(n, n))
    anchored = rng.random(n) < share
    plain = FactoredMatrix(gram, rest, gram_block=block)
    skipping = FactoredMatrix(gram, rest, gram_block=block, covered=covered)
    assert np.array_equal(skipping.unanchored(anchored), plain.unanchored(anchored))
    skipping.add_rest(sp.identity(n, format="csr"))  # unknown couplings: every row read again
    assert skipping.covered is None
