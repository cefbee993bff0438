"""Compiled helpers shared by the loop templates (core/templates.py) and the number density.

The number density is a pair sum of the kernel weight, looped by the scalar template; callers
bind the kernel with :func:`particleflow.core.specialise.specialise`.
"""

from __future__ import annotations

import numba as nb
import numpy as np


def neighbours_of(position, neighbors, re, kernel, members) -> np.ndarray:
    """Particles with a neighbour in ``members`` within ``re`` (kernel weight > 0), and the
    members themselves."""
    from .specialise import specialise
    from .templates import reaches

    members = np.ascontiguousarray(members, dtype=np.bool_)
    out = np.empty(position.shape[0], dtype=np.bool_)
    specialise(reaches, kernel.weight)(position, neighbors.indptr, neighbors.indices,
                                       ~members, members, re, out)
    return out | members


@nb.njit(cache=True, inline="always")
def squared_distance(position, i, j):
    """|r_j - r_i|^2 in any dimension."""
    total = 0.0
    for d in range(position.shape[1]):
        delta = position[j, d] - position[i, d]
        total += delta * delta
    return total


def number_density(position, neighbors, re, kernel) -> np.ndarray:
    """n_i = sum_{j != i, r_ij < re} w(r_ij, re) over all particles (Koshizuka & Oka 1996)."""
    from .specialise import specialise
    from .templates import scalar_pair_sum, weight_term

    everyone = np.ones(position.shape[0], dtype=np.bool_)
    out = np.empty(position.shape[0])
    neighbors = neighbors.within(re, position)
    return specialise(scalar_pair_sum, kernel.weight, term=weight_term)(
        position, position, neighbors.indptr, neighbors.indices, everyone, everyone, re, 1.0,
        out)


def surface_neighbours(position, neighbors, re, kernel, surface, spacing) -> np.ndarray:
    """sum_j s_j w(r_ij, re) / w(l0, re) over the particles j within re of each particle, s_j
    = 1 for the ``surface`` particles (a bool mask) or s_j = ``surface[j]`` (a float weight
    per particle): how many surface neighbours at one spacing their weight is worth (0 as the
    first one enters at re, so it changes continuously as particles move, and with
    continuous weights also as they change). A mask's sum is the same to the bit either way:
    w times 1.0 is w, and the particles left out are those of weight 0."""
    from .specialise import specialise
    from .templates import scalar_pair_sum

    everyone = np.ones(position.shape[0], dtype=np.bool_)
    out = np.empty(position.shape[0])
    neighbors = neighbors.within(re, position)
    scale = 1.0 / kernel.weight(spacing, re)
    weights = np.ascontiguousarray(surface, dtype=np.float64)
    return specialise(scalar_pair_sum, kernel.weight, term=weighted_term)(
        position, weights, neighbors.indptr, neighbors.indices, everyone, weights > 0.0, re,
        scale, out)


@nb.njit(cache=True, inline="always")
def weighted_term(position, weights, i, j, r2, weight):
    """w(r_ij) times neighbour j's own weight."""
    return weight * weights[j]


@nb.njit(cache=True, inline="always")
def approach_term(position, velocity, i, j, r2, slope):
    """dw/dr (u_j - u_i) . r_ij / |r_ij|: the rate at which pair (i, j) adds to n_i."""
    dot = 0.0
    for d in range(position.shape[1]):
        dot += (velocity[j, d] - velocity[i, d]) * (position[j, d] - position[i, d])
    return slope * dot / np.sqrt(r2)


def number_density_rate(position, velocity, neighbors, re, kernel) -> np.ndarray:
    """Dn_i/Dt = sum_j dw/dr(r_ij) (u_j - u_i) . r_ij / r_ij over all particles: the exact time
    derivative of :func:`number_density` as the particles move with ``velocity`` (Khayyer &
    Gotoh 2009's higher-order source differentiates n this way instead of differencing it)."""
    from .errors import CaseError
    from .specialise import specialise
    from .templates import scalar_pair_sum

    if kernel.derivative is None:
        raise CaseError("components.kernel.type",
                        f"kernel {kernel.name!r} has no derivative, which the chosen models "
                        f"need (the higher-order source and Laplacian differentiate the kernel)")
    everyone = np.ones(position.shape[0], dtype=np.bool_)
    out = np.empty(position.shape[0])
    return specialise(scalar_pair_sum, kernel.derivative, term=approach_term)(
        position, velocity, neighbors.indptr, neighbors.indices, everyone, everyone, re, 1.0,
        out)
