"""The free surface half a spacing beyond the surface particles: their pressure extrapolated
from the fluid beneath, linearly to p = 0 at the surface."""

import numba as nb
import numpy as np
import scipy.sparse as sp

from ...core.interfaces import SurfacePressure
from ...core.params import Param
from ...core.specialise import specialise
from ...core.templates import weight_rows


class ExtrapolatedSurfacePressure(SurfacePressure):
    """A particle stands for a cell of size l0, so the free surface lies about l0/2 beyond the
    centre of a surface particle s, where p = 0 (not at the centre, as with ``zero``). Along
    the inward normal n (minus the vector F of eq. 8 over the fluid and the wet walls,
    normalised; dry walls above the water would tilt it at the walls) the depth below the surface
    is zeta_s = d l0 for s (d: ``surface_distance``) and zeta_j = zeta_s + (r_j - r_s) . n for
    a fluid neighbour j; with p linear in the depth, each neighbour at least twice as deep as s
    gives P_s = P_j zeta_s / zeta_j, and s takes their average weighed by the kernel:

        P_s = sum_j w_sj phi_j (zeta_s / zeta_j) P_j / max(sum_j w_sj phi_j, W_s / 2)
                                                                 (j: no surface, not P = 0)

    a weight of at most 1/2 per neighbour, so the surface never amplifies the pressure beneath
    it. A surface particle with no such neighbour (spray) keeps P = 0. The taper phi_j rises
    from 0 at twice s's depth to 1 half a spacing deeper (the row beneath a flat surface, at
    l0 + l0/2, has phi = 1), and W_s = sum_j w_sj over all of s's fluid neighbours deeper than
    s (no surface, not P = 0), whatever their depth: so P_s follows its neighbours
    continuously as they come and go, and a particle with few deep neighbours among shallow
    ones takes a share of their pressure, not all of it. Taking a
    neighbour in at full weight the moment it passed twice the depth made a wall particle at
    the waterline jump from 0 to 117 Pa in one step of still water at 8 mm, and the whole field
    with it (4.5 Pa at P1, 190 mm below; the single-step spikes of the linear-forcing runs);
    with the taper the largest step-to-step change of P1 there is 0.03 Pa. (A floor of half a
    flat surface's weight instead of W_s / 2 made the corner particles of the top row, which
    have wall beneath them on one side, jump by 335 Pa as they turned surface and back.)

    Why: the pair gradient of eq. 4 holds a lattice of still water in equilibrium under the
    hydrostatic field only if every particle carries the pressure at its own centre; with P = 0
    on the surface row that row is pulled down and the row beneath pushed up at a quarter of g
    each (docs/theory.md, "The free-surface pressure"), the two rows close up, the top row loses
    its surface flag and still water never settles."""

    name = "extrapolated"
    reference = ("free surface l0/2 beyond the particles (cf. the ghost-fluid Dirichlet "
                 "condition, Gibou et al., J. Comput. Phys. 176 (2002) 205); docs/theory.md")
    params = {"surface_distance": Param(0.5, "distance from a surface particle's centre to the "
                                             "free surface, in l0", low=0.0, high=2.0)}

    def extrapolation(self, sim, surface, dirichlet):
        state, s = sim.state, sim.settings
        position = state.position
        rows = sim.pressure_particles
        indptr, cols, weights = specialise(weight_rows, sim.kernel.weight)(
            position, sim.neighbors.indptr, sim.neighbors.indices, surface, sim.carries,
            s.radii["number_density"])
        zeta_s = self.surface_distance * s.spacing
        indptr, cols, data, canonical = _extrapolation_rows(
            position, indptr, cols, weights, surface, dirichlet, sim.fluid, rows,
            sim.pressure_row, zeta_s, s.spacing)
        matrix = sp.csr_matrix((data, cols, indptr), shape=(rows.size, rows.size))
        if not canonical:  # neighbour lists out of index order: as a COO's conversion sorts
            matrix.sort_indices()
        return matrix


@nb.njit(cache=True)
def _extrapolation_rows(position, pair_indptr, pair_cols, weights, surface, dirichlet, fluid,
                        rows, row_of, zeta_s, spacing):
    """The CSR rows (over the PPE's rows) of the extrapolation: 1 on the diagonal of a row
    neither surface nor Dirichlet, P_s's shares of its neighbours beneath on a surface row,
    nothing on a Dirichlet row. ``pair_*``, ``weights``: the surface particles' kernel weights
    to their pressure-carrying neighbours (particles by particles). Each sum runs over a
    particle's pairs in their order, as the array version's bincount did, so the bits are
    those of that version. Returns ``(indptr, columns, data, canonical)``, canonical when every
    row's columns increase."""
    count, dim = position.shape[0], position.shape[1]
    use = np.zeros(pair_cols.size, dtype=np.bool_)
    share = np.zeros(pair_cols.size)
    inward = np.zeros(dim)
    offset = np.zeros(dim)
    for s in range(count):
        if pair_indptr[s] == pair_indptr[s + 1]:
            continue
        inward[:] = 0.0
        for k in range(pair_indptr[s], pair_indptr[s + 1]):
            j = pair_cols[k]
            distance = 0.0
            for d in range(dim):
                offset[d] = position[j, d] - position[s, d]
                distance += offset[d] * offset[d]
            along = (0.0 if dirichlet[j] else weights[k]) / max(np.sqrt(distance), 1e-300)
            for d in range(dim):
                inward[d] += offset[d] * along
        length = 0.0
        for d in range(dim):
            length += inward[d] * inward[d]
        length = np.sqrt(length)
        for d in range(dim):
            inward[d] /= length if length > 0.0 else 1.0
        least = 0.0
        total = 0.0
        for k in range(pair_indptr[s], pair_indptr[s + 1]):
            j = pair_cols[k]
            depth = 0.0
            for d in range(dim):
                depth += (position[j, d] - position[s, d]) * inward[d]
            zeta = zeta_s + depth
            taper = min(max((zeta - 2.0 * zeta_s) / (0.5 * spacing), 0.0), 1.0)
            beneath = fluid[j] and not surface[j] and not dirichlet[j] and zeta > 0.0
            use[k] = beneath and taper > 0.0
            if beneath:
                least += weights[k]
            if use[k]:
                share[k] = weights[k] * taper
                total += share[k]
                share[k] = share[k] * zeta_s / zeta
        norm = max(total, 0.5 * least)
        for k in range(pair_indptr[s], pair_indptr[s + 1]):
            if use[k]:
                share[k] /= norm if norm > 0.0 else 1.0
    indptr = np.zeros(rows.size + 1, dtype=np.int64)
    for r in range(rows.size):
        p = rows[r]
        size = 0
        if not surface[p] and not dirichlet[p]:
            size = 1
        elif surface[p]:
            for k in range(pair_indptr[p], pair_indptr[p + 1]):
                size += use[k]
        indptr[r + 1] = indptr[r] + size
    cols = np.empty(indptr[rows.size], dtype=np.int64)
    data = np.empty(indptr[rows.size])
    canonical = True
    for r in range(rows.size):
        p = rows[r]
        slot = indptr[r]
        if not surface[p] and not dirichlet[p]:
            cols[slot] = r
            data[slot] = 1.0
        elif surface[p]:
            for k in range(pair_indptr[p], pair_indptr[p + 1]):
                if use[k]:
                    cols[slot] = row_of[pair_cols[k]]
                    data[slot] = share[k]
                    if slot > indptr[r] and cols[slot] <= cols[slot - 1]:
                        canonical = False
                    slot += 1
    return indptr, cols, data, canonical
