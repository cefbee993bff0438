"""The exact projection: the PPE matrix is minus the divergence of the very gradient that
corrects the velocity, so the corrected velocity has zero discrete divergence.

With eq. 4's pair gradient, (G P)_i = D/n0 sum_j (P_j + P_i) r_ij w_ij / r_ij^2 over the
pressure-carrying neighbours, the divergence that is its negative transpose (the discrete
duality of div and grad: sum_i u_i . (G P)_i = -sum_j P_j (D u)_j) is

    (D u)_j = D/n0 sum_k (u_k - u_j) . r_jk w_jk / r_jk^2

with the gradient's own pair weight w and n0, over the same pressure-carrying neighbours
(the MPS divergence form, weighed like the gradient). Walls do not move with the correction,
so only the fluid columns of G enter the matrix; the walls' velocity enters the source through
D u*. The PPE  (G^T G) P = -(1 - gamma) rho/dt D u* + ...  then has a symmetric positive
semi-definite matrix, and after u = u* - dt/rho G P the divergence D u is exactly the density
part of the source, at every free row: -D G A^-1 = I (docs/theory.md).

The composite stencil reaches two gradient radii. Pressure modes that the gradient does not
see (a checkerboard on a regular lattice: G of it vanishes) are left to the solver's warm start;
they move no particle.
"""

import numba as nb
import numpy as np
import scipy.sparse as sp

from ...core.errors import CaseError
from ...core.interfaces import Projection
from ...core.params import Param
from ...core.loops import squared_distance
from ...core.specialise import specialise
from .laplacian import LaplacianProjection


@nb.njit(parallel=True)  # cached through core.specialise
def pair_divergence_loop(position, velocity, indptr, indices, target, carries, re, scale, w,
                         out):
    """(D u)_j = scale sum_k (u_k - u_j) . r_jk w(r_jk) / r_jk^2 over carrying neighbours k."""
    n, dim = position.shape
    re2 = re * re
    for j in nb.prange(n):
        out[j] = 0.0
        if not target[j]:
            continue
        total = 0.0
        for m in range(indptr[j], indptr[j + 1]):
            k = indices[m]
            if not carries[k]:
                continue
            r2 = squared_distance(position, j, k)
            if r2 >= re2:
                continue
            dot = 0.0
            for d in range(dim):
                dot += (velocity[k, d] - velocity[j, d]) * (position[k, d] - position[j, d])
            total += dot / r2 * w(np.sqrt(r2), re)
        out[j] = scale * total
    return out


class ExactProjection(Projection):
    """A = G_f^T G_f + epsilon A_lap over the free rows (G_f: the gradient's fluid rows and free
    columns; A_lap: the Laplacian model's PPE matrix), D = -G^T (with the walls' velocity).

    Needs a gradient of eq. 4's pair form. With epsilon = 0 the projection is exact; but pressure
    modes the gradient hardly sees (G P ~ 0) then make A nearly singular, and a density source
    with a part in them (the gamma term of eq. 7) gets unbounded pressures: measured, still water
    blew up in 15 steps. A small epsilon bounds those modes and keeps every other one exact to
    O(epsilon): the generalised eigenvalues mu of -D G x = mu A x lie in [0, 1), so no mode is
    over-corrected and none can alternate (docs/theory.md)."""

    name = "exact"
    reference = ("exact projection (Cummins & Rudman, J. Comput. Phys. 152 (1999) 584); MPS: "
                 "the Laplacian as the divergence of the gradient, cf. Khayyer & Gotoh 2010/2011,"
                 " Duan et al. 2019; docs/theory.md")
    params = {"stabilisation": Param(0.1, "epsilon: weight of the Laplacian model's matrix "
                                          "added to -D G", low=0.0)}

    def __init__(self, **values):
        super().__init__(**values)
        self._gradient = None  # (key, matrix over the carrying particles)

    @staticmethod
    def _pair_weight(sim):
        pair_weight = getattr(sim.gradient, "pair_weight", None)
        if pair_weight is None or not hasattr(sim.gradient, "matrix"):
            raise CaseError("components.projection.type",
                            f"'exact' needs a gradient of eq. 4's pair form (one with a pair "
                            f"weight and a matrix), not {sim.gradient.name!r}")
        return pair_weight(sim.kernel)

    def gradient_matrix(self, sim) -> sp.csr_matrix:
        """G over the fluid rows (N D of them) and the carrying particles' columns (in PPE row
        order), for this step's positions; built once per pressure stage."""
        key = (sim.state.step, id(sim.neighbors))
        if self._gradient is not None and self._gradient[0] == key:
            return self._gradient[1]
        self._pair_weight(sim)
        s = sim.settings
        full = sim.gradient.matrix(sim.state.position, sim.neighbors, sim.fluid, sim.carries,
                                   s.radii["gradient"], sim.n0["pressure_gradient"], sim.kernel)
        matrix = full[:, sim.pressure_particles].tocsr()
        self._gradient = (key, matrix)
        return matrix

    def matrix(self, sim, dirichlet):
        g = self.gradient_matrix(sim)
        rows = sim.pressure_particles
        boundary = dirichlet[rows]
        full = (g.T @ g).tocsr()
        keep = sp.diags((~boundary).astype(np.float64))
        matrix = (keep @ full @ keep).tocsr()
        diagonal = matrix.diagonal()
        scale = float(diagonal[~boundary].mean()) if (~boundary).any() else 1.0
        matrix = matrix + sp.diags(np.where(boundary, scale, 0.0))
        anchored = boundary | ((abs(full) @ boundary.astype(np.float64)) > 0.0)
        if self.stabilisation > 0.0:
            laplacian, laplacian_anchored = LaplacianProjection().matrix(sim, dirichlet)
            matrix = matrix + self.stabilisation * laplacian
            anchored |= laplacian_anchored
        matrix = matrix.tocsr()
        matrix.eliminate_zeros()
        matrix.sort_indices()
        return matrix, anchored

    def divergence(self, sim, velocity, target):
        s = sim.settings
        out = np.empty(sim.state.count)
        return specialise(pair_divergence_loop, self._pair_weight(sim))(
            sim.state.position, velocity, sim.neighbors.indptr, sim.neighbors.indices, target,
            sim.carries, s.radii["gradient"], sim.state.position.shape[1]
            / sim.n0["pressure_gradient"], out)

