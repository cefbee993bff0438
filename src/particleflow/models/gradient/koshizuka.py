"""The original MPS gradient with the neighbourhood minimum (Koshizuka & Oka 1996)."""

import numba as nb
import numpy as np

from ...core.interfaces import Gradient
from ...core.loops import squared_distance
from ...core.specialise import specialise
from ...core.templates import along_pair, vector_pair_sum


@nb.njit(cache=True, parallel=True)
def neighbourhood_minimum(position, pressure, indptr, indices, target, carries, re, out):
    """out[i, 0] = P_i, out[i, 1] = min of P over i and its carrying neighbours within re."""
    re2 = re * re
    for i in nb.prange(position.shape[0]):
        lowest = pressure[i]
        if target[i]:
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                if carries[j] and pressure[j] < lowest and \
                        squared_distance(position, i, j) < re2:
                    lowest = pressure[j]
        out[i, 0] = pressure[i]
        out[i, 1] = lowest
    return out


@nb.njit(cache=True, inline="always")
def above_minimum_coefficient(pressures, i, j, r2, weight):
    """(P_j - Phat_i) w / |r_ij|^2, Phat_i in column 1 of ``pressures``."""
    return (pressures[j, 0] - pressures[i, 1]) / r2 * weight


def minimum_pair_sum(hood, field, target, carries, scale, coefficient):
    """scale sum_j coefficient(P and Phat, i, j, r2, w) r_ij over the carrying neighbours: the
    pair sum of the gradients whose pair term uses the neighbourhood minimum Phat."""
    position, neighbors = hood.position, hood.neighbors
    pressures = neighbourhood_minimum(position, field, neighbors.indptr, neighbors.indices,
                                      target, carries, hood.re, np.empty((field.size, 2)))
    out = np.empty_like(position)
    return specialise(vector_pair_sum, hood.kernel.weight, coefficient=coefficient,
                      component=along_pair)(
        position, pressures, neighbors.indptr, neighbors.indices, target, carries, hood.re,
        scale, out)


class KoshizukaGradient(Gradient):
    """<grad P>_i = D/n0 sum_j (P_j - Phat_i) r_ij / |r_ij|^2 w, Phat_i = min over i's
    neighbourhood."""

    name = "koshizuka"
    reference = "Koshizuka & Oka, Nucl. Sci. Eng. 123 (1996) 421-434"
    #: the pair body (a staticmethod: a compiled function on a class would bind as a method)
    pair_term = staticmethod(above_minimum_coefficient)

    def apply(self, hood, field, target, carries):
        return minimum_pair_sum(hood, field, target, carries, hood.dimensions / hood.n0,
                                self.pair_term)
