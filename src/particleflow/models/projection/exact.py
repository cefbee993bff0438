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
from ...core.sparse import weighted_sum
from .laplacian import LaplacianProjection


@nb.njit(cache=True)
def _by_column(start, column, n):
    """For each particle j, the entries of G that lie in its column (a counting sort)."""
    count = np.zeros(n + 1, dtype=np.int64)
    for e in range(column.size):
        count[column[e] + 1] += 1
    begin = np.cumsum(count)
    fill = begin[:-1].copy()
    entries = np.empty(column.size, dtype=np.int64)
    owner = np.empty(column.size, dtype=np.int64)
    for i in range(n):
        for e in range(start[i], start[i + 1]):
            entries[fill[column[e]]] = e
            owner[e] = i
            fill[column[e]] += 1
    return begin, entries, owner


@nb.njit(cache=True, parallel=True)
def normal_matrix_loop(start, column, vector, begin, entries, owner, rows, row_of, dirichlet,
                       chunks):
    """CSR of G_f^T G_f over the pressure-carrying particles ``rows`` (in that order; ``row_of``
    maps a particle to its row): A_jk = sum_i g_i(j) . g_i(k) over the fluid i whose gradient
    involves both, Dirichlet columns left out (P = 0 there); a Dirichlet row holds only its
    diagonal, 0 (the caller sets it). ``anchored[r]``: row r couples to a Dirichlet particle.

    Two passes over the rows, in ``chunks`` with one marker array each (where column c sits
    in the current row), so no row allocates: the first counts each row's columns, the second
    fills the exact CSR and sorts each row."""
    nrows = rows.size
    target = np.empty(column.size, dtype=np.int64)  # the row of each entry's column, -1: P = 0
    for f in nb.prange(column.size):
        target[f] = -1 if dirichlet[column[f]] else row_of[column[f]]
    size = np.zeros(nrows + 1, dtype=np.int64)
    anchored = np.zeros(nrows, dtype=np.bool_)
    for chunk in nb.prange(chunks):
        seen = np.full(nrows, -1, dtype=np.int64)
        for r in range(chunk * nrows // chunks, (chunk + 1) * nrows // chunks):
            j = rows[r]
            if dirichlet[j]:
                size[r + 1] = 1
                anchored[r] = True
                continue
            count = 0
            for m in range(begin[j], begin[j + 1]):
                i = owner[entries[m]]
                for f in range(start[i], start[i + 1]):
                    c = target[f]
                    if c < 0:
                        anchored[r] = True
                    elif seen[c] != r:
                        seen[c] = r
                        count += 1
            size[r + 1] = count
    indptr = np.cumsum(size)
    cols = np.empty(indptr[nrows], dtype=np.int64)
    data = np.zeros(indptr[nrows])
    for chunk in nb.prange(chunks):
        slot_of = np.full(nrows, -1, dtype=np.int64)
        for r in range(chunk * nrows // chunks, (chunk + 1) * nrows // chunks):
            base = indptr[r]
            j = rows[r]
            if dirichlet[j]:
                cols[base] = r
                continue
            used = 0
            for m in range(begin[j], begin[j + 1]):
                e = entries[m]
                i = owner[e]
                for f in range(start[i], start[i + 1]):
                    c = target[f]
                    if c < 0:
                        continue
                    value = 0.0
                    for d in range(vector.shape[1]):
                        value += vector[e, d] * vector[f, d]
                    if slot_of[c] < 0:
                        slot_of[c] = base + used
                        cols[base + used] = c
                        used += 1
                    data[slot_of[c]] += value
            for q in range(base, base + used):  # reset the markers, then sort the row
                slot_of[cols[q]] = -1
            for q in range(base + 1, base + used):
                c, v = cols[q], data[q]
                p = q - 1
                while p >= base and cols[p] > c:
                    cols[p + 1], data[p + 1] = cols[p], data[p]
                    p -= 1
                cols[p + 1], data[p + 1] = c, v
    return indptr, cols, data, anchored


class ExactProjection(Projection):
    """A = (1 - epsilon) G_f^T G_f + epsilon A_lap over the free rows (G_f: the gradient's fluid
    rows and free columns; A_lap: the Laplacian model's PPE matrix), D = -G^T (with the walls'
    velocity).

    Needs a gradient of eq. 4's pair form. With epsilon = 0 the projection is exact; but pressure
    modes the gradient hardly sees (G P ~ 0) then make A nearly singular, and a density source
    with a part in them (the gamma term of eq. 7) gets unbounded pressures (still water blew up
    within a few steps). An epsilon > 0 bounds those modes: the generalised eigenvalues of
    -D G x = mu A x then lie in [0, 1/(1 - epsilon)], so no mode is over-corrected by more than
    that and none alternates (docs/theory.md). The blend keeps smooth modes exact at every
    epsilon (an additive G^T G + epsilon A_lap made them 1/(1 + epsilon) too weak); the default
    and what it measured: docs/validation.md, "The blend" and "Ranking the remedies"."""

    name = "exact"
    reference = ("exact projection (Cummins & Rudman, J. Comput. Phys. 152 (1999) 584); MPS: "
                 "the Laplacian as the divergence of the gradient, cf. Khayyer & Gotoh 2010/2011,"
                 " Duan et al. 2019; docs/theory.md")
    params = {"stabilisation": Param(0.1, "epsilon: share of the Laplacian model's matrix in "
                                          "the blend with -D G", low=0.0, high=1.0)}

    def __init__(self, **values):
        super().__init__(**values)
        self._gradient = None  # (step key, G by rows) for this pressure stage

    @staticmethod
    def _pair_weight(sim):
        pair_weight = getattr(sim.gradient, "pair_weight", None)
        if pair_weight is None or not all(hasattr(sim.gradient, method)
                                          for method in ("matrix_rows", "divergence")):
            raise CaseError("components.projection.type",
                            f"'exact' needs a gradient of eq. 4's pair form (one with a pair "
                            f"weight, matrix rows and the divergence of its transpose), not "
                            f"{sim.gradient.name!r}")
        return pair_weight(sim.kernel)

    def _gradient_rows(self, sim):
        """G by rows for this step's positions (built once per pressure stage)."""
        key = (sim.state.step, id(sim.neighbors))
        if self._gradient is not None and self._gradient[0] == key:
            return self._gradient[1]
        self._pair_weight(sim)
        rows = sim.gradient.matrix_rows(sim.neighbourhood("gradient"), sim.fluid, sim.carries)
        self._gradient = (key, rows)
        return rows

    def matrix(self, sim, dirichlet):
        start, column, vector = self._gradient_rows(sim)
        begin, entries, owner = _by_column(start, column, sim.state.count)
        rows = sim.pressure_particles
        indptr, cols, data, anchored = normal_matrix_loop(
            start, column, vector, begin, entries, owner, rows, sim.pressure_row, dirichlet,
            8 * nb.get_num_threads())
        boundary = dirichlet[rows]
        size = rows.size
        matrix = sp.csr_matrix((data, cols, indptr), shape=(size, size))
        diagonal = matrix.diagonal()
        scale = float(diagonal[~boundary].mean()) if (~boundary).any() else 1.0
        matrix.data[indptr[:-1][boundary]] = scale
        if self.stabilisation > 0.0:
            laplacian, laplacian_anchored = LaplacianProjection().matrix(sim, dirichlet)
            matrix = weighted_sum(matrix, 1.0 - self.stabilisation, laplacian,
                                  self.stabilisation)
            anchored |= laplacian_anchored
        matrix.sort_indices()
        return matrix, anchored

    def divergence(self, sim, velocity, target):
        self._pair_weight(sim)
        return sim.gradient.divergence(sim.neighbourhood("gradient"), velocity, target,
                                       sim.carries, sim.fluid)
