"""The free surface half a spacing beyond the surface particles: their pressure extrapolated
from the fluid beneath, linearly to p = 0 at the surface."""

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

        P_s = sum_j w_sj (zeta_s / zeta_j) P_j / sum_j w_sj       (j: no surface, not P = 0)

    a weight of at most 1/2 per neighbour, so the surface never amplifies the pressure beneath
    it. A surface particle with no such neighbour (spray) keeps P = 0.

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
        owner = np.repeat(np.arange(state.count), np.diff(indptr))
        offset = position[cols] - position[owner]
        distance = np.sqrt((offset * offset).sum(axis=1))
        inward = np.zeros_like(position)
        np.add.at(inward, owner, offset * (np.where(dirichlet[cols], 0.0, weights)
                                           / np.maximum(distance, 1e-300))[:, None])
        length = np.sqrt((inward * inward).sum(axis=1))
        inward /= np.where(length > 0.0, length, 1.0)[:, None]
        zeta_s = self.surface_distance * s.spacing
        zeta = zeta_s + np.einsum("ed,ed->e", offset, inward[owner])
        use = sim.fluid[cols] & ~surface[cols] & ~dirichlet[cols] & (zeta >= 2.0 * zeta_s) \
            & (zeta > 0.0)
        weights = np.where(use, weights, 0.0)
        total = np.bincount(owner, weights=weights, minlength=state.count)
        share = weights * zeta_s / np.where(use, zeta, 1.0) / np.where(total > 0.0, total,
                                                                        1.0)[owner]
        keep = np.flatnonzero(~surface[rows] & ~dirichlet[rows])
        pairs = np.flatnonzero(use)
        row_of = sim.pressure_row
        return sp.csr_matrix(
            (np.concatenate([np.ones(keep.size), share[pairs]]),
             (np.concatenate([keep, row_of[owner[pairs]]]),
              np.concatenate([keep, row_of[cols[pairs]]]))),
            shape=(rows.size, rows.size))
