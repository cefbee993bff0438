"""Free-surface detection by the asymmetry vector F (paper eq. 8-9)."""

import numba as nb
import numpy as np

from ...core.interfaces import FreeSurface
from ...core.params import Param
from ...core.state import FLUID
from ...core.loops import squared_distance
from ...core.specialise import specialise


@nb.njit(parallel=True)  # cached through core.specialise
def surface_vector_norm_loop(position, indptr, indices, re, scale, w, out):
    """|F_i| with F_i = D/n0 sum_j (r_i - r_j)/|r_i - r_j| w(|r_ij|)  (eq. 8)."""
    n, dim = position.shape
    re2 = re * re
    vector = np.empty((n, dim))
    for i in nb.prange(n):
        for d in range(dim):
            vector[i, d] = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            r = np.sqrt(r2)
            c = w(r, re) / r
            for d in range(dim):
                vector[i, d] -= c * (position[j, d] - position[i, d])
        norm2 = 0.0
        for d in range(dim):
            norm2 += vector[i, d] * vector[i, d]
        out[i] = scale * np.sqrt(norm2)
    return out


def surface_vector_norms(inputs):
    out = np.empty(inputs.position.shape[0])
    dim = inputs.position.shape[1]
    return specialise(surface_vector_norm_loop, inputs.kernel.weight)(
        inputs.position, inputs.neighbors.indptr, inputs.neighbors.indices, inputs.re,
        dim / inputs.n0, out)


class VectorFSurface(FreeSurface):
    """Surface where |F_i| > alpha, alpha = alpha_ratio |F0|  (eq. 9)."""

    name = "vector-f"
    reference = "Zhang & Wan (MLParticle-SJTU); paper eq. 8-9"
    params = {"alpha_ratio": Param(0.9, "alpha / |F0|", low=0.0, low_open=True)}

    def detect(self, inputs):
        norms = surface_vector_norms(inputs)
        return (norms > self.alpha_ratio * inputs.reference_vector_norm) & (inputs.kind == FLUID)
