"""Momentum-conserving pressure gradient (Tanaka & Masunaga 2010; paper eq. 4)."""

import numba as nb
import numpy as np

from ...core.interfaces import Gradient
from ...core.loops import squared_distance
from ...core.specialise import specialise
from ...core.templates import along_pair, vector_pair_sum


@nb.njit(cache=True, inline="always")
def pair_sum_coefficient(pressure, i, j, r2, weight):
    """(P_j + P_i) w / |r_ij|^2: eq. 4's coefficient of r_ij."""
    return (pressure[j] + pressure[i]) / r2 * weight


@nb.njit(parallel=True)  # cached through core.specialise
def gradient_rows_loop(position, indptr, indices, target, carries, re, scale, w):
    """Eq. 4's matrix G by rows: for target particle i, entries (column, vector) start at
    ``start[i]``: first (i, sum_j g_ij), then (j, g_ij) for every carrying neighbour within re,
    g_ij = scale w(r_ij) r_ij / r_ij^2 (the coefficient of P_j in <grad P>_i)."""
    n, dim = position.shape
    re2 = re * re
    count = np.zeros(n + 1, dtype=np.int64)
    for i in nb.prange(n):
        if not target[i]:
            continue
        c = 1
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if carries[j] and squared_distance(position, i, j) < re2:
                c += 1
        count[i + 1] = c
    start = np.cumsum(count)
    column = np.empty(start[n], dtype=np.int64)
    vector = np.zeros((start[n], dim))
    for i in nb.prange(n):
        slot = start[i]
        if slot == start[i + 1]:
            continue
        column[slot] = i
        diagonal = slot
        slot += 1
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not carries[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            c = scale / r2 * w(np.sqrt(r2), re)
            column[slot] = j
            for d in range(dim):
                value = c * (position[j, d] - position[i, d])
                vector[slot, d] = value
                vector[diagonal, d] += value
            slot += 1
    return start, column, vector



class MomentumConservingGradient(Gradient):
    """Pairwise antisymmetric, so sum_i <grad P>_i = 0 and pair forces are repulsive."""

    name = "momentum-conserving"
    reference = "Tanaka & Masunaga, J. Comput. Phys. 229 (2010) 4279-4290; paper eq. 4"

    def pair_weight(self, kernel):
        """The compiled w(r, re) of eq. 4: the simulation's kernel, as the paper writes it."""
        return kernel.weight

    def matrix_rows(self, hood, target, carries):
        """Eq. 4 as a matrix, by rows: ``(start, column, vector)``, the entries of target i
        from ``start[i]``, first its own (the P_i of the pair sum), then one per carrying
        neighbour within re (see :func:`gradient_rows_loop`)."""
        return specialise(gradient_rows_loop, self.pair_weight(hood.kernel))(
            hood.position, hood.neighbors.indptr, hood.neighbors.indices, target, carries,
            hood.re, hood.dimensions / hood.n0)

    def matrix(self, hood, target, carries):
        """Eq. 4 as a sparse (N D, N) matrix: row i D + d is <d P/d x_d> at particle i."""
        import scipy.sparse as sp

        start, column, vector = self.matrix_rows(hood, target, carries)
        n, dim = hood.position.shape
        owner = np.repeat(np.arange(n), np.diff(start))
        rows = (owner[:, None] * dim + np.arange(dim)).ravel()
        return sp.csr_matrix((vector.ravel(), (rows, np.repeat(column, dim))),
                             shape=(n * dim, n))

    def apply(self, hood, field, target, carries):
        """<grad P>_i = D/n0 sum_j (P_j + P_i) r_ij / |r_ij|^2 w(|r_ij|)  (eq. 4)."""
        out = np.empty_like(hood.position)
        return specialise(vector_pair_sum, self.pair_weight(hood.kernel),
                          coefficient=pair_sum_coefficient, component=along_pair)(
            hood.position, field, hood.neighbors.indptr, hood.neighbors.indices, target,
            carries, hood.re, hood.dimensions / hood.n0, out)
