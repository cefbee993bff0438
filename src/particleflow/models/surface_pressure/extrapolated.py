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
        owner = np.repeat(np.arange(state.count), np.diff(indptr))
        offset = position[cols] - position[owner]
        distance = np.sqrt((offset * offset).sum(axis=1))
        along = offset * (np.where(dirichlet[cols], 0.0, weights)
                          / np.maximum(distance, 1e-300))[:, None]
        # summed per axis in pair order, as np.add.at sums (six times its speed)
        inward = np.stack([np.bincount(owner, weights=along[:, d], minlength=state.count)
                           for d in range(position.shape[1])], axis=1)
        length = np.sqrt((inward * inward).sum(axis=1))
        inward /= np.where(length > 0.0, length, 1.0)[:, None]
        zeta_s = self.surface_distance * s.spacing
        zeta = zeta_s + np.einsum("ed,ed->e", offset, inward[owner])
        taper = np.clip((zeta - 2.0 * zeta_s) / (0.5 * s.spacing), 0.0, 1.0)
        beneath = sim.fluid[cols] & ~surface[cols] & ~dirichlet[cols] & (zeta > 0.0)
        use = beneath & (taper > 0.0)
        least = 0.5 * np.bincount(owner, weights=np.where(beneath, weights, 0.0),
                                  minlength=state.count)
        weights = np.where(use, weights * taper, 0.0)
        total = np.bincount(owner, weights=weights, minlength=state.count)
        norm = np.maximum(total, least)
        share = weights * zeta_s / np.where(use, zeta, 1.0) / np.where(norm > 0.0, norm,
                                                                        1.0)[owner]
        keep = np.flatnonzero(~surface[rows] & ~dirichlet[rows])
        pairs = np.flatnonzero(use)
        row_of = sim.pressure_row
        return sp.csr_matrix(
            (np.concatenate([np.ones(keep.size), share[pairs]]),
             (np.concatenate([keep, row_of[owner[pairs]]]),
              np.concatenate([keep, row_of[cols[pairs]]]))),
            shape=(rows.size, rows.size))
