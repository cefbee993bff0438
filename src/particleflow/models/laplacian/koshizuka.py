"""The MPS Laplacian of Koshizuka et al. 1998 (paper eq. 5-6)."""

import numba as nb
import numpy as np

from ...core.interfaces import Laplacian
from ...core.loops import squared_distance
from ...core.specialise import specialise


@nb.njit(parallel=True)  # cached through core.specialise
def laplacian_loop(position, field, indptr, indices, target, include, re, coef, w, out):
    """<lap phi>_i = 2D/(n0 lambda) sum_j (phi_j - phi_i) w(|r_ij|)  (eq. 5); coef = 2D/(n0 lambda)."""
    n, dim = position.shape
    channels = field.shape[1]
    re2 = re * re
    for i in nb.prange(n):
        for c in range(channels):
            out[i, c] = 0.0
        if not target[i]:
            continue
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not include[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            weight = w(np.sqrt(r2), re)
            for c in range(channels):
                out[i, c] += (field[j, c] - field[i, c]) * weight
        for c in range(channels):
            out[i, c] *= coef
    return out


@nb.njit(parallel=True)  # cached through core.specialise
def laplacian_matrix_loop(position, indptr, indices, rows, unknown, dirichlet, re, coef, identity,
                          w):
    """CSR of A = -lap over the pressure-carrying particles, in particle order.

    ``rows[r]`` is the particle of row r (ascending), ``unknown[i]`` its row or -1 for particles
    that carry no pressure. A free row gets A_ii = coef sum_j w_ij over every pressure-carrying
    neighbour and A_ij = -coef w_ij for the free ones; a Dirichlet neighbour (P_j = 0) adds to the
    diagonal only. A Dirichlet row is ``identity`` on the diagonal (2D/lambda: the size of a full
    row's diagonal), so the system keeps its size and order from step to step and stays symmetric.
    """
    re2 = re * re
    nrows = rows.size
    size = np.zeros(nrows + 1, dtype=np.int64)
    for r in nb.prange(nrows):
        i = rows[r]
        count = 1
        if not dirichlet[i]:
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                if unknown[j] < 0 or dirichlet[j]:
                    continue
                r2 = squared_distance(position, i, j)
                if r2 < re2:
                    count += 1
        size[r + 1] = count
    for r in range(nrows):
        size[r + 1] += size[r]
    cols = np.empty(size[nrows], dtype=np.int64)
    data = np.empty(size[nrows])
    anchored = np.zeros(nrows, dtype=np.bool_)
    for r in nb.prange(nrows):
        i = rows[r]
        slot = size[r]
        if dirichlet[i]:
            cols[slot] = r
            data[slot] = identity
            anchored[r] = True
            continue
        diagonal_slot = -1
        diagonal = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if unknown[j] < 0:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            a = coef * w(np.sqrt(r2), re)
            diagonal += a
            if dirichlet[j]:
                if a > 0.0:
                    anchored[r] = True
                continue
            if diagonal_slot < 0 and j > i:
                diagonal_slot = slot
                slot += 1
            cols[slot] = unknown[j]
            data[slot] = -a
            slot += 1
        if diagonal_slot < 0:
            diagonal_slot = slot
        cols[diagonal_slot] = r
        data[diagonal_slot] = diagonal
    return size, cols, data, anchored


class KoshizukaLaplacian(Laplacian):
    name = "koshizuka"
    reference = "Koshizuka, Nobe & Oka, Int. J. Numer. Meth. Fluids 26 (1998) 751-769; eq. 5-6"

    def apply(self, position, field, neighbors, target, include, re, n0, lam, kernel):
        dim = position.shape[1]
        field2d = field.reshape(field.shape[0], -1)
        out = np.empty_like(field2d, dtype=np.float64)
        specialise(laplacian_loop, kernel.weight)(
            position, field2d, neighbors.indptr, neighbors.indices, target, include, re,
            2.0 * dim / (n0 * lam), out)
        return out.reshape(field.shape)

    def matrix(self, position, neighbors, unknown, dirichlet, re, n0, lam, kernel):
        dim = position.shape[1]
        rows = np.flatnonzero(unknown >= 0)
        return specialise(laplacian_matrix_loop, kernel.weight)(
            position, neighbors.indptr, neighbors.indices, rows, unknown, dirichlet, re,
            2.0 * dim / (n0 * lam), 2.0 * dim / lam)
