"""The original MPS gradient with the neighbourhood minimum (Koshizuka & Oka 1996)."""

import numba as nb
import numpy as np

from ...core.interfaces import Gradient
from ...core.loops import squared_distance
from ...core.specialise import specialise


@nb.njit(parallel=True)  # cached through core.specialise
def koshizuka_gradient_loop(position, pressure, indptr, indices, target, carries, re, scale, w,
                            out):
    """<grad P>_i = D/n0 sum_j (P_j - Phat_i) r_ij / |r_ij|^2 w, Phat_i = min over i's neighbours."""
    n, dim = position.shape
    re2 = re * re
    for i in nb.prange(n):
        for d in range(dim):
            out[i, d] = 0.0
        if not target[i]:
            continue
        lowest = pressure[i]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not carries[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 < re2 and pressure[j] < lowest:
                lowest = pressure[j]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not carries[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            c = (pressure[j] - lowest) / r2 * w(np.sqrt(r2), re)
            for d in range(dim):
                out[i, d] += c * (position[j, d] - position[i, d])
        for d in range(dim):
            out[i, d] *= scale
    return out


class KoshizukaGradient(Gradient):
    name = "koshizuka"
    reference = "Koshizuka & Oka, Nucl. Sci. Eng. 123 (1996) 421-434"

    def apply(self, position, field, neighbors, target, carries, re, n0, kernel):
        out = np.empty_like(position)
        dim = position.shape[1]
        return specialise(koshizuka_gradient_loop, kernel.weight)(
            position, field, neighbors.indptr, neighbors.indices, target, carries, re, dim / n0,
            out)
