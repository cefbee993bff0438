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
def momentum_conserving_pairs_loop(position, indptr, indices, target, carries, re, scale, w,
                                   row_start):
    """Eq. 4 as a matrix: COO triplets of <grad P>_(i, d) = sum_j G_(i d, j) P_j.

    Off the diagonal G_(i d, j) = scale w r_ij,d / r^2; the diagonal G_(i d, i) is the sum of
    those (the P_i of the pair sum (P_j + P_i)). ``row_start[i]`` is where target i's entries
    begin (dim x (its carrying neighbours + 1) of them)."""
    n, dim = position.shape
    re2 = re * re
    total = row_start[n]
    rows = np.empty(total, dtype=np.int64)
    cols = np.empty(total, dtype=np.int64)
    data = np.zeros(total)
    for i in nb.prange(n):
        slot = row_start[i]
        end = row_start[i + 1]
        if slot == end:
            continue
        diagonal = slot
        for d in range(dim):
            rows[diagonal + d] = i * dim + d
            cols[diagonal + d] = i
        slot += dim
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not carries[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            c = scale / r2 * w(np.sqrt(r2), re)
            for d in range(dim):
                value = c * (position[j, d] - position[i, d])
                rows[slot] = i * dim + d
                cols[slot] = j
                data[slot] = value
                data[diagonal + d] += value
                slot += 1
        for filler in range(slot, end):  # neighbours beyond re: empty entries
            rows[filler] = i * dim
            cols[filler] = i
    return rows, cols, data


class MomentumConservingGradient(Gradient):
    """Pairwise antisymmetric, so sum_i <grad P>_i = 0 and pair forces are repulsive."""

    name = "momentum-conserving"
    reference = "Tanaka & Masunaga, J. Comput. Phys. 229 (2010) 4279-4290; paper eq. 4"

    def pair_weight(self, kernel):
        """The compiled w(r, re) of eq. 4: the simulation's kernel, as the paper writes it."""
        return kernel.weight

    def matrix(self, position, neighbors, target, carries, re, n0, kernel):
        """Eq. 4 as a sparse (N D, N) matrix: row i D + d is <d P/d x_d> at particle i."""
        import scipy.sparse as sp

        n, dim = position.shape
        counts = np.zeros(n + 1, dtype=np.int64)
        counts[1:] = np.where(target, dim * (np.diff(neighbors.indptr).astype(np.int64) + 1), 0)
        row_start = np.cumsum(counts)
        rows, cols, data = specialise(momentum_conserving_pairs_loop, self.pair_weight(kernel))(
            position, neighbors.indptr, neighbors.indices, target, carries, re, dim / n0,
            row_start)
        return sp.csr_matrix((data, (rows, cols)), shape=(n * dim, n))

    def apply(self, position, field, neighbors, target, carries, re, n0, kernel):
        """<grad P>_i = D/n0 sum_j (P_j + P_i) r_ij / |r_ij|^2 w(|r_ij|)  (eq. 4)."""
        out = np.empty_like(position)
        return specialise(vector_pair_sum, self.pair_weight(kernel),
                          coefficient=pair_sum_coefficient, component=along_pair)(
            position, field, neighbors.indptr, neighbors.indices, target, carries, re,
            position.shape[1] / n0, out)
