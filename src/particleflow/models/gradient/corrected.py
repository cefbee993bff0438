"""The gradient with the first-order correction matrix (Khayyer & Gotoh 2011; Duan et al.
2019): exact for every linear pressure field wherever a particle's neighbours span the space,
at walls and at the free surface too, where the plain MPS gradient loses its accuracy."""

import numba as nb
import numpy as np

from ...core.interfaces import Gradient
from ...core.params import Param
from ...core.specialise import specialise
from ...core.templates import difference_dyad, vector_pair_sum
from .cmps import corrected_pair_coefficient
from .koshizuka import minimum_pair_sum


@nb.njit(cache=True, inline="always")
def difference_coefficient(pressures, i, j, r2, weight):
    """(P_j - P_i) w / |r_ij|^2 (pressures: P, Phat in columns 0, 1)."""
    return (pressures[j, 0] - pressures[i, 0]) / r2 * weight


@nb.njit(cache=True, inline="always")
def sum_coefficient(pressures, i, j, r2, weight):
    """(P_i + P_j) w / |r_ij|^2: eq. 4's pair term."""
    return (pressures[i, 0] + pressures[j, 0]) / r2 * weight


PAIR_TERMS = {"difference": difference_coefficient, "sum": sum_coefficient,
              "cmps": corrected_pair_coefficient}


@nb.njit(cache=True, inline="always")
def inverse_square_weight(field, i, j, r2, weight):
    """w / |r_ij|^2: the moment matrix's pair coefficient."""
    return weight / r2


def moment_matrices(hood, weight, target, carries, scale) -> np.ndarray:
    """scale sum_j w_ij r_ij r_ij^T / |r_ij|^2 over the carrying neighbours of each target
    particle (zero elsewhere), as an (N, D, D) array."""
    position, neighbors = hood.position, hood.neighbors
    n, dim = position.shape
    moments = np.empty((n, dim * dim))
    specialise(vector_pair_sum, weight, coefficient=inverse_square_weight,
               component=difference_dyad)(
        position, position, neighbors.indptr, neighbors.indices, target, carries, hood.re,
        scale, moments)
    return moments.reshape(n, dim, dim)


class CorrectedGradient(Gradient):
    """<grad P>_i = C_i (1/n0) sum_j dP_ij r_ij / |r_ij|^2 w,
    C_i = [(1/n0) sum_j w r_ij r_ij^T / |r_ij|^2]^-1 over the carrying neighbours (Khayyer &
    Gotoh 2011, their corrected gradient; Duan et al. 2019). The pair term dP_ij (``pair``):
    ``difference`` P_j - P_i (exact for every linear field, wherever C_i exists, but its pair
    forces do not repel: measured, still water at 8 mm reached 0.44 m/s by 0.5 s and blew up at
    1.3 s), ``sum`` P_i + P_j (eq. 4's) or ``cmps`` P_i + P_j - 2 Phat_i (Khayyer & Gotoh's
    choice: the corrected CMPS).

    Inside a full regular lattice C_i = D I and this is the uncorrected form. Where the
    neighbours do not span the space well (a lone particle or a thin jet), the matrix is nearly
    singular: where det of the moment matrix falls below ``minimum_determinant`` times its full-
    lattice value (1/D)^D, C_i = D I (no correction) instead."""

    name = "corrected"
    reference = ("Khayyer & Gotoh, J. Comput. Phys. 230 (2011) 3093-3118; Duan, Koshizuka et al., "
                 "Int. J. Numer. Meth. Fluids 89 (2019)")
    params = {"minimum_determinant": Param(
        0.1, "below this fraction of the full-lattice determinant, no correction", low=0.0,
        high=1.0),
        "pair": Param("cmps", "the pair term corrected: difference, sum or cmps", kind=str,
                      choices=tuple(PAIR_TERMS))}

    def _moments(self, hood, target, carries):
        """The moment matrices and where they are corrected (det above the bound)."""
        dim = hood.position.shape[1]
        moments = moment_matrices(hood, hood.kernel.weight, target, carries, 1.0 / hood.n0)
        determinant = np.linalg.det(moments)
        return moments, target & (determinant > self.minimum_determinant * dim ** -dim)

    def corrected(self, hood, target, carries) -> np.ndarray:
        """Where C_i exists: the targets whose moment matrix passes the determinant test."""
        return self._moments(hood, target, carries)[1]

    def correction(self, hood, target, carries):
        """C_i as an (N, D, D) array (D I where not corrected or not a target)."""
        n, dim = hood.position.shape
        moments, good = self._moments(hood, target, carries)
        matrices = np.broadcast_to(dim * np.eye(dim), (n, dim, dim)).copy()
        if good.any():
            matrices[good] = np.linalg.inv(moments[good])
        return matrices

    def apply(self, hood, field, target, carries):
        plain = minimum_pair_sum(hood, field, target, carries, 1.0 / hood.n0,
                                 PAIR_TERMS[self.pair])
        matrices = self.correction(hood, target, carries)
        return np.einsum("nab,nb->na", matrices, plain)
