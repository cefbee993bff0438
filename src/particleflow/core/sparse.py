"""Compiled helpers for the sparse matrices of the pressure stage (CSR, sorted column indices).

scipy's general routines pay for generality on the hot path: ``wa * A + wb * B`` makes two
scaled copies and a third matrix (6.5 ms a step on the paper's case, docs/performance.md).
These do the same arithmetic in one pass, in the same order, so the results are identical to
the bit.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp


@nb.njit(cache=True, inline="always")
def _merged_row(a_indptr, a_indices, a_data, wa, b_indptr, b_indices, b_data, wb, r, indices,
                data, slot):
    """Row r of wa A + wb B, exact zeros left out (as scipy's sum does): written from ``slot``
    on, or only counted where ``slot`` < 0. Returns the row's entry count."""
    p, q, count = a_indptr[r], b_indptr[r], 0
    pe, qe = a_indptr[r + 1], b_indptr[r + 1]
    while p < pe or q < qe:
        if q >= qe or (p < pe and a_indices[p] < b_indices[q]):
            column, value = a_indices[p], wa * a_data[p]
            p += 1
        elif p >= pe or b_indices[q] < a_indices[p]:
            column, value = b_indices[q], wb * b_data[q]
            q += 1
        else:
            column, value = a_indices[p], wa * a_data[p] + wb * b_data[q]
            p += 1
            q += 1
        if value != 0.0:
            if slot >= 0:
                indices[slot + count] = column
                data[slot + count] = value
            count += 1
    return count


@nb.njit(cache=True, parallel=True)
def _weighted_sum_loop(a_indptr, a_indices, a_data, wa, b_indptr, b_indices, b_data, wb):
    """CSR arrays of wa A + wb B for sorted CSR A and B of one shape: count, then fill."""
    n = a_indptr.size - 1
    count = np.zeros(n + 1, dtype=np.int64)
    no_indices = np.empty(0, dtype=a_indices.dtype)
    no_data = np.empty(0)
    for r in nb.prange(n):
        count[r + 1] = _merged_row(a_indptr, a_indices, a_data, wa, b_indptr, b_indices, b_data,
                                   wb, r, no_indices, no_data, -1)
    indptr = np.cumsum(count)
    indices = np.empty(indptr[n], dtype=a_indices.dtype)
    data = np.empty(indptr[n])
    for r in nb.prange(n):
        _merged_row(a_indptr, a_indices, a_data, wa, b_indptr, b_indices, b_data, wb, r,
                    indices, data, indptr[r])
    return indptr, indices, data


def weighted_sum(a, wa: float, b, wb: float) -> sp.csr_matrix:
    """wa A + wb B for CSR matrices of one shape (sorted indices made if missing)."""
    if a.shape != b.shape:
        raise ValueError(f"shapes differ: {a.shape} and {b.shape}")
    for matrix in (a, b):
        if not matrix.has_sorted_indices:
            matrix.sort_indices()
    indices_type = np.promote_types(a.indices.dtype, b.indices.dtype)
    indptr, indices, data = _weighted_sum_loop(
        a.indptr.astype(np.int64, copy=False), a.indices.astype(indices_type, copy=False),
        a.data.astype(np.float64, copy=False), float(wa), b.indptr.astype(np.int64, copy=False),
        b.indices.astype(indices_type, copy=False), b.data.astype(np.float64, copy=False),
        float(wb))
    out = sp.csr_matrix((data, indices, indptr), shape=a.shape)
    out.has_sorted_indices = True
    return out
