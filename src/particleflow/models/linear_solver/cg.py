"""Conjugate gradients with a Jacobi (diagonal) preconditioner, compiled.

The whole iteration runs in one numba function over the CSR arrays: scipy's loop adds a Python
cost per iteration comparable to the sparse products themselves, which matters once the
quasi-compressibility term brings the count down to a few tens of iterations
(docs/performance.md).
"""

import time

import numba as nb
import numpy as np

from ...core.interfaces import LinearSolver, SolveInfo
from ...core.params import Param
from ...core.reductions import ordered_dot, relative_residual_norm
from ...core.sparse import assembled


#: the dot products are summed in this many fixed blocks, then the blocks in order: a sum
#: split by thread would round differently with one thread than with two, and the thread
#: count may change during a run (scheme/threads.py); this way a run is the same at any count
BLOCKS = 64


@nb.njit(cache=True, parallel=True)
def _product_and_dot(indptr, indices, data, p, q):
    """q = A p, and returns p . q (one pass over the matrix)."""
    n = p.size
    partial = np.zeros(BLOCKS)
    for block in nb.prange(BLOCKS):
        part = 0.0
        for r in range(block * n // BLOCKS, (block + 1) * n // BLOCKS):
            s = 0.0
            for k in range(indptr[r], indptr[r + 1]):
                s += data[k] * p[indices[k]]
            q[r] = s
            part += p[r] * s
        partial[block] = part
    total = 0.0
    for block in range(BLOCKS):
        total += partial[block]
    return total


@nb.njit(cache=True, parallel=True)
def _update(x, residual, z, p, q, inverse_diagonal, step):
    """x += step p, r -= step q, z = M^-1 r; returns (r . z, r . r)."""
    n = x.size
    partial = np.zeros((BLOCKS, 2))
    for block in nb.prange(BLOCKS):
        rz = 0.0
        rr = 0.0
        for r in range(block * n // BLOCKS, (block + 1) * n // BLOCKS):
            x[r] += step * p[r]
            residual[r] -= step * q[r]
            z[r] = inverse_diagonal[r] * residual[r]
            rz += residual[r] * z[r]
            rr += residual[r] * residual[r]
        partial[block, 0] = rz
        partial[block, 1] = rr
    rz = 0.0
    rr = 0.0
    for block in range(BLOCKS):
        rz += partial[block, 0]
        rr += partial[block, 1]
    return rz, rr


@nb.njit(cache=True, parallel=True)
def _direction(p, z, beta):
    for r in nb.prange(p.size):
        p[r] = z[r] + beta * p[r]


@nb.njit(cache=True)
def preconditioned_cg(indptr, indices, data, rhs, x, inverse_diagonal, tolerance, max_iterations):
    """Solve A x = rhs in place from the start x; returns the iteration count.

    Stops when ||r|| <= tolerance ||rhs|| on the recursively updated residual.
    """
    n = rhs.size
    residual = np.empty(n)
    q = np.empty(n)
    _product_and_dot(indptr, indices, data, x, q)
    for r in range(n):
        residual[r] = rhs[r] - q[r]
    z = inverse_diagonal * residual
    p = z.copy()
    rz = ordered_dot(residual, z)
    target = tolerance * np.sqrt(ordered_dot(rhs, rhs))
    if np.sqrt(ordered_dot(residual, residual)) <= target:
        return 0
    for iteration in range(1, max_iterations + 1):
        pq = _product_and_dot(indptr, indices, data, p, q)
        if pq <= 0.0:
            return iteration  # A is not positive definite along p: nothing more CG can do
        rz_next, rr = _update(x, residual, z, p, q, inverse_diagonal, rz / pq)
        if np.sqrt(rr) <= target:
            return iteration
        _direction(p, z, rz_next / rz)
        rz = rz_next
    return max_iterations


class CG(LinearSolver):
    name = "cg"
    reference = "Hestenes & Stiefel 1952 (conjugate gradients); Jacobi preconditioning"
    params = {
        "tolerance": Param(1e-8, "relative residual ||b - Ax|| / ||b||", low=0.0, low_open=True),
        "max_iterations": Param(5000, "CG iteration limit", kind=int, low=1),
        "jacobi": Param(True, "scale by the inverse diagonal", kind=bool),
    }

    def solve(self, matrix, rhs, x0):
        start = time.perf_counter()
        matrix = assembled(matrix)
        rhs = np.ascontiguousarray(rhs, dtype=np.float64)
        x = np.array(x0, dtype=np.float64)
        inverse_diagonal = (1.0 / matrix.diagonal() if self.jacobi else np.ones(rhs.size))
        # scipy's own index arrays (int32 below 2^31 entries): a copy costs as much as 3 iterations
        indptr, indices = matrix.indptr, matrix.indices
        data = matrix.data.astype(np.float64, copy=False)
        iterations = preconditioned_cg(indptr, indices, data, rhs, x, inverse_diagonal,
                                       self.tolerance, self.max_iterations)
        product = np.empty_like(x)
        _product_and_dot(indptr, indices, data, x, product)
        elapsed = time.perf_counter() - start
        residual = float(relative_residual_norm(rhs, product))
        return x, SolveInfo(int(iterations), residual, 0.0, elapsed)
