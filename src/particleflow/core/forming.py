"""The sparse products that form a factored PPE matrix, compiled, with scipy's bits.

An AMG rebuild forms M = T^T (U^T U + V + diag d) T + diag e from its factors
(:class:`~particleflow.core.sparse.FactoredMatrix`). scipy forms the Gram part, (U T)^T (U T),
by Gustavson's row-by-row product, single-threaded, with a linked list per row and a pass
that counts first; then adds, sorts and copies the 800,000 entries of the 4 mm case three
more times: about 100 ms of a rebuild's 190 at the start of the 4 mm case (docs/performance.md,
"Forming the matrix in compiled loops, and when to rebuild the hierarchy"). Here one compiled
function computes a product's rows in parallel, adds the matrix beside it and the outer
diagonal, and writes each row sorted, in one pass after a count.

The result is scipy's to the bit, so that a run's physics is unchanged: each entry is summed
in scipy's order (row p of A B accumulates ``a_pk b_kq`` over A's row p in its stored order,
from zero), the further terms are added as scipy's ``+`` adds them, ``(X + A B) + e``, and an
entry whose sum is exactly zero is not stored, as scipy stores none (tests/test_forming.py
compares the arrays). For the Gram product A is W^T as scipy's ``W.T.tocsr()`` lays it out,
its row p holding column p of W in ascending row order.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp

#: parallel chunks per thread: each chunk owns its accumulators (n-vectors, so few chunks)
_CHUNKS_PER_THREAD = 4
#: a row whose columns span fewer than this many times their count is put in order by a scan
_SCAN_SPAN = 16


@nb.njit(cache=True, parallel=True)
def _row_counts(a_indptr, a_indices, b_indptr, b_indices, x_indptr, x_indices, diagonal,
                n_col, chunks):
    """Row p's distinct columns in A B + X (+ the diagonal where ``diagonal[p]``): an upper
    bound on what is stored (a sum can be exactly zero)."""
    n = a_indptr.size - 1
    counts = np.zeros(n, dtype=np.int64)
    size = (n + chunks - 1) // max(chunks, 1)
    for c in nb.prange(chunks):
        mark = np.full(n_col, -1, dtype=np.int64)
        for p in range(c * size, min(n, (c + 1) * size)):
            count = 0
            for kk in range(a_indptr[p], a_indptr[p + 1]):
                k = a_indices[kk]
                for qq in range(b_indptr[k], b_indptr[k + 1]):
                    q = b_indices[qq]
                    if mark[q] != p:
                        mark[q] = p
                        count += 1
            for qq in range(x_indptr[p], x_indptr[p + 1]):
                q = x_indices[qq]
                if mark[q] != p:
                    mark[q] = p
                    count += 1
            if diagonal[p] and p < n_col and mark[p] != p:
                count += 1
            counts[p] = count
    return counts


@nb.njit(cache=True, parallel=True)
def _fill_rows(a_indptr, a_indices, a_data, b_indptr, b_indices, b_data, x_indptr, x_indices,
               x_data, outer, n_col, indptr, out_indices, out_data, chunks, ordered):
    """Rows of (X + A B) + diag(outer), sorted where ``ordered``, each written from
    ``indptr[p]``; returns how many each kept (zero sums dropped)."""
    n = a_indptr.size - 1
    kept = np.zeros(n, dtype=np.int64)
    size = (n + chunks - 1) // max(chunks, 1)
    for c in nb.prange(chunks):
        product = np.zeros(n_col)
        beside = np.zeros(n_col)
        mark = np.full(n_col, -1, dtype=np.int64)
        columns = np.empty(n_col, dtype=np.int64)
        for p in range(c * size, min(n, (c + 1) * size)):
            m = 0
            low, high = n_col, -1
            for kk in range(a_indptr[p], a_indptr[p + 1]):
                k = a_indices[kk]
                v = a_data[kk]
                for qq in range(b_indptr[k], b_indptr[k + 1]):
                    q = b_indices[qq]
                    product[q] += v * b_data[qq]
                    if mark[q] != p:
                        mark[q] = p
                        columns[m] = q
                        m += 1
                        low, high = min(low, q), max(high, q)
            for qq in range(x_indptr[p], x_indptr[p + 1]):
                q = x_indices[qq]
                beside[q] += x_data[qq]
                if mark[q] != p:
                    mark[q] = p
                    columns[m] = q
                    m += 1
                    low, high = min(low, q), max(high, q)
            if outer[p] != 0.0 and p < n_col and mark[p] != p:
                mark[p] = p
                columns[m] = p
                m += 1
                low, high = min(low, p), max(high, p)
            if not ordered:
                pass
            elif high - low < _SCAN_SPAN * m:
                # the columns in order by a scan of the marks: a row of a spatially ordered
                # lattice spans a few hundred columns, cheaper to scan than to sort
                m = 0
                for q in range(low, high + 1):
                    if mark[q] == p:
                        columns[m] = q
                        m += 1
            else:  # once the particles have mixed, their rows span the whole range
                columns[:m].sort()
            w = indptr[p]
            for j in range(m):
                q = columns[j]
                value = beside[q] + product[q]
                if q == p:
                    value = value + outer[p]
                product[q] = 0.0
                beside[q] = 0.0
                if value != 0.0:
                    out_indices[w] = q
                    out_data[w] = value
                    w += 1
            kept[p] = w - indptr[p]
    return kept


def _index(array, unsigned):
    """Unsigned, so that numba drops its wrap-around test on every indexed load (a view where
    the width matches: scipy's indices are never negative)."""
    array = np.ascontiguousarray(array)
    if array.dtype.itemsize == np.dtype(unsigned).itemsize:
        return array.view(unsigned)
    return array.astype(unsigned)


def product_sum(a: sp.csr_matrix, b: sp.csr_matrix, beside: sp.csr_matrix | None = None,
                outer: np.ndarray | None = None, ordered: bool = True) -> sp.csr_matrix:
    """(X + A B) + diag(outer), sorted CSR, equal to the bit to scipy's
    ``((X + A @ B) + sp.diags(outer)).tocsr()`` followed by ``sort_indices()`` (without
    ``beside`` or ``outer``, to ``(A @ B)`` sorted). ``ordered = False`` leaves each row's
    entries in the order first met: the same entries and values, for a factor whose row order
    nothing reads (a Gram product's values do not depend on it)."""
    n, n_col = a.shape[0], b.shape[1]
    if a.shape[1] != b.shape[0]:
        raise ValueError(f"A is {a.shape}, B {b.shape}")
    if beside is None:
        beside = sp.csr_matrix((n, n_col))
    if beside.shape != (n, n_col):
        raise ValueError(f"X is {beside.shape}, A B {(n, n_col)}")
    outer = np.zeros(n) if outer is None else np.ascontiguousarray(outer, dtype=np.float64)
    if outer.shape != (n,):
        raise ValueError(f"the outer diagonal has shape {outer.shape}, not ({n},)")
    unsigned = np.uint64 if max(a.nnz, b.nnz, beside.nnz, n, n_col) >= 2**31 else np.uint32
    arrays = []
    for matrix in (a, b, beside):
        arrays.append((_index(matrix.indptr, unsigned), _index(matrix.indices, unsigned),
                       np.ascontiguousarray(matrix.data, dtype=np.float64)))
    (ap, ai, ad), (bp, bi, bd), (xp, xi, xd) = arrays
    chunks = _CHUNKS_PER_THREAD * nb.get_num_threads()
    counts = _row_counts(ap, ai, bp, bi, xp, xi, outer != 0.0, n_col, chunks)
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    indices = np.empty(indptr[-1], dtype=np.int64)
    data = np.empty(indptr[-1])
    kept = _fill_rows(ap, ai, ad, bp, bi, bd, xp, xi, xd, outer, n_col, indptr, indices, data,
                      chunks, bool(ordered))
    if not np.array_equal(kept, counts):  # exact zeros: close the gaps they left
        starts = np.repeat(indptr[:-1], kept)
        within = np.arange(starts.size) - np.repeat(np.cumsum(kept) - kept, kept)
        indices, data = indices[starts + within], data[starts + within]
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(kept, out=indptr[1:])
    index_type = np.int32 if max(indptr[-1], n_col) < 2**31 else np.int64
    result = sp.csr_matrix((data, indices.astype(index_type), indptr.astype(index_type)),
                           shape=(n, n_col))
    result.has_sorted_indices = bool(ordered)
    return result
