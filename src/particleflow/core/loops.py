"""Compiled loops shared by the scheme and several models.

Each takes the kernel's compiled ``w(r, re)`` as an argument; numba specialises one loop per
kernel, so no Python function is called per particle or per pair. Callers bind the kernel with
:func:`particleflow.core.specialise.specialise`, which makes the specialised loop cacheable.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def squared_distance(position, i, j):
    """|r_j - r_i|^2 in any dimension."""
    total = 0.0
    for d in range(position.shape[1]):
        delta = position[j, d] - position[i, d]
        total += delta * delta
    return total


@nb.njit(parallel=True)  # cached through core.specialise
def number_density_loop(position, indptr, indices, re, w, out):
    """n_i = sum_{j != i, r_ij < re} w(r_ij, re) over all particles (Koshizuka & Oka 1996)."""
    n, dim = position.shape
    re2 = re * re
    for i in nb.prange(n):
        total = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            r2 = squared_distance(position, i, j)
            if r2 < re2:
                total += w(np.sqrt(r2), re)
        out[i] = total
    return out


def number_density(position, neighbors, re, kernel) -> np.ndarray:
    out = np.empty(position.shape[0])
    from .specialise import specialise

    return specialise(number_density_loop, kernel.weight)(position, neighbors.indptr,
                                                          neighbors.indices, re, out)
