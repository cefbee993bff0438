"""The higher-order Laplacian of Khayyer & Gotoh (2010, 2-D; 2012, 3-D): the divergence of the
MPS gradient taken analytically, so each pair is weighed by the kernel's derivatives instead
of by the kernel itself."""

import numba as nb
import numpy as np

from ...core.errors import CaseError
from ...core.lattice import lattice_offsets
from ...core.specialise import specialise
from ...core.templates import matrix_rows, weight_entry
from .koshizuka import KoshizukaLaplacian

@nb.njit(cache=True)
def planar_pair_weight(r, re, slope, curvature):
    """w'' - w'/r: Khayyer & Gotoh's 2-D pair weight (3 re / r^3 for w = re/r - 1); r is
    clipped to 1e-6 re (a literal: a generated loop imports functions, not constants)."""
    r = max(r, 1e-6 * re)
    return curvature(r, re) - slope(r, re) / r


@nb.njit(cache=True)
def spatial_pair_weight(r, re, slope, curvature):
    """w'': the 3-D pair weight (2 re / r^3 for w = re/r - 1)."""
    return curvature(max(r, 1e-6 * re), re)


def pair_weight(kernel, dimensions):
    """The compiled f(r, re) of the kernel in this dimension (cached like any loop)."""
    if kernel.derivative is None or kernel.second_derivative is None:
        raise CaseError("components.laplacian.type",
                        f"'higher-order' differentiates the kernel twice; kernel {kernel.name!r}"
                        f" declares no derivatives")
    if dimensions not in (2, 3):
        raise CaseError("components.laplacian.type", f"'higher-order' is defined in 2-D and 3-D,"
                                                     f" not {dimensions}-D")
    template = planar_pair_weight if dimensions == 2 else spatial_pair_weight
    return specialise(template, slope=kernel.derivative, curvature=kernel.second_derivative)


class HigherOrderLaplacian(KoshizukaLaplacian):
    """<lap phi>_i = 2D/(n0 lambda_HL) sum_j (phi_j - phi_i) f(r_ij), f = w'' - w'/r in 2-D and
    w'' in 3-D (Khayyer & Gotoh 2010, 2012), lambda_HL = sum f r^2 / n0 over the lattice.

    Khayyer & Gotoh write the prefactor 1/n0. That is exact for quadratic fields on the lattice
    only by chance of kernel and radius: for w = re/r - 1 in 2-D the Laplacian of x^2 comes out
    2.13, 1.86 and 1.68 times too large at re = 2.1, 3.1 and 4.0 l0 (sum f r^2 / (2 D n0) on
    the lattice), and a PPE that much too stiff gives a pressure that much too small. lambda_HL
    plays eq. 6's role: with it the operator is exact for quadratics on the lattice, like eq. 5,
    and the pair weighting is Khayyer & Gotoh's.

    f does not vanish at re for kernels whose slope does not (eq. 3, Koshizuka's), so the
    operator jumps as a neighbour crosses re: choose re off the lattice distances (2.1 or 3.1 l0,
    not 2 or 4 l0)."""

    name = "higher-order"
    reference = ("Khayyer & Gotoh, Appl. Ocean Res. 32 (2010) 124-131 (HL, 2-D); "
                 "J. Comput. Phys. 231 (2012) 6324 (3-D); lambda normalised on the lattice")

    def reference_lambda(self, kernel, dimensions, spacing, re):
        weight = self.pair_weight(kernel, dimensions)
        offsets = lattice_offsets(dimensions, spacing, re)
        distance = np.linalg.norm(offsets, axis=1)
        f = np.vectorize(weight, otypes=[np.float64])(distance, float(re))
        n0 = float(kernel(distance, re).sum())
        return float((f * distance**2).sum() / n0)

    def pair_weight(self, kernel, dimensions):
        return pair_weight(kernel, dimensions)

    def matrix(self, hood, unknown, dirichlet):
        dim = hood.dimensions
        rows = np.flatnonzero(unknown >= 0)
        indptr, cols, data, anchored = specialise(
            matrix_rows, self.pair_weight(hood.kernel, dim), entry=weight_entry)(
            hood.position, hood.neighbors.indptr, hood.neighbors.indices, rows, unknown,
            dirichlet, hood.re, 2.0 * dim / (hood.n0 * hood.lam), 1.0)
        # a Dirichlet row's value: the mean free row's diagonal (eq. 5's is 2D/lambda, that of
        # a full row), so the identity rows are of the size of the others
        boundary = dirichlet[rows]
        if boundary.any() and (~boundary).any():
            row = np.repeat(np.arange(rows.size), np.diff(indptr))
            on_diagonal = cols == row
            data[indptr[:-1][boundary]] = data[on_diagonal & ~boundary[row]].mean()
        return indptr, cols, data, anchored
