"""The symmetric renormalisation of eq. 4's pair gradient: exact for linear pressure on any
particle arrangement, still pairwise antisymmetric, so the exact projection keeps its
divergence-free velocity.

Eq. 4, <grad P>_i = D/n0 sum_j (P_i + P_j) r_ij w_ij / r_ij^2, applied to a linear field
P = P_i + a . r gives M_i a plus the pair sum's zeroth-order part, with the moment matrix
M_i = D/n0 sum_j w_ij e_ij e_ij^T (e_ij = r_ij / r_ij). On the regular lattice M_i = I. As the
flow strains and stirs the particles M_i drifts from I: measured in the forced sloshing below
resonance (8 mm), the interior's M_xx and M_zz fall to 0.984 by 1.3 s while the gradient's own
number density stays within 1e-4, so the gradient under-reads and the pressure that holds the
water up reads 1.6 % of rho g h high (about 30 Pa at P1; docs/validation.md).

The correction matrix C_i = M_i^-1 (Bonet & Lok 1999; in MPS Khayyer & Gotoh 2011, Duan et
al. 2019) multiplies each particle's own sum in those references, which breaks the pair
symmetry: the momentum is no longer conserved, pair forces stop being repulsive and minus the
transpose of the gradient is no longer a divergence. Here the correction is applied to the
pair instead: r_ij becomes M_ij r_ij with the symmetric pair matrix

    M_ij = I + (K_i + K_j) / max(1, a_i + a_j),   K_i = a_i (C_i - I),

so M_ij = M_ji (the pair term stays antisymmetric), M_ij = (C_i + C_j)/2 between two corrected
particles (exact for linear fields where C varies slowly) and C_i between a corrected fluid
particle and a wall particle (a = 0). ``a_i`` in [0, 1] fades the correction out where the
gradient's neighbourhood is cut (the free surface, spray; there M_i stands for the missing
fluid, not for disorder): a = 1 where the pair-weight sum is at least 0.95 of its lattice value,
0 below 0.85, linear between, and 0 where det M_i is below a quarter.

A particle's renormalisation is packed as one row of an (N, D^2 + 1) array: K_i row by row,
then a_i; the pair bodies below read it from a column ``offset`` of the field they get.
"""

import numba as nb
import numpy as np

from ...core.specialise import specialise
from ...core.templates import (field_difference, scalar_pair_sum, the_weight, vector_pair_sum,
                               weight_term)
from .corrected import moment_matrices

#: the pair-weight sum (over its lattice value) above which a particle is fully corrected, and
#: the width of the fade below it
FULL_NEIGHBOURHOOD, FADE = 0.95, 0.10
#: below this det M_i (1 on the lattice) the neighbours do not span the space: no correction
MINIMUM_DETERMINANT = 0.25


@nb.njit(cache=True, inline="always")
def _pair_matrix_row(position, field, offset, i, j, c):
    """Row c of M_ij times r_ij (the renormalisation at ``field[:, offset:]``)."""
    dim = position.shape[1]
    blend = max(1.0, field[i, offset + dim * dim] + field[j, offset + dim * dim])
    value = position[j, c] - position[i, c]
    for e in range(dim):
        k = offset + c * dim + e
        value += (field[i, k] + field[j, k]) / blend * (position[j, e] - position[i, e])
    return value


@nb.njit(cache=True, inline="always")
def renormalised_pair(position, renormalisation, i, j, c):
    """Component c of M_ij r_ij (the field is the renormalisation itself): a matrix row entry."""
    return _pair_matrix_row(position, renormalisation, 0, i, j, c)


@nb.njit(cache=True, inline="always")
def renormalised_pressure_pair(position, field, i, j, c):
    """Component c of M_ij r_ij, the field being [P | renormalisation]."""
    return _pair_matrix_row(position, field, 1, i, j, c)


@nb.njit(cache=True, inline="always")
def packed_pressure_sum(field, i, j, r2, weight):
    """(P_j + P_i) w / |r_ij|^2, the field being [P | renormalisation]."""
    return (field[j, 0] + field[i, 0]) / r2 * weight


@nb.njit(cache=True, inline="always")
def renormalised_divergence_term(position, field, i, j, r2, weight):
    """(u_j - u_i) . M_ij r_ij / |r_ij|^2 w, the field being [u | renormalisation]: one pair's
    share of minus the transpose of the renormalised gradient."""
    dim = position.shape[1]
    dot = 0.0
    for c in range(dim):
        dot += (field[j, c] - field[i, c]) * _pair_matrix_row(position, field, dim, i, j, c)
    return dot / r2 * weight


def smoothed(hood, weight, packed, corrected, passes: int) -> np.ndarray:
    """``packed`` averaged ``passes`` times over each corrected particle and its corrected
    neighbours, weighed by the gradient's pair weight (the particle itself by the weight's
    peak): the particle-scale part of the moment matrix's error, which carries the pair
    form's stiffness, is left alone; what stays is its smooth part, the bias."""
    position, neighbors = hood.position, hood.neighbors
    n = position.shape[0]
    total = np.empty(n)
    specialise(scalar_pair_sum, weight, term=weight_term)(
        position, position, neighbors.indptr, neighbors.indices, corrected, corrected, hood.re,
        1.0, total)
    # the weighted mean as the value plus the weighted mean of the differences to it
    share = (1.0 / (weight(0.0, hood.re) + total))[:, None]
    differences = specialise(vector_pair_sum, weight, coefficient=the_weight,
                             component=field_difference)
    for _ in range(passes):
        change = np.empty_like(packed)
        differences(position, packed, neighbors.indptr, neighbors.indices, corrected,
                    corrected, hood.re, 1.0, change)
        packed = np.where(corrected[:, None], packed + share * change, 0.0)
    return packed


def renormalisation(hood, weight, corrected, carries) -> np.ndarray:
    """The (N, D^2 + 1) renormalisation [K_i | a_i] of the ``corrected`` particles (zero
    elsewhere), from their carrying neighbours with the gradient's pair ``weight``."""
    position, neighbors = hood.position, hood.neighbors
    n, dim = position.shape
    moments = moment_matrices(hood, weight, corrected, carries, dim / hood.n0)
    fullness = np.empty(n)
    specialise(scalar_pair_sum, weight, term=weight_term)(
        position, position, neighbors.indptr, neighbors.indices, corrected, carries, hood.re,
        1.0 / hood.n0, fullness)
    blend = np.clip((fullness - (FULL_NEIGHBOURHOOD - FADE)) / FADE, 0.0, 1.0)
    blend[~corrected] = 0.0
    blend[np.linalg.det(moments) < MINIMUM_DETERMINANT] = 0.0
    out = np.zeros((n, dim * dim + 1))
    good = blend > 0.0
    if good.any():
        change = np.linalg.inv(moments[good]) - np.eye(dim)
        out[good, :dim * dim] = (blend[good, None, None] * change).reshape(-1, dim * dim)
        out[good, dim * dim] = blend[good]
    return out
