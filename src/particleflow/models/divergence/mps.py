"""The MPS divergence operator (Koshizuka et al. 1998)."""

import numba as nb
import numpy as np

from ...core.interfaces import Divergence
from ...core.specialise import specialise
from ...core.templates import scalar_pair_sum


@nb.njit(cache=True, inline="always")
def divergence_term(position, velocity, i, j, r2, weight):
    """(u_j - u_i) . r_ij / |r_ij|^2 w(|r_ij|): one pair's share of <div u>_i."""
    dot = 0.0
    for d in range(position.shape[1]):
        dot += (velocity[j, d] - velocity[i, d]) * (position[j, d] - position[i, d])
    return dot / r2 * weight


class MPSDivergence(Divergence):
    """<div u>_i = D/n0 sum_j (u_j - u_i) . r_ij / |r_ij|^2 w(|r_ij|), over every neighbour."""

    name = "mps"
    reference = "Koshizuka, Nobe & Oka, Int. J. Numer. Meth. Fluids 26 (1998) 751-769"

    def apply(self, hood, velocity, target, carries=None):
        count = hood.position.shape[0]
        out = np.empty(count)
        counted = (np.ones(count, dtype=np.bool_) if carries is None
                   else np.asarray(carries, dtype=np.bool_))
        return specialise(scalar_pair_sum, hood.kernel.weight, term=divergence_term)(
            hood.position, velocity, hood.neighbors.indptr, hood.neighbors.indices, target,
            counted, hood.re, hood.dimensions / hood.n0, out)
