"""The compiled forming of a factored matrix (core/forming.py) is scipy's to the bit: the same
entries, in the same places, with the same values, exact zeros left out as scipy leaves them."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings, strategies as st

from particleflow.core.forming import product_sum
from particleflow.core.sparse import FactoredMatrix, filtered


def scipy_formed(matrix: FactoredMatrix) -> sp.csr_matrix:
    """M formed by scipy's products alone, as FactoredMatrix.tocsr did before the compiled
    products: the reference."""
    formed = matrix.rest.copy()
    if np.any(matrix.diagonal_part):
        formed = (formed + sp.diags(matrix.diagonal_part)).tocsr()
    if matrix.transfer is not None:
        formed = (matrix.transfer.T.tocsr() @ (formed @ matrix.transfer)).tocsr()
        if matrix.gram is not None:
            reduced_gram = (matrix.gram @ matrix.transfer).tocsr()
            formed = (formed + reduced_gram.T.tocsr() @ reduced_gram).tocsr()
        if np.any(matrix.outer_diagonal):
            formed = (formed + sp.diags(matrix.outer_diagonal)).tocsr()
    elif matrix.gram is not None:
        formed = (formed + (matrix.gram.T.tocsr() @ matrix.gram)).tocsr()
    formed.sort_indices()
    return formed


def same_bits(a: sp.csr_matrix, b: sp.csr_matrix) -> bool:
    return (a.shape == b.shape and np.array_equal(a.indptr, b.indptr)
            and np.array_equal(a.indices, b.indices)
            and np.array_equal(a.data.view(np.uint64), b.data.view(np.uint64)))


def random_csr(rng, rows, cols, density, integers, unsorted=False):
    matrix = sp.random(rows, cols, density=density, format="csr", random_state=rng)
    if integers:  # small whole numbers: many sums cancel to exactly zero
        matrix.data = rng.integers(-2, 3, size=matrix.nnz).astype(np.float64)
    if unsorted:  # the rows' entries out of order, as the gradient's rows come
        for r in range(rows):
            lo, hi = matrix.indptr[r], matrix.indptr[r + 1]
            order = rng.permutation(hi - lo)
            matrix.indices[lo:hi] = matrix.indices[lo:hi][order]
            matrix.data[lo:hi] = matrix.data[lo:hi][order]
        matrix.has_sorted_indices = False
    return matrix


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 40), integers=st.booleans(),
       composed=st.booleans(), with_diagonal=st.booleans(), with_outer=st.booleans())
def test_a_formed_factored_matrix_is_scipys_to_the_bit(seed, n, integers, composed,
                                                        with_diagonal, with_outer):
    rng = np.random.default_rng(seed)
    gram = random_csr(rng, 2 * n, n, 0.3, integers, unsorted=True)
    rest = random_csr(rng, n, n, 0.2, integers)
    m = max(1, n - 2)
    transfer = random_csr(rng, n, m, 0.3, integers) if composed else None

    def values(size):
        return rng.integers(-1, 2, size).astype(float) if integers else rng.normal(size=size)

    if not integers:  # a full diagonal in each term, where the order of the sums shows
        rest = (rest + sp.diags(values(n))).tocsr()
        if composed:
            transfer = (transfer + sp.eye(n, m)).tocsr()
    diagonal = values(n) if with_diagonal else None
    outer = values(m) if with_outer and composed else None
    matrix = FactoredMatrix(gram, rest, diagonal, transfer, outer)
    assert same_bits(matrix.tocsr(), scipy_formed(matrix))


def test_a_product_with_cancellations_stores_no_zeros():
    a = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, -1.0]]))
    b = sp.csr_matrix(np.array([[1.0, 1.0], [-1.0, 1.0]]))
    product = product_sum(a, b)  # [[0, 2], [2, 0]]
    assert same_bits(product, sp.csr_matrix(np.array([[0.0, 2.0], [2.0, 0.0]])))
    beside = sp.csr_matrix(np.array([[0.0, -2.0], [0.0, 0.0]]))
    total = product_sum(a, b, beside=beside, outer=np.array([3.0, -0.0]))
    assert total.nnz == 2 and total.toarray().tolist() == [[3.0, 0.0], [2.0, 0.0]]


def test_rows_whose_columns_lie_far_apart_are_put_in_order_too():
    # a row spanning many more columns than it holds is sorted, not scanned
    n = 2000
    a = sp.csr_matrix((np.ones(2), ([0, 0], [0, 1])), shape=(1, 2))
    b = sp.csr_matrix((np.array([1.0, 2.0, 3.0, 4.0]), ([0, 0, 1, 1], [n - 1, 0, 7, n - 2])),
                      shape=(2, n))
    product = product_sum(a, b)
    assert product.indices.tolist() == [0, 7, n - 2, n - 1]
    assert product.data.tolist() == [2.0, 3.0, 4.0, 1.0]


def test_mismatched_shapes_are_refused():
    a = sp.csr_matrix(np.eye(3))
    with pytest.raises(ValueError, match="A is"):
        product_sum(a, sp.csr_matrix(np.eye(2)))
    with pytest.raises(ValueError, match="X is"):
        product_sum(a, a, beside=sp.csr_matrix(np.eye(2)))
    with pytest.raises(ValueError, match="outer diagonal"):
        product_sum(a, a, outer=np.ones(2))


def serial_filtered(matrix: sp.csr_matrix, threshold: float) -> sp.csr_matrix:
    """The filter as one plain loop (the serial form it had before it was compiled in
    parallel): the reference."""
    matrix = sp.csr_matrix(matrix)
    matrix.sort_indices()
    diagonal = matrix.diagonal()
    rows, columns, values = [], [], []
    for r in range(matrix.shape[0]):
        dropped, own = 0.0, None
        for k in range(matrix.indptr[r], matrix.indptr[r + 1]):
            c, a = matrix.indices[k], matrix.data[k]
            if c != r and abs(a) < threshold * np.sqrt(abs(diagonal[r] * diagonal[c])):
                dropped += a
                continue
            if c == r:
                own = len(values)
            rows.append(r), columns.append(c), values.append(a)
        if own is None:
            rows.append(r), columns.append(r), values.append(0.0)
            own = len(values) - 1
        values[own] += dropped
    out = sp.csr_matrix((values, (rows, columns)), shape=matrix.shape)
    out.sort_indices()
    return out


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 30),
       threshold=st.sampled_from([0.0, 0.02, 0.3, 1.0]), missing=st.booleans())
def test_the_filter_keeps_strong_entries_and_lumps_the_rest_to_the_bit(seed, n, threshold,
                                                                         missing):
    rng = np.random.default_rng(seed)
    matrix = random_csr(rng, n, n, 0.4, integers=False).tolil()
    matrix.setdiag(rng.uniform(0.5, 2.0, n))
    if missing:  # some rows without a stored diagonal: it is made, in its sorted place
        for r in rng.choice(n, size=max(1, n // 3), replace=False):
            matrix[r, r] = 0.0
    matrix = matrix.tocsr()
    matrix.eliminate_zeros()
    matrix.data = rng.normal(size=matrix.nnz) * np.where(
        np.repeat(np.arange(n), np.diff(matrix.indptr)) == matrix.indices, 3.0, 1.0)
    assert same_bits(filtered(matrix, threshold), serial_filtered(matrix, threshold))


def test_an_unordered_product_holds_the_ordered_ones_entries():
    rng = np.random.default_rng(5)
    a = random_csr(rng, 40, 30, 0.2, integers=False, unsorted=True)
    b = random_csr(rng, 30, 400, 0.05, integers=False, unsorted=True)
    unordered = product_sum(a, b, ordered=False)
    assert not unordered.has_sorted_indices
    put_in_order = unordered.copy()
    put_in_order.sort_indices()
    assert same_bits(put_in_order, product_sum(a, b))
    # and the Gram product from it is the same to the bit
    assert same_bits(product_sum(unordered.T.tocsr(), unordered),
                     product_sum(put_in_order.T.tocsr(), put_in_order))
