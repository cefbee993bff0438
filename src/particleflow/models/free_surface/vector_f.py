"""Free-surface detection by the asymmetry vector F (paper eq. 8-9)."""

import numba as nb
import numpy as np

from ...core.interfaces import FreeSurface
from ...core.params import Param
from ...core.state import FLUID
from ...core.specialise import specialise
from ...core.templates import along_pair, vector_pair_sum


@nb.njit(cache=True, inline="always")
def away_from_neighbour(field, i, j, r2, weight):
    """-w / |r_ij|: F's coefficient of r_ij = r_j - r_i (eq. 8 sums (r_i - r_j)/r w)."""
    return -(weight / np.sqrt(r2))


def surface_vector_norms(inputs, target):
    """|F_i| with F_i = D/n0 sum_j (r_i - r_j)/|r_i - r_j| w(|r_ij|) over every neighbour
    (eq. 8), for the particles in the boolean mask `target` (zero elsewhere: a test that needs
    F only for a band of doubtful particles pays only for those)."""
    position = inputs.position
    everyone = np.ones(position.shape[0], dtype=np.bool_)
    vector = np.empty_like(position)
    neighbors = inputs.neighbors.within(inputs.re, position)
    specialise(vector_pair_sum, inputs.kernel.weight, coefficient=away_from_neighbour,
               component=along_pair)(
        position, position, neighbors.indptr, neighbors.indices, target,
        everyone, inputs.re, 1.0, vector)
    return position.shape[1] / inputs.n0 * np.sqrt((vector * vector).sum(axis=1))


class VectorFSurface(FreeSurface):
    """Surface where |F_i| > alpha, alpha = alpha_ratio |F0|  (eq. 9)."""

    name = "vector-f"
    reference = "Zhang & Wan (MLParticle-SJTU); paper eq. 8-9"
    params = {"alpha_ratio": Param(0.9, "alpha / |F0|", low=0.0, low_open=True)}

    def detect(self, inputs):
        fluid = inputs.kind == FLUID
        norms = surface_vector_norms(inputs, fluid)
        return (norms > self.alpha_ratio * inputs.reference_vector_norm) & fluid
