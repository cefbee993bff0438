"""Momentum-conserving pressure gradient (Tanaka & Masunaga 2010; paper eq. 4)."""

import numba as nb
import numpy as np

from ...core.interfaces import Gradient
from ...core.loops import squared_distance
from ...core.specialise import specialise


@nb.njit(parallel=True)  # cached through core.specialise
def momentum_conserving_loop(position, pressure, indptr, indices, target, carries, re, scale, w,
                             out):
    """<grad P>_i = D/n0 sum_j (P_j + P_i) r_ij / |r_ij|^2 w(|r_ij|)  (eq. 4)."""
    n, dim = position.shape
    re2 = re * re
    for i in nb.prange(n):
        for d in range(dim):
            out[i, d] = 0.0
        if not target[i]:
            continue
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not carries[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            c = (pressure[j] + pressure[i]) / r2 * w(np.sqrt(r2), re)
            for d in range(dim):
                out[i, d] += c * (position[j, d] - position[i, d])
        for d in range(dim):
            out[i, d] *= scale
    return out


class MomentumConservingGradient(Gradient):
    """Pairwise antisymmetric, so sum_i <grad P>_i = 0 and pair forces are repulsive."""

    name = "momentum-conserving"
    reference = "Tanaka & Masunaga, J. Comput. Phys. 229 (2010) 4279-4290; paper eq. 4"

    def pair_weight(self, kernel):
        """The compiled w(r, re) of eq. 4: the simulation's kernel, as the paper writes it."""
        return kernel.weight

    def apply(self, position, field, neighbors, target, carries, re, n0, kernel):
        out = np.empty_like(position)
        dim = position.shape[1]
        return specialise(momentum_conserving_loop, self.pair_weight(kernel))(
            position, field, neighbors.indptr, neighbors.indices, target, carries, re, dim / n0,
            out)
