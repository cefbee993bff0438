"""The MPS Laplacian of Koshizuka et al. 1998 (paper eq. 5-6)."""

import numpy as np

from ...core.interfaces import Laplacian
from ...core.specialise import specialise
from ...core.templates import (field_difference, matrix_rows, the_weight, vector_pair_sum,
                               weight_entry)


class KoshizukaLaplacian(Laplacian):
    """<lap phi>_i = 2D/(n0 lambda) sum_j (phi_j - phi_i) w(|r_ij|)  (eq. 5); the PPE matrix
    A = -lap with A_ij = -2D/(n0 lambda) w_ij, A_ii = 2D/(n0 lambda) sum_j w_ij over every
    pressure-carrying neighbour; a Dirichlet row is 2D/lambda (a full row's diagonal)."""

    name = "koshizuka"
    reference = "Koshizuka, Nobe & Oka, Int. J. Numer. Meth. Fluids 26 (1998) 751-769; eq. 5-6"

    def pair_weight(self, kernel, dimensions):
        """The compiled pair weight f(r, re) of eq. 5: the kernel itself."""
        return kernel.weight

    def apply(self, hood, field, target, include):
        dim = hood.dimensions
        field2d = np.ascontiguousarray(field.reshape(field.shape[0], -1), dtype=np.float64)
        out = np.empty_like(field2d)
        specialise(vector_pair_sum, self.pair_weight(hood.kernel, dim), coefficient=the_weight,
                   component=field_difference)(
            hood.position, field2d, hood.neighbors.indptr, hood.neighbors.indices, target,
            include, hood.re, 2.0 * dim / (hood.n0 * hood.lam), out)
        return out.reshape(field.shape)

    def matrix(self, hood, unknown, dirichlet):
        dim = hood.dimensions
        rows = np.flatnonzero(unknown >= 0)
        return specialise(matrix_rows, hood.kernel.weight, entry=weight_entry)(
            hood.position, hood.neighbors.indptr, hood.neighbors.indices, rows, unknown,
            dirichlet, hood.re, 2.0 * dim / (hood.n0 * hood.lam), 2.0 * dim / hood.lam)
