"""Wall particles whose pressure is extrapolated from the fluid, hydrostatically (Adami, Hu &
Adams 2012), instead of solved for as PPE unknowns."""

import numpy as np
import scipy.sparse as sp

from ...core.params import Param
from ...core.specialise import specialise
from ...core.templates import weight_rows
from .wall_dummy import WallDummyBoundary


class ExtrapolatedWallBoundary(WallDummyBoundary):
    """The same wall and dummy layers as ``wall-dummy``; a wet wall particle w takes

        P_w = sum_f w_wf [P_f + rho (g - a_w) . (r_w - r_f)] / sum_f w_wf

    over its fluid neighbours f within the gradient's radius (a_w: the wall's acceleration),
    the momentum equation of a fluid at rest relative to the wall, integrated from each
    neighbour to the wall. So the wall reads the pressure the fluid next to it has, plus the
    head between them, with no equation of its own: in wall-dummy the wall rows are PPE rows of
    their own, and next to the free surface they came out up to 20 % above the adjacent fluid.

    In the PPE, P over the carriers is T P_fluid + h (T: identity on fluid rows, the weights
    above on wall rows; h: the head term), and the system solved is T^T A T P_fluid = T^T (b -
    A h): the Galerkin reduction keeps A symmetric positive definite, and with the exact
    projection (A = G^T G) it is exactly the least-squares projection over the pressures this
    wall allows. Dry walls keep P = 0: by default (``dry_test = "no-fluid"``) those with no fluid
    within the reach of their pressure, where their weight in every fluid equation is zero,
    so a wall particle turns wet or dry without a jump in the PPE (``"number-density"``:
    n < ``dry_ratio`` n0, Koshizuka's test)."""

    name = "extrapolated"
    reference = ("Adami, Hu & Adams, J. Comput. Phys. 231 (2012) 7057 (generalised wall "
                 "boundary condition); wall layers as Koshizuka, Nobe & Oka 1998")
    # its walls take the fluid's pressure already: no waterline of surface-extrapolated walls
    params = {"dry_test": Param("no-fluid", "which wall particles take P = 0: 'no-fluid' (no "
                                            "fluid within the reach of their pressure) or "
                                            "'number-density' (n below dry_ratio n0)",
                                kind=str, choices=("no-fluid", "number-density")),
              "dry_ratio": WallDummyBoundary.params["dry_ratio"],
              "acceleration_step": Param(1e-4, "s: half-width of the central difference that "
                                               "gives the walls' acceleration", low=0.0,
                                         low_open=True)}

    def pressure_extrapolation(self, sim, dirichlet):
        """(T, h) over the pressure rows: T (rows x rows, CSR) maps the fluid rows' pressures
        to every row's, h adds the walls' head (Pa)."""
        state, s = sim.state, sim.settings
        rows = sim.pressure_particles
        wall = sim.carries & ~sim.fluid & ~dirichlet
        indptr, cols, weights = specialise(weight_rows, sim.kernel.weight)(
            state.position, sim.neighbors.indptr, sim.neighbors.indices, wall, sim.fluid,
            s.radii["gradient"])
        owner = np.repeat(np.arange(state.count), np.diff(indptr))
        total = np.bincount(owner, weights=weights, minlength=state.count)
        share = weights / np.where(total > 0.0, total, 1.0)[owner]
        acceleration = self._wall_acceleration(sim, np.flatnonzero(wall))
        load = np.zeros((state.count, state.position.shape[1]))
        load[wall] = s.density * (s.gravity - acceleration)
        head = np.einsum("ed,ed->e", load[owner], state.position[owner] - state.position[cols])
        h = np.bincount(owner, weights=share * head, minlength=state.count)[rows]
        # the Dirichlet fluid (P = 0) weighs in the average but is no unknown
        keep = ~dirichlet[cols]
        row_of = sim.pressure_row
        fluid_rows = np.flatnonzero(sim.fluid[rows])
        T = sp.csr_matrix(
            (np.concatenate([np.ones(fluid_rows.size), share[keep]]),
             (np.concatenate([fluid_rows, row_of[owner[keep]]]),
              np.concatenate([fluid_rows, row_of[cols[keep]]]))),
            shape=(rows.size, rows.size))
        return T, h

    def _wall_acceleration(self, sim, walls):
        """a at the step's new time by a central difference of the prescribed velocity."""
        return sim.motion.acceleration(sim.state.time + sim.settings.dt,
                                       sim.state.reference_position[walls],
                                       self.acceleration_step)
