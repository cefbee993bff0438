"""A smoothed-aggregation V-cycle compiled over a pyamg hierarchy, and CG preconditioned by it.

pyamg builds the hierarchy (aggregation, prolongation smoothing, Galerkin products); this module
only applies it. pyamg's own cycle spends most of its time outside its arithmetic (about six
sparse products' worth): in Python per level and in the residual norms that
``aspreconditioner`` computes on every call. Here one numba function runs the whole
preconditioned CG, cycles included (the timings: docs/performance.md, "A compiled V-cycle").

The cycle is pyamg's for smoothed aggregation: Gauss-Seidel before and after the coarse-grid
correction, and a dense pseudo-inverse on the coarsest level. With ``symmetric_sweeps`` (pyamg's
default) each smoothing is a symmetric sweep, forward then backward; without, one forward
sweep before and one backward sweep after (pyamg's ``{'sweep': 'forward'}`` pre- and
``{'sweep': 'backward'}`` post-smoother): half the passes over each level's matrix. Either way
the post-smoother is the adjoint of the pre-smoother, so the cycle is a symmetric positive
definite operator and CG converges to the same solution.

The levels are flattened into a few arrays so that one compiled signature serves any depth:
level ``l``'s matrix rows are ``a_indptr[row_offset[l] + l : ...]`` (each level's indptr keeps
its own ``n_l + 1`` entries, values local to the level), its non-zeros start at
``a_offset[l]``, its vectors at ``vector_offset[l]``; prolongation ``P_l`` (n_l x n_{l+1}) and
restriction ``R_l`` (n_{l+1} x n_l) are stored the same way.

All index arrays are unsigned: numba then knows an index is never negative and drops the
wrap-around handling it adds to every signed array access (the gain: docs/performance.md,
"Unsigned indices").

Everything here is serial: Gauss-Seidel is sequential, the sparse products are memory-bound
(two threads were measured no faster, docs/performance.md), and a cached serial function that
calls a cached ``parallel=True`` one crashed when loaded from the cache (numba issue 8578).
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from ...core.reductions import ordered_dot
from ...core.sparse import FactoredMatrix, factored_product


class FlatLevels(NamedTuple):
    """A hierarchy as flat arrays (see the module docstring)."""

    sizes: np.ndarray          # n_l, uint64 (as every index array here)
    vector_offset: np.ndarray  # start of level l in a vector buffer
    a_indptr: np.ndarray
    a_indices: np.ndarray
    a_data: np.ndarray
    a_pointer_offset: np.ndarray
    a_offset: np.ndarray
    p_indptr: np.ndarray
    p_indices: np.ndarray
    p_data: np.ndarray
    p_pointer_offset: np.ndarray
    p_offset: np.ndarray
    r_indptr: np.ndarray
    r_indices: np.ndarray
    r_data: np.ndarray
    r_pointer_offset: np.ndarray
    r_offset: np.ndarray
    coarse_inverse: np.ndarray  # dense pseudo-inverse of the coarsest matrix
    symmetric_sweeps: bool      # a symmetric Gauss-Seidel sweep each side, or one sweep


def _concatenate(matrices):
    indptr, indices, data, pointer_offset, offset = [], [], [], [0], [0]
    for m in matrices:
        m = m.tocsr()
        indptr.append(m.indptr.astype(np.uint64))
        indices.append(m.indices.astype(np.uint64))
        data.append(m.data.astype(np.float64))
        pointer_offset.append(pointer_offset[-1] + m.shape[0] + 1)
        offset.append(offset[-1] + m.nnz)
    if not matrices:
        empty_i, empty_f = np.zeros(1, np.uint64), np.zeros(1, np.float64)
        return empty_i, empty_i, empty_f, np.zeros(1, np.uint64), np.zeros(1, np.uint64)
    return (np.concatenate(indptr), np.concatenate(indices), np.concatenate(data),
            np.asarray(pointer_offset, np.uint64), np.asarray(offset, np.uint64))


def flatten(hierarchy, symmetric_sweeps: bool = True) -> FlatLevels:
    """The arrays of a pyamg ``MultilevelSolver`` that the compiled cycle reads, and the
    smoothing it applies (see the module docstring)."""
    levels = hierarchy.levels
    sizes = np.asarray([lvl.A.shape[0] for lvl in levels], np.uint64)
    vector_offset = np.concatenate([[0], np.cumsum(sizes)]).astype(np.uint64)
    a = _concatenate([lvl.A for lvl in levels])
    p = _concatenate([lvl.P for lvl in levels[:-1]])
    r = _concatenate([lvl.R for lvl in levels[:-1]])
    coarse = levels[-1].A.toarray()
    return FlatLevels(sizes, vector_offset, *a, *p, *r, np.linalg.pinv(coarse),
                      bool(symmetric_sweeps))


@nb.njit(cache=True)
def _gauss_seidel(indptr, indices, data, pointer_start, entry_start, x, b, x_start, b_start, n,
                  forward, from_zero=False):
    """One Gauss-Seidel sweep on level rows 0..n-1, in place (all indices unsigned).

    ``from_zero`` (a forward sweep from x = 0, the pre-smoother's): the columns above each
    row still hold zeros, so only those below it are read (their products would subtract
    zeros; the rows need not be sorted): half the loads and products, the same sums."""
    one = np.uint64(1)
    for step in range(n):
        row = step if forward else n - one - step
        begin = entry_start + indptr[pointer_start + row]
        end = entry_start + indptr[pointer_start + row + one]
        total = b[b_start + row]
        diagonal = 0.0
        for k in range(begin, end):
            col = indices[k]
            if col == row:
                diagonal = data[k]
            elif not from_zero or col < row:
                total -= data[k] * x[x_start + col]
        if diagonal != 0.0:
            x[x_start + row] = total / diagonal


@nb.njit(cache=True)
def _apply(indptr, indices, data, pointer_start, entry_start, x, x_start, y, y_start, rows,
           accumulate):
    """y[rows] (+)= M x for one stored level matrix M (all indices unsigned)."""
    one = np.uint64(1)
    for row in range(rows):
        total = 0.0
        for k in range(entry_start + indptr[pointer_start + row],
                       entry_start + indptr[pointer_start + row + one]):
            total += data[k] * x[x_start + indices[k]]
        if accumulate:
            y[y_start + row] += total
        else:
            y[y_start + row] = total


@nb.njit(cache=True)
def vcycle(levels, rhs, out, x, b, work):
    """out = B rhs, B one V-cycle; x, b, work are buffers of sum(n_l) entries."""
    count = levels.sizes.size
    n0 = levels.sizes[0]
    one = np.uint64(1)
    for i in range(n0):
        b[i] = rhs[i]
    for lvl in range(np.uint64(count - 1)):
        n = levels.sizes[lvl]
        v = levels.vector_offset[lvl]
        pa, ea = levels.a_pointer_offset[lvl], levels.a_offset[lvl]
        for i in range(n):
            x[v + i] = 0.0
        _gauss_seidel(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, x, b, v, v, n,
                      True, True)
        if levels.symmetric_sweeps:
            _gauss_seidel(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, x, b, v, v,
                          n, False)
        _apply(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, x, v, work, v, n, False)
        for i in range(n):
            work[v + i] = b[v + i] - work[v + i]
        _apply(levels.r_indptr, levels.r_indices, levels.r_data, levels.r_pointer_offset[lvl],
               levels.r_offset[lvl], work, v, b, levels.vector_offset[lvl + one],
               levels.sizes[lvl + one], False)
    last = np.uint64(count - 1)
    v, n = levels.vector_offset[last], levels.sizes[last]
    for i in range(n):
        total = 0.0
        for j in range(n):
            total += levels.coarse_inverse[i, j] * b[v + j]
        x[v + i] = total
    for down in range(count - 1):
        lvl = np.uint64(count - 2 - down)
        n = levels.sizes[lvl]
        v = levels.vector_offset[lvl]
        pa, ea = levels.a_pointer_offset[lvl], levels.a_offset[lvl]
        _apply(levels.p_indptr, levels.p_indices, levels.p_data, levels.p_pointer_offset[lvl],
               levels.p_offset[lvl], x, levels.vector_offset[lvl + one], x, v, n, True)
        if levels.symmetric_sweeps:
            _gauss_seidel(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, x, b, v, v,
                          n, True)
        _gauss_seidel(levels.a_indptr, levels.a_indices, levels.a_data, pa, ea, x, b, v, v, n,
                      False)
    for i in range(n0):
        out[i] = x[i]


def vcycle_cg(matrix, rhs, x, levels: FlatLevels, tolerance: float,
              max_iterations: int) -> int:
    """Solve ``matrix @ x = rhs`` in place from the start x by CG preconditioned with one
    V-cycle of ``levels`` per iteration; stops when ||r|| <= tolerance ||rhs||. Returns the
    iteration count. ``matrix``: CSR or a :class:`FactoredMatrix`, applied from its factors."""
    return int(_vcycle_cg(*FactoredMatrix.of(matrix).arrays(),
                          np.ascontiguousarray(rhs, dtype=np.float64), x, levels,
                          float(tolerance), int(max_iterations)))


@nb.njit(cache=True, inline="always")
def _divides(value):
    """A CG denominator that is non-zero and finite (r . B r may go negative with a cycle that
    is not definite and CG still converge: that is left to go on)."""
    return value != 0.0 and abs(value) < np.inf


@nb.njit(cache=True)
def _vcycle_cg(composed, block, t_indptr, t_indices, t_data, g_indptr, g_indices, g_data,
               indptr, indices, data, diagonal, outer_diagonal, rhs, x, levels, tolerance,
               max_iterations):
    n = rhs.size
    total = levels.vector_offset[-1]
    buffer_x, buffer_b, buffer_work = np.empty(total), np.empty(total), np.empty(total)
    residual, q, z = np.empty(n), np.empty(n), np.empty(n)
    factored_product(composed, block, t_indptr, t_indices, t_data, g_indptr, g_indices, g_data,
                     indptr, indices, data, diagonal, outer_diagonal, x, q)
    for r in range(n):
        residual[r] = rhs[r] - q[r]
    target = tolerance * np.sqrt(ordered_dot(rhs, rhs))
    if np.sqrt(ordered_dot(residual, residual)) <= target:
        return 0
    vcycle(levels, residual, z, buffer_x, buffer_b, buffer_work)
    p = z.copy()
    rz = ordered_dot(residual, z)
    if not _divides(rz):
        return 0  # the cycle is no preconditioner here: the caller sees the residual
    for iteration in range(1, max_iterations + 1):
        pq = factored_product(composed, block, t_indptr, t_indices, t_data, g_indptr, g_indices,
                              g_data, indptr, indices, data, diagonal, outer_diagonal, p, q)
        if not (pq > 0.0 and pq < np.inf):
            return iteration  # A is not positive definite along p: nothing more CG can do
        step = rz / pq
        rr = 0.0
        for r in range(n):
            x[r] += step * p[r]
            residual[r] -= step * q[r]
            rr += residual[r] * residual[r]
        if np.sqrt(rr) <= target:
            return iteration
        vcycle(levels, residual, z, buffer_x, buffer_b, buffer_work)
        rz_next = ordered_dot(residual, z)
        if not _divides(rz_next):
            # r . B r = 0 or overflowed for r != 0: the cycle B has broken down (a hierarchy
            # whose smoother or coarse solve lost its definiteness); stop with the iterate so
            # far, and the caller's residual check decides (a rebuilt hierarchy, a fallback)
            return iteration
        beta = rz_next / rz
        for r in range(n):
            p[r] = z[r] + beta * p[r]
        rz = rz_next
    return max_iterations
