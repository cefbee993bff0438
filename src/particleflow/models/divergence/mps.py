"""The MPS divergence operator (Koshizuka et al. 1998)."""

import numba as nb
import numpy as np

from ...core.interfaces import Divergence
from ...core.specialise import specialise


@nb.njit(parallel=True)  # cached through core.specialise
def divergence_loop(position, velocity, indptr, indices, target, re, scale, w, out):
    """<div u>_i = D/n0 sum_j (u_j - u_i) . r_ij / |r_ij|^2 w(|r_ij|)."""
    n, dim = position.shape
    re2 = re * re
    for i in nb.prange(n):
        out[i] = 0.0
        if not target[i]:
            continue
        total = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            r2 = 0.0
            dot = 0.0
            for d in range(dim):
                delta = position[j, d] - position[i, d]
                r2 += delta * delta
                dot += (velocity[j, d] - velocity[i, d]) * delta
            if r2 < re2:
                total += dot / r2 * w(np.sqrt(r2), re)
        out[i] = scale * total
    return out


class MPSDivergence(Divergence):
    name = "mps"
    reference = "Koshizuka, Nobe & Oka, Int. J. Numer. Meth. Fluids 26 (1998) 751-769"

    def apply(self, position, velocity, neighbors, target, re, n0, kernel):
        out = np.empty(position.shape[0])
        dim = position.shape[1]
        return specialise(divergence_loop, kernel.weight)(
            position, velocity, neighbors.indptr, neighbors.indices, target, re, dim / n0, out)
