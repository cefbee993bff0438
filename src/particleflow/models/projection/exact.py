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
from ...core.sparse import FactoredMatrix
from ..gradient.momentum_conserving import rows_divergence, rows_product
from .image_terms import ImageGradientRows
from .laplacian import LaplacianProjection


@nb.njit(cache=True, parallel=True)
def gram_rows_loop(start, column, vector, row_of, dirichlet, boundary, weight):
    """U = weight G_f as CSR arrays (int32), one row per fluid particle and direction, its
    columns the PPE rows (``row_of``) of the free carriers (a Dirichlet column is P = 0: left
    out), so U^T U = weight^2 G_f^T G_f. Also the squared column norms of G_f (the diagonal of
    G_f^T G_f), those of U (U^T U's diagonal, summed in U's entry order as a bincount over U
    sums them) and ``anchored[r]``: row r is Dirichlet or shares a gradient row with a
    Dirichlet particle (couples to it through G^T G). ``dirichlet`` by particle, ``boundary``
    by row.

    A particle's rows are counted and written by one thread (over the particles with a row:
    the fluid comes first in the particle order); the column sums, which scatter into rows
    any particle may share, and the anchored marks run serially after, in U's entry order."""
    n = start.size - 1
    nrows = boundary.size
    dim = vector.shape[1]
    owners = np.flatnonzero(start[1:] > start[:-1])
    kept = np.zeros(owners.size, dtype=np.int64)
    touches = np.zeros(owners.size, dtype=np.bool_)
    for t in nb.prange(owners.size):
        i = owners[t]
        count = 0
        for e in range(start[i], start[i + 1]):
            count += not dirichlet[column[e]]
        kept[t] = count
        touches[t] = count < start[i + 1] - start[i]
    first = np.zeros(owners.size + 1, dtype=np.int64)  # each owner's first entry of U
    for t in range(owners.size):
        first[t + 1] = first[t] + dim * kept[t]
    indptr = np.zeros(dim * owners.size + 1, dtype=np.int32)
    for t in range(owners.size):
        for d in range(dim):
            indptr[t * dim + d + 1] = first[t] + (d + 1) * kept[t]
    indices = np.empty(first[owners.size], dtype=np.int32)
    data = np.empty(first[owners.size])
    for t in nb.prange(owners.size):
        i = owners[t]
        fill = first[t]
        for d in range(dim):
            for e in range(start[i], start[i + 1]):
                j = column[e]
                if not dirichlet[j]:
                    indices[fill] = row_of[j]
                    data[fill] = weight * vector[e, d]
                    fill += 1
    column_square = np.zeros(nrows)
    gram_square = np.zeros(nrows)
    anchored = np.zeros(nrows, dtype=np.bool_)
    for t in range(owners.size):
        i = owners[t]
        fill = first[t]
        for d in range(dim):
            for e in range(start[i], start[i + 1]):
                if not dirichlet[column[e]]:
                    r = indices[fill]
                    column_square[r] += vector[e, d] * vector[e, d]
                    gram_square[r] += data[fill] * data[fill]
                    fill += 1
        if touches[t]:
            for e in range(start[i], start[i + 1]):
                if not dirichlet[column[e]]:
                    anchored[row_of[column[e]]] = True
    for r in range(nrows):
        if boundary[r]:
            anchored[r] = True
    return indptr, indices, data, column_square, gram_square, anchored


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
                                          "the blend with -D G", low=0.0, high=1.0),
              "blend": Param("pressure", "what the Laplacian's share acts on: 'pressure' "
                                         "(the blended matrix takes the whole source) or "
                                         "'increment' (only the pressure's change from the "
                                         "last step: a steady state is the exact projection's)",
                             kind=str, choices=("pressure", "increment"))}

    takes_images = True

    def __init__(self, **values):
        super().__init__(**values)
        self._rows = ImageGradientRows()  # G by rows with the images, once per step
        self._offset = None  # (step key, the images' part of the right-hand side)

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

    @staticmethod
    def _key(sim):
        return ImageGradientRows.key(sim)

    def _gradient_rows(self, sim):
        """G by rows for this step's positions (built once per pressure stage), with the
        boundary's image pairs appended, and the step's image rows (None without images)."""
        return self._rows.build(sim, self._pair_weight(sim))

    def matrix(self, sim, dirichlet):
        """A as a :class:`FactoredMatrix`: U = sqrt(1 - epsilon) G_f, V = epsilon A_lap, the
        Dirichlet rows' (1 - epsilon) share of the diagonal in d. Forming G^T G cost two thirds
        of the assembly and more than applying it in the two or three CG iterations a step
        takes (docs/performance.md); the hierarchy's rebuilds form it from U."""
        (start, column, vector), extra = self._gradient_rows(sim)
        rows = sim.pressure_particles
        boundary = dirichlet[rows]
        indptr, indices, data, column_square, gram_square, anchored = gram_rows_loop(
            start, column, vector, sim.pressure_row, dirichlet, boundary,
            np.sqrt(1.0 - self.stabilisation))
        size = rows.size
        gram = sp.csr_matrix((data, indices, indptr), shape=(indptr.size - 1, size))
        # U alone, for the right-hand side's products with it (U^T U x in one pass over U,
        # a particle's rows at a time: scipy's two products' sums up to the sign of a zero)
        gram_only = FactoredMatrix(gram, sp.csr_matrix((size, size)), gram_block=vector.shape[1],
                                   check_block=False)
        offset = None
        increment = self.blend == "increment" and 0.0 < self.stabilisation < 1.0
        if extra is not None and self.stabilisation < 1.0:
            # G P + g_h is affine in P: its (1 - epsilon) share, or all of it when the blend
            # acts on the increment, moves to the right-hand side
            owns = np.diff(start) > 0
            share = 1.0 / np.sqrt(1.0 - self.stabilisation) if increment else np.sqrt(
                1.0 - self.stabilisation)
            offset = -share * gram_only.gram_transposed(extra.head[owns].ravel())
        scale = float(column_square[~boundary].mean()) if (~boundary).any() else 1.0
        diagonal = np.where(boundary, (1.0 - self.stabilisation) * scale, 0.0)
        if self.stabilisation > 0.0:
            laplacian, laplacian_anchored, heads = LaplacianProjection.matrix_with_images(
                sim, dirichlet)
            if heads is not None and not increment:  # in the increment the heads cancel
                part = self.stabilisation * heads
                offset = part if offset is None else offset + part
            rest = laplacian * self.stabilisation
            if increment:
                # epsilon (L - G^T G) P^n: the blend then differs from -D G only in how fast
                # the pressure may change, and a steady pressure is the exact projection's
                last = np.where(boundary, 0.0, sim.state.ppe_pressure[rows])
                lag = rest @ last - self.stabilisation / (1.0 - self.stabilisation) * (
                    gram_only.product(last))
                offset = lag if offset is None else offset + lag
            anchored |= laplacian_anchored
        else:
            rest = sp.csr_matrix((size, size))
        if self.stabilisation >= 1.0:
            gram = gram_square = None
        # the Laplacian PPE alone, V / epsilon, is where a preconditioner is built cheaply
        surrogate_scale = (1.0 / self.stabilisation
                           if 0.0 < self.stabilisation < 1.0 else None)
        self._offset = (self._key(sim), offset)
        # a free fluid row's Laplacian pairs (within 2.1 l0, images included) are columns of
        # its own gradient row (within 2.8 l0, the same images): its U group couples them
        covered = None
        radii = sim.settings.radii
        if gram is not None and radii["laplacian"] <= radii["gradient"]:
            covered = np.zeros(size, dtype=np.bool_)
            owners = np.flatnonzero((np.diff(start) > 0) & ~dirichlet)
            covered[sim.pressure_row[owners]] = True
        return FactoredMatrix(gram, rest, diagonal, surrogate_scale=surrogate_scale,
                              covered=covered,
                              gram_diagonal=gram_square,
                              # gram_rows_loop writes a particle's D rows from one pass over
                              # the same entries: the groups hold by construction
                              gram_block=vector.shape[1] if gram is not None else 1,
                              check_block=False), anchored

    def _mirrored_share(self) -> float:
        """How much of the images' reflected velocity the divergence takes: all of it but the
        Laplacian's share epsilon of the 'pressure' blend, which sees the images' velocity
        continued evenly (u_m = u_k) as the approximate projection's interior divergence does,
        the wall's flux being in its Neumann heads: still water then solves both parts of
        the blend, where the reflected jump made the Laplacian's part 10 % too much pressure
        at the floor (docs/theory.md, "A wall of mirror images")."""
        return 1.0 - self.stabilisation if self.blend == "pressure" else 1.0

    def rhs_offset(self, sim, dirichlet):
        """What this step's matrix adds to the right-hand side: with images, their heads,
        -(1 - epsilon) G^T g_h + epsilon h_lap (g_h: the heads' part of G P; h_lap: of the
        Laplacian), or -G^T g_h with the 'increment' blend, which also adds its lag epsilon (L -
        G^T G) P^n; None when there is neither."""
        if self._offset is None or self._offset[0] != self._key(sim):
            return None
        return self._offset[1]

    def correction_gradient(self, sim, pressure):
        """G P from the rows :meth:`matrix` built this step: the very operator whose normal
        matrix the PPE solved (the gradient model's own pair loop gives the same to round-off,
        at about four times the cost: docs/performance.md), or None before this step's
        :meth:`matrix`."""
        built = self._rows.current(sim)
        if built is None:
            return None
        (start, column, vector), extra = built
        gradient = rows_product(start, column, vector,
                                np.ascontiguousarray(pressure, dtype=np.float64))
        return gradient if extra is None else gradient + extra.head

    def divergence(self, sim, velocity, target):
        """-G^T u with the walls' velocity: at the fluid particles from this step's G rows
        when :meth:`matrix` has built them (the same sums, grouped by row), at the others (the
        walls, which have no row of G) by the gradient model's pair loop."""
        self._pair_weight(sim)
        built = self._rows.current(sim)
        if built is None and sim.boundary.images(sim) is not None:
            built = self._gradient_rows(sim)  # the images exist only in the rows
        hood = sim.neighbourhood("gradient")
        if built is None:
            return sim.gradient.divergence(hood, velocity, target, sim.carries, sim.fluid)
        (start, column, vector), extra = built
        velocity = np.ascontiguousarray(velocity, dtype=np.float64)
        target = np.asarray(target, dtype=np.bool_)
        out = rows_divergence(start, column, vector, velocity, target)
        if extra is not None:
            out += np.where(target, self._mirrored_share() * extra.pairs.divergence_term(
                extra.vector, velocity), 0.0)
        rest = target & (np.diff(start) == 0)
        if rest.any():
            out[rest] = sim.gradient.divergence(hood, velocity, rest, sim.carries,
                                                sim.fluid)[rest]
            if extra is not None and extra.wall_pairs.owner.size:
                out[rest] += extra.wall_pairs.mirrored_divergence(
                    extra.wall_vector, velocity, self._mirrored_share())[rest]
        return out
