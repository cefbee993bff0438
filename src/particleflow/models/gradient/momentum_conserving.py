"""Momentum-conserving pressure gradient (Tanaka & Masunaga 2010; paper eq. 4)."""

import numba as nb
import numpy as np

from ...core.interfaces import Gradient
from ...core.lattice import reference_number_density
from ...core.loops import squared_distance
from ...core.params import Param
from ...core.specialise import specialise
from ...core.templates import along_pair, scalar_pair_sum, vector_pair_sum
from ..divergence.mps import divergence_term
from .renormalisation import (packed_pressure_sum, renormalisation, renormalised_divergence_term,
                              renormalised_pair, renormalised_pressure_pair, smoothed)


@nb.njit(cache=True, inline="always")
def pair_sum_coefficient(pressure, i, j, r2, weight):
    """(P_j + P_i) w / |r_ij|^2: eq. 4's coefficient of r_ij."""
    return (pressure[j] + pressure[i]) / r2 * weight


@nb.njit(parallel=True)  # cached through core.specialise
def gradient_rows_loop(position, field, indptr, indices, target, carries, room, re, scale, w,
                       component):
    """Eq. 4's matrix G by rows: for target particle i, entries (column, vector) start at
    ``start[i]``: first (i, sum_j g_ij), then (j, g_ij) for every carrying neighbour within re,
    g_ij = scale w(r_ij) component(r_ij) / r_ij^2 (the coefficient of P_j in <grad P>_i;
    ``component`` is r_ij itself or, renormalised, M_ij r_ij, reading ``field``); then
    ``room[i]`` entries left for the caller (column unset, vector zero; ``room`` empty:
    none)."""
    n, dim = position.shape
    re2 = re * re
    count = np.zeros(n + 1, dtype=np.int64)
    # the targets (the fluid) come first in the particle order: a loop over all particles
    # gave the first thread the fluid and the second the fluid's rest and the walls
    targets = np.flatnonzero(target)
    for t in nb.prange(targets.size):
        i = targets[t]
        c = 1
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if carries[j] and squared_distance(position, i, j) < re2:
                c += 1
        count[i + 1] = c + room[i] if room.size else c
    start = np.cumsum(count)
    column = np.empty(start[n], dtype=np.int64)
    vector = np.zeros((start[n], dim))
    for t in nb.prange(targets.size):
        i = targets[t]
        slot = start[i]
        column[slot] = i
        diagonal = slot
        slot += 1
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not carries[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            c = scale / r2 * w(np.sqrt(r2), re)
            column[slot] = j
            for d in range(dim):
                value = c * component(position, field, i, j, d)
                vector[slot, d] = value
                vector[diagonal, d] += value
            slot += 1
    return start, column, vector


@nb.njit(parallel=True, cache=True)
def rows_product(start, column, vector, field):
    """G applied to ``field`` from G by rows (:func:`gradient_rows_loop`'s arrays): out[i] =
    sum over i's entries of vector * field[column], zero for particles without a row."""
    n = start.size - 1
    out = np.zeros((n, vector.shape[1]))
    rows = np.flatnonzero(start[1:] > start[:-1])  # balanced (the fluid is first)
    for t in nb.prange(rows.size):
        i = rows[t]
        for e in range(start[i], start[i + 1]):
            value = field[column[e]]
            for d in range(vector.shape[1]):
                out[i, d] += vector[e, d] * value
    return out


@nb.njit(parallel=True, cache=True)
def rows_divergence(start, column, vector, velocity, target):
    """Minus G's transpose as the MPS divergence, from G by rows, at the ``target`` particles
    that have a row: sum over i's neighbour entries of vector . u[column], less its own entry
    (the sum of the others) . u_i; zero elsewhere (the particles without a row are left to
    the pair loop)."""
    n = start.size - 1
    out = np.zeros(n)
    rows = np.flatnonzero(target & (start[1:] > start[:-1]))  # balanced (the fluid is first)
    for t in nb.prange(rows.size):
        i = rows[t]
        own = start[i]
        total = 0.0
        for d in range(vector.shape[1]):
            total -= vector[own, d] * velocity[i, d]
        for e in range(own + 1, start[i + 1]):
            j = column[e]
            for d in range(vector.shape[1]):
                total += vector[e, d] * velocity[j, d]
        out[i] = total
    return out


_NO_FIELD = np.zeros((0, 0))
_NO_ROOM = np.zeros(0, dtype=np.int64)


class MomentumConservingGradient(Gradient):
    """Pairwise antisymmetric, so sum_i <grad P>_i = 0 and pair forces are repulsive.

    ``correction = "symmetric"`` renormalises each pair, r_ij -> M_ij r_ij with a symmetric
    pair matrix built from both particles' inverse moment matrices (models/gradient/
    renormalisation.py): exact for linear fields on a strained or stirred arrangement and still
    antisymmetric, so minus its transpose stays a divergence and the exact projection exact."""

    name = "momentum-conserving"
    reference = "Tanaka & Masunaga, J. Comput. Phys. 229 (2010) 4279-4290; paper eq. 4"
    params = {"correction": Param("none", "renormalise each pair with the particles' inverse "
                                  "moment matrices (symmetric) or not (none, eq. 4 as written)",
                                  kind=str, choices=("none", "symmetric")),
              "relaxation_time": Param(0.5, "time in which a particle's renormalisation "
                                       "follows its neighbourhood (0: at once, and 0.05 s, "
                                       "made still water unstable)", low=0.0, unit="s"),
              "smoothing": Param(0, "passes of a neighbourhood mean over the correction "
                                 "before it is relaxed (each reaches one gradient radius "
                                 "further)", kind=int, low=0)}

    def renormalisation(self, hood, corrected, carries):
        """The packed pair renormalisation (the step's, where the neighbourhood carries it;
        else made from the positions for the ``corrected`` particles), or None."""
        if self.correction == "none":
            return None
        if hood.renormalisation is not None:
            return hood.renormalisation
        return renormalisation(hood, self.pair_weight(hood.kernel), corrected, carries)

    def prepare_step(self, sim) -> None:
        """The step's renormalisation: the previous one moved towards the positions' own by
        dt / relaxation_time (a particle's correction follows its neighbourhood in a time
        the lattice's own oscillations, a few steps long, do not see: corrected at once, the
        pair force no longer stiffens as two particles close in, and still water at 8 mm
        grew unstable from its bottom corners within 0.3 s; docs/validation.md)."""
        if self.correction == "none":
            return
        state = sim.state
        hood = sim.neighbourhood("gradient")
        weight = self.pair_weight(hood.kernel)
        target = renormalisation(hood, weight, sim.fluid, sim.carries)
        if self.smoothing > 0:
            target = smoothed(hood, weight, target, sim.fluid, self.smoothing)
        share = 1.0 if self.relaxation_time <= 0.0 else min(
            sim.settings.dt / self.relaxation_time, 1.0)
        state.renormalisation = state.renormalisation + share * (target - state.renormalisation)

    def pair_weight(self, kernel):
        """The compiled w(r, re) of eq. 4: the simulation's kernel, as the paper writes it."""
        return kernel.weight

    def matrix_rows(self, hood, target, carries, room=None):
        """Eq. 4 as a matrix, by rows: ``(start, column, vector)``, the entries of target i
        from ``start[i]``, first its own (the P_i of the pair sum), then one per carrying
        neighbour within re (see :func:`gradient_rows_loop`), then ``room[i]`` more for the
        caller to fill (an int array by particle; None: none)."""
        packed = self.renormalisation(hood, target, carries)
        component = along_pair if packed is None else renormalised_pair
        room = _NO_ROOM if room is None else np.ascontiguousarray(room, dtype=np.int64)
        return specialise(gradient_rows_loop, self.pair_weight(hood.kernel),
                          component=component)(
            hood.position, _NO_FIELD if packed is None else packed, hood.neighbors.indptr,
            hood.neighbors.indices, target, carries, room, hood.re, hood.dimensions / hood.n0)

    def matrix(self, hood, target, carries):
        """Eq. 4 as a sparse (N D, N) matrix: row i D + d is <d P/d x_d> at particle i."""
        import scipy.sparse as sp

        start, column, vector = self.matrix_rows(hood, target, carries)
        n, dim = hood.position.shape
        owner = np.repeat(np.arange(n), np.diff(start))
        rows = (owner[:, None] * dim + np.arange(dim)).ravel()
        return sp.csr_matrix((vector.ravel(), (rows, np.repeat(column, dim))),
                             shape=(n * dim, n))

    def apply(self, hood, field, target, carries):
        """<grad P>_i = D/n0 sum_j (P_j + P_i) r_ij / |r_ij|^2 w(|r_ij|)  (eq. 4), with M_ij r_ij
        for r_ij where renormalised."""
        out = np.empty_like(hood.position)
        packed = self.renormalisation(hood, target, carries)
        if packed is not None:
            field = np.column_stack([field, packed])
            coefficient, component = packed_pressure_sum, renormalised_pressure_pair
        else:
            coefficient, component = pair_sum_coefficient, along_pair
        return specialise(vector_pair_sum, self.pair_weight(hood.kernel),
                          coefficient=coefficient, component=component)(
            hood.position, field, hood.neighbors.indptr, hood.neighbors.indices, target,
            carries, hood.re, hood.dimensions / hood.n0, out)

    def divergence(self, hood, velocity, target, carries, rows):
        """Minus the transpose of this gradient (the gradient's rows being the particles
        ``rows``) applied to ``velocity`` at the ``target`` particles:
        D/n0 sum_j (u_j - u_i) . r_ij / |r_ij|^2 w over the carrying neighbours, with M_ij r_ij
        for r_ij where renormalised (the MPS divergence form, weighed like the gradient)."""
        out = np.empty(hood.position.shape[0])
        packed = self.renormalisation(hood, rows, carries)
        if packed is None:
            term, field = divergence_term, velocity
        else:
            term, field = renormalised_divergence_term, np.column_stack([velocity, packed])
        return specialise(scalar_pair_sum, self.pair_weight(hood.kernel), term=term)(
            hood.position, field, hood.neighbors.indptr, hood.neighbors.indices, target,
            carries, hood.re, hood.dimensions / hood.n0, out)


def weight_on_arrays(weight):
    """A compiled pair weight w(r, re) as a function of arrays of distances, for lattice sums
    (n0, the lattice's stiffness)."""
    def on_arrays(r, re):
        return np.vectorize(weight, otypes=[np.float64])(np.asarray(r, dtype=np.float64),
                                                         float(re))
    return on_arrays


class OwnWeightGradient(MomentumConservingGradient):
    """Eq. 4's pair form with a pair weight of its own (``own_weight``, a compiled w(r, re))
    instead of the kernel's. n0 is taken with the same weight, so the operator stays exact for
    linear fields on the regular lattice; the number density, the free-surface test and the
    Laplacian keep the simulation's kernel."""

    own_weight = None  # a subclass's staticmethod(w)

    def reference_density(self, kernel, dimensions, spacing, re):
        return reference_number_density(weight_on_arrays(self.own_weight), dimensions, spacing,
                                        re)

    def pair_weight(self, kernel):
        return self.own_weight
