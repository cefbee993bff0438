"""CG preconditioned by the V-cycle of vcycle.py, its finest level smoothed in parallel.

The finest level holds nearly all of a V-cycle's work (at 4 mm, 12,400 rows against 417 and
23 below it), and Gauss-Seidel is sequential: the serial cycle leaves the second core idle
through the solve, which is a third of the violent step at two threads. Here the finest
level's rows are split into ``blocks`` contiguous ranges; each range is swept by Gauss-Seidel
on its own rows, reading the other ranges' values as they were when the sweep began (hybrid
Gauss-Seidel: block Jacobi between the ranges, Gauss-Seidel within). The pre-smoother's
forward sweep and the post-smoother's backward sweep are then adjoint to each other, so the
cycle stays a symmetric preconditioner, and where the ranges' couplings to each other are
weak against the diagonal it stays positive definite (CG's requirement). Rows are particles
in their order, whose ranges are strips of the water's first lattice, so most couplings stay
within a range: measured on the 4 mm case's violent stage, CG took the serial cycle's
iteration count at 2, 4 and 8 blocks (docs/performance.md).

The residual, the prolongation, CG's vector updates and its dot products are parallel too;
each dot product is summed per block, then over the blocks, so a result depends on
``blocks`` and never on the number of threads. The coarser levels and the product by the
factored matrix are the serial loops of vcycle.py and core/sparse.py.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp

from ...core.sparse import FactoredMatrix, factored_product
from .vcycle import FlatLevels, _apply, _forward_from_zero, _gauss_seidel


@nb.njit(cache=True)
def _hybrid_rows(indptr, indices, data, x, old, b, lo, hi, forward, from_zero):
    """Gauss-Seidel over rows lo..hi-1 of the finest level, columns outside the range read
    from ``old`` (unused from zero: they hold zeros)."""
    lo, hi = np.uint64(lo), np.uint64(hi)  # compared with unsigned columns
    one = np.uint64(1)
    for step in range(hi - lo):
        row = lo + step if forward else hi - one - step
        total = b[row]
        diagonal = 0.0
        for k in range(indptr[row], indptr[row + 1]):
            col = indices[k]
            if col == row:
                diagonal = data[k]
            elif lo <= col < hi:
                if not from_zero or col < row:
                    total -= data[k] * x[col]
            elif not from_zero:
                total -= data[k] * old[col]
        if diagonal != 0.0:
            x[row] = total / diagonal


@nb.njit(cache=True)
def _range_product(indptr, indices, data, x, y, lo, hi, subtract_from):
    """y[r] = b[r] - (M x)[r] over rows lo..hi-1 (``subtract_from`` b), or (M x)[r] when b
    is empty."""
    for row in range(lo, hi):
        total = 0.0
        for k in range(indptr[row], indptr[row + 1]):
            total += data[k] * x[indices[k]]
        y[row] = subtract_from[row] - total if subtract_from.size else total


@nb.njit(cache=True)
def transposed(indptr, indices, data, columns):
    """U^T as CSR arrays (source rows and values), each row in U's row order: the order in
    which the product's scatter adds a column's terms, so a gather over it sums them in the
    same order."""
    count = np.zeros(columns + 1, dtype=np.int64)
    for k in range(indices.size):
        count[indices[k] + 1] += 1
    for c in range(columns):
        count[c + 1] += count[c]
    rows = np.empty(indices.size, dtype=np.uint32)
    values = np.empty(indices.size)
    fill = count[:-1].copy()
    for row in range(indptr.size - 1):
        for k in range(indptr[row], indptr[row + 1]):
            c = indices[k]
            rows[fill[c]] = row
            values[fill[c]] = data[k]
            fill[c] += 1
    return count.astype(np.uint32), rows, values


@nb.njit(cache=True)
def _bounds(n, blocks, b):
    size = (n + blocks - 1) // blocks
    lo = min(n, b * size)
    return lo, min(n, lo + size)


@nb.njit(cache=True, parallel=True)
def _parallel_vcycle_cg(composed, block, t_indptr, t_indices, t_data, g_indptr, g_indices,
                        g_data, indptr, indices, data, diagonal, outer_diagonal, u_t_indptr,
                        u_t_rows, u_t_data, rhs, x, levels, tolerance, max_iterations, blocks,
                        mode):
    """mode 0: CG; 1: x = B rhs, the cycle alone; 2: x = M rhs, the product alone (their
    tests)."""
    n = rhs.size
    one = np.uint64(1)
    count = levels.sizes.size
    total = levels.vector_offset[-1]
    cx, cb, cw = np.zeros(total), np.zeros(total), np.zeros(total)
    n0 = np.int64(levels.sizes[0])
    # the finest level's matrix as plain arrays (its offsets are zero)
    a_indptr = levels.a_indptr[:n0 + 1]
    a_indices = levels.a_indices[:levels.a_offset[1]] if count > 1 else levels.a_indices
    a_data = levels.a_data[:a_indices.size]
    none = np.empty(0)
    old = np.empty(n0)
    partial = np.empty(blocks)
    residual, q, z, p = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    inner = t_indptr.size - 1 if composed else n
    u_rows = g_indptr.size - 1
    groups = u_rows // block
    moved, inner_out, gram_x = np.empty(inner), np.empty(inner), np.empty(u_rows)

    def product(vector, out):  # factored_product's sums to the bit, the rows in parallel
        source = vector
        if composed:
            for b in nb.prange(blocks):
                lo, hi = _bounds(inner, blocks, b)
                for row in range(lo, hi):
                    s = 0.0
                    for k in range(t_indptr[row], t_indptr[row + 1]):
                        s += t_data[k] * vector[t_indices[k]]
                    moved[row] = s
            source = moved
        for g in nb.prange(groups):  # U x, a group of rows per pass over its columns
            first = g * block
            begin, end = g_indptr[first], g_indptr[first + 1]
            width = end - begin
            for r in range(block):
                s = 0.0
                for k in range(begin, end):
                    s += g_data[k + r * width] * source[g_indices[k]]
                gram_x[first + r] = s
        target = inner_out if composed else out
        for b in nb.prange(blocks):  # V x + d x, then U^T (U x) gathered in U's row order
            lo, hi = _bounds(inner, blocks, b)
            for row in range(lo, hi):
                s = diagonal[row] * source[row]
                for k in range(indptr[row], indptr[row + 1]):
                    s += data[k] * source[indices[k]]
                for k in range(u_t_indptr[row], u_t_indptr[row + 1]):
                    w = gram_x[u_t_rows[k]]
                    if w != 0.0:
                        s += u_t_data[k] * w
                target[row] = s
        if composed:
            for c in range(n):
                out[c] = outer_diagonal[c] * vector[c]
            for row in range(inner):
                if inner_out[row] != 0.0:
                    for k in range(t_indptr[row], t_indptr[row + 1]):
                        out[t_indices[k]] += t_data[k] * inner_out[row]

    def cycle(r_in, out):  # out = B r_in, B one V-cycle (the serial cycle's, hybrid at level 0)
        if count == 1:
            for i in range(n0):
                s = 0.0
                for j in range(n0):
                    s += levels.coarse_inverse[i, j] * r_in[j]
                out[i] = s
            return
        for b in nb.prange(blocks):
            lo, hi = _bounds(n0, blocks, b)
            for i in range(lo, hi):
                cx[i] = 0.0
            _hybrid_rows(a_indptr, a_indices, a_data, cx, old, r_in, lo, hi, True, True)
        if levels.symmetric_sweeps:
            old[:] = cx[:n0]
            for b in nb.prange(blocks):
                lo, hi = _bounds(n0, blocks, b)
                _hybrid_rows(a_indptr, a_indices, a_data, cx, old, r_in, lo, hi, False, False)
        for b in nb.prange(blocks):
            lo, hi = _bounds(n0, blocks, b)
            _range_product(a_indptr, a_indices, a_data, cx, cw, lo, hi, r_in)
        _apply(levels.r_indptr, levels.r_indices, levels.r_data, levels.r_pointer_offset[0],
               levels.r_offset[0], cw, np.uint64(0), cb, levels.vector_offset[1],
               levels.sizes[1], False)
        # the coarser levels: the serial cycle's
        for lvl in range(np.uint64(1), np.uint64(count - 1)):
            m = levels.sizes[lvl]
            v = levels.vector_offset[lvl]
            pa, ea = levels.a_pointer_offset[lvl], levels.a_offset[lvl]
            for i in range(m):
                cx[v + i] = 0.0
            _forward_from_zero(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, cx,
                               cb, v, v, m)
            if levels.symmetric_sweeps:
                _gauss_seidel(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, cx,
                              cb, v, v, m, False)
            _apply(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, cx, v, cw, v, m,
                   False)
            for i in range(m):
                cw[v + i] = cb[v + i] - cw[v + i]
            _apply(levels.r_indptr, levels.r_indices, levels.r_data,
                   levels.r_pointer_offset[lvl], levels.r_offset[lvl], cw, v, cb,
                   levels.vector_offset[lvl + one], levels.sizes[lvl + one], False)
        last = np.uint64(count - 1)
        v, m = levels.vector_offset[last], levels.sizes[last]
        for i in range(m):
            s = 0.0
            for j in range(m):
                s += levels.coarse_inverse[i, j] * cb[v + j]
            cx[v + i] = s
        for down in range(count - 2):
            lvl = np.uint64(count - 2 - down)
            m = levels.sizes[lvl]
            v = levels.vector_offset[lvl]
            pa, ea = levels.a_pointer_offset[lvl], levels.a_offset[lvl]
            _apply(levels.p_indptr, levels.p_indices, levels.p_data,
                   levels.p_pointer_offset[lvl], levels.p_offset[lvl], cx,
                   levels.vector_offset[lvl + one], cx, v, m, True)
            if levels.symmetric_sweeps:
                _gauss_seidel(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, cx,
                              cb, v, v, m, True)
            _gauss_seidel(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, cx, cb,
                          v, v, m, False)
        coarse = levels.vector_offset[1]
        for b in nb.prange(blocks):
            lo, hi = _bounds(n0, blocks, b)
            for row in range(lo, hi):
                s = 0.0
                for k in range(levels.p_indptr[row], levels.p_indptr[row + 1]):
                    s += levels.p_data[k] * cx[coarse + levels.p_indices[k]]
                cx[row] += s
        if levels.symmetric_sweeps:
            old[:] = cx[:n0]
            for b in nb.prange(blocks):
                lo, hi = _bounds(n0, blocks, b)
                _hybrid_rows(a_indptr, a_indices, a_data, cx, old, r_in, lo, hi, True, False)
        old[:] = cx[:n0]
        for b in nb.prange(blocks):
            lo, hi = _bounds(n0, blocks, b)
            _hybrid_rows(a_indptr, a_indices, a_data, cx, old, r_in, lo, hi, False, False)
        for b in nb.prange(blocks):
            lo, hi = _bounds(n0, blocks, b)
            for i in range(lo, hi):
                out[i] = cx[i]

    def dot(a, c):  # per block, then over the blocks: the same sum at any thread count
        for b in nb.prange(blocks):
            lo, hi = _bounds(n, blocks, b)
            s = 0.0
            for i in range(lo, hi):
                s += a[i] * c[i]
            partial[b] = s
        s = 0.0
        for b in range(blocks):
            s += partial[b]
        return s

    if mode == 1:
        cycle(rhs, x)
        return 0
    if mode == 2:
        product(rhs, x)
        return 0
    product(x, q)
    for b in nb.prange(blocks):
        lo, hi = _bounds(n, blocks, b)
        for r in range(lo, hi):
            residual[r] = rhs[r] - q[r]
    target = tolerance * np.sqrt(dot(rhs, rhs))
    if np.sqrt(dot(residual, residual)) <= target:
        return 0
    cycle(residual, z)
    p[:] = z
    rz = dot(residual, z)
    for iteration in range(1, max_iterations + 1):
        product(p, q)
        pq = dot(p, q)
        if pq <= 0.0:
            return iteration
        step = rz / pq
        for b in nb.prange(blocks):
            lo, hi = _bounds(n, blocks, b)
            for r in range(lo, hi):
                x[r] += step * p[r]
                residual[r] -= step * q[r]
        if np.sqrt(dot(residual, residual)) <= target:
            return iteration
        cycle(residual, z)
        rz_next = dot(residual, z)
        beta = rz_next / rz
        for b in nb.prange(blocks):
            lo, hi = _bounds(n, blocks, b)
            for r in range(lo, hi):
                p[r] = z[r] + beta * p[r]
        rz = rz_next
    return max_iterations


def parallel_vcycle_cg(matrix, rhs, x, levels: FlatLevels, tolerance: float,
                       max_iterations: int, blocks: int) -> int:
    """:func:`~particleflow.models.linear_solver.vcycle.vcycle_cg` with the finest level
    smoothed by hybrid Gauss-Seidel over ``blocks`` row ranges, in parallel."""
    matrix = FactoredMatrix.of(matrix)
    return int(_parallel_vcycle_cg(*matrix.arrays(), *_gram_transpose(matrix),
                                   np.ascontiguousarray(rhs, dtype=np.float64), x, levels,
                                   float(tolerance), int(max_iterations), int(blocks), 0))


def _gram_transpose(matrix: FactoredMatrix):
    """U^T's arrays for the gathered product, kept on the matrix (U is fixed once made)."""
    kept = getattr(matrix, "_gram_transpose", None)
    if kept is None:
        arrays = matrix.arrays()
        g_indptr, g_indices, g_data = arrays[5], arrays[6], arrays[7]
        columns = arrays[8].size - 1  # V's rows: U's columns
        kept = transposed(g_indptr, g_indices, g_data, columns)
        matrix._gram_transpose = kept
    return kept


def parallel_cycle(levels: FlatLevels, rhs, blocks: int) -> np.ndarray:
    """B rhs for the V-cycle B of :func:`parallel_vcycle_cg` (no CG)."""
    rhs = np.ascontiguousarray(rhs, dtype=np.float64)
    out = np.zeros_like(rhs)
    empty = FactoredMatrix.of(sp.csr_matrix((rhs.size, rhs.size)))
    _parallel_vcycle_cg(*empty.arrays(), *_gram_transpose(empty), rhs, out, levels, 0.0, 0,
                        int(blocks), 1)
    return out


def parallel_product(matrix, x, levels: FlatLevels, blocks: int) -> np.ndarray:
    """M x by the solver's parallel product (``levels``: any hierarchy; unused)."""
    matrix = FactoredMatrix.of(matrix)
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.zeros(matrix.shape[0])
    _parallel_vcycle_cg(*matrix.arrays(), *_gram_transpose(matrix), x, out, levels, 0.0, 0,
                        int(blocks), 2)
    return out
