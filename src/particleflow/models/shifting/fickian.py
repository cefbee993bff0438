"""Fickian particle shifting (Lind et al. 2012), as MPS codes adapt it: each fluid particle is
moved down the gradient of the particle concentration, only along the surface where the
surface is near, and its velocity is carried to the new place by a first-order Taylor term.

Near the surface the concentration falls because the kernel's support is cut by the air, not
because the particles are sparse: grad C there would push the rows below the surface up into
it at every step (1.7e-3 l0 a step on the second row of still water at 8 mm). grad C_i reads
C_j, and C_j reads j's own neighbours, so that reach is a number-density radius plus grad C's
own from a surface particle: the band kept to tangential shifts is that wide. Its normal is the fluid's
large-scale one, the weighted sum of the offsets to every neighbour over the gradient's
radius: the normal of grad C itself would leave no tangential part at all."""

import numba as nb
import numpy as np

from ...core.interfaces import Shifting
from ...core.loops import neighbours_of, number_density
from ...core.params import Param
from ...core.specialise import specialise
from ...core.templates import along_pair, difference_dyad, the_weight, vector_pair_sum
from ..gradient.corrected import inverse_square_weight


@nb.njit(cache=True, inline="always")
def concentration_pair(concentration, i, j, r2, weight):
    """(C_i + C_j) w / |r_ij|^2: the pair term of the concentration gradient."""
    return (concentration[i] + concentration[j]) / r2 * weight


class FickianShifting(Shifting):
    """dr_i = -D_i grad C_i with C = n/n0 and grad C_i = (dim/n0) sum_j (C_i + C_j) r_ij w /
    r_ij^2 over every particle within the number-density radius (Lind et al. 2012; MPS form
    as in Duan et al. 2019). D_i = A (|u_i - u_tank(r_i)| dt)^2 by default; A l0 |u_i -
    u_tank| dt with ``scale = "speed"`` (Skillen et al. 2013); A l0^2 with ``scale =
    "fixed"``. ``operator = "pressure-gradient"`` takes grad C from the case's
    pressure-gradient model instead (its pair weight and radius). In a band of grad C's
    reach beyond the number-density radius around the surface (a particle flagged, or with
    n_i below ``surface_ratio`` n0) only the part of dr along the surface is kept (normal: the
    unit weighted sum of the offsets to the neighbours over the gradient's radius), so the
    surface neither diffuses nor draws the rows below it up; where that band comes within
    reach of a wall or plate (the contact line) nothing is shifted; |dr| is capped at
    ``largest_shift`` l0. Then u_i += (grad u)_i dr_i (difference form over the fluid
    neighbours), so the velocity field is moved, not the particles' own values."""

    name = "fickian"
    reference = ("Lind, Xu, Stansby & Rogers, J. Comput. Phys. 231 (2012) 1499-1523; "
                 "Skillen, Lind, Stansby & Rogers, Comput. Methods Appl. Mech. Engrg. 265 "
                 "(2013) 163-173; MPS: Duan, Koshizuka et al., Int. J. Numer. Meth. Fluids 89 "
                 "(2019)")
    params = {
        "scale": Param("speed-squared", "D = cfl_coefficient (|u - u_tank| dt)^2, = "
                       "speed_coefficient l0 |u - u_tank| dt (Skillen et al. 2013) or = "
                       "coefficient l0^2 (fixed, Lind et al. 2012)", kind=str,
                       choices=("speed-squared", "speed", "fixed")),
        "speed_coefficient": Param(0.1, "A of the speed scale, dimensionless", low=0.0,
                                   high=10.0),
        "cfl_coefficient": Param(16.0, "A of the speed-squared scale, dimensionless", low=0.0,
                                 high=1000.0),
        "coefficient": Param(0.01, "A of the fixed scale: shift per unit concentration "
                             "gradient, in l0^2", low=0.0, high=1.0),
        "operator": Param("kernel", "what grad C is: the pair sum with the kernel's weight over "
                          "the number-density radius (Lind et al. 2012 as MPS codes write it), "
                          "or the case's pressure-gradient model applied to C, whose pair "
                          "weight may leave the resting lattice stable in every mode", kind=str,
                          choices=("kernel", "pressure-gradient")),
        "surface_shift": Param("tangential", "what is kept of dr within the surface band: its "
                               "part along the surface, or nothing", kind=str,
                               choices=("tangential", "none")),
        "contact_line": Param("held", "no shift in the surface band within grad C's reach "
                              "beyond the number-density radius of a wall or plate particle "
                              "(held), or the band's tangential shift there too (free)",
                              kind=str, choices=("held", "free")),
        "surface_ratio": Param(0.0, "n below this times n0 counts as surface beside the free "
                               "surface model's flags (0: the flags alone; in a disordered "
                               "flow the interior's voids fall below 0.97 n0 and are what the "
                               "shift is for)", low=0.0, high=1.0),
        "largest_shift": Param(0.1, "cap on |dr|, in l0", low=0.0, low_open=True, high=1.0),
    }

    def displacement(self, sim):
        """dr for every particle (zero for non-fluid), before it is applied."""
        state, s = sim.state, sim.settings
        re = s.radii["number_density"]
        n0 = sim.n0["number_density"]
        position = state.position
        density = number_density(position, sim.neighbors, re, sim.kernel)
        concentration = density / n0
        shift = -self.diffusion(sim)[:, None] * self.concentration_gradient(sim, concentration)
        band = self.surface_band(sim, density)
        if self.surface_shift == "none":
            shift[band] = 0.0
        elif band.any():
            normal = self.surface_normal(sim)
            across = np.einsum("nd,nd->n", shift[band], normal[band])
            shift[band] -= across[:, None] * normal[band]
        if self.contact_line == "held" and band.any():
            # where the surface meets a wall or plate, the surface's normal leans towards the
            # wall standing above the water as far down as the band reaches: held there
            beside_walls = neighbours_of(position, sim.neighbors, re, sim.kernel, ~sim.fluid)
            shift[band & neighbours_of(position, sim.neighbors, self.reach(sim), sim.kernel,
                                       beside_walls)] = 0.0
        length = np.linalg.norm(shift, axis=1)
        cap = self.largest_shift * s.spacing
        too_far = length > cap
        shift[too_far] *= (cap / length[too_far])[:, None]
        shift[~sim.fluid] = 0.0
        return shift

    def concentration_gradient(self, sim, concentration):
        """grad C at the fluid particles, over every particle. With the kernel's weight a
        resting square lattice is a growing mode's equilibrium (its rows' shear); the
        pressure gradient's own weight is the one the case chose so that a lattice under
        pressure stays put, and a shift down grad C is that pressure's force with C for P
        (``quintic-pair``: every lattice mode decays, `tools/shifting_modes.py`)."""
        if self.operator == "pressure-gradient":
            return sim.gradient.apply(sim.neighbourhood("gradient"), concentration, sim.fluid,
                                      sim.all_particles)
        position = sim.state.position
        gradient = np.empty_like(position)
        specialise(vector_pair_sum, sim.kernel.weight, coefficient=concentration_pair,
                   component=along_pair)(
            position, concentration, sim.neighbors.indptr, sim.neighbors.indices, sim.fluid,
            sim.all_particles, sim.settings.radii["number_density"],
            position.shape[1] / sim.n0["number_density"], gradient)
        return gradient

    def diffusion(self, sim):
        """D_i (m^2) of dr_i = -D_i grad C_i. The fixed D moves a resting square lattice: its
        rows' shear is a growing mode of any pair repulsion (0.75 % a step at A = 0.01), so
        still water turns over in half a second. Scaled by the particle's speed relative to
        the tank, D vanishes at rest and in rigid motion and grows with the flow that
        disorders the particles (Skillen, Lind, Stansby & Rogers 2013); scaled by its square
        (the step's Courant number squared, times l0^2; A = 16 gives the fixed scale's 0.01
        l0^2 at a Courant number of 0.025, 1 m/s in the 8 mm tank), a flow twenty times
        slower gets a shift four hundred times smaller, so a gentle flow's lattice does not
        shear out under it (docs/validation.md, "Shifting at rest")."""
        state, s = sim.state, sim.settings
        if self.scale == "fixed":
            return np.full(state.count, self.coefficient * s.spacing**2)
        t = state.time + s.dt
        _, carried = sim.motion.rigid_transform(t, sim.motion.to_tank_frame(t, state.position))
        speed = np.linalg.norm(state.velocity - carried, axis=1)
        if self.scale == "speed-squared":
            return self.cfl_coefficient * (speed * s.dt) ** 2
        return self.speed_coefficient * s.spacing * s.dt * speed

    def surface_band(self, sim, density):
        """Fluid within grad C's radius of a particle within the number-density radius of a
        surface particle (flagged, or n below ``surface_ratio`` n0): where grad C sees the
        air (two number-density radii with the kernel's grad C)."""
        re, position = sim.settings.radii["number_density"], sim.state.position
        surface = sim.fluid & (sim.state.surface | (density < self.surface_ratio
                                                     * sim.n0["number_density"]))
        if not surface.any():
            return surface
        near = neighbours_of(position, sim.neighbors, re, sim.kernel, surface)
        return sim.fluid & neighbours_of(position, sim.neighbors, self.reach(sim), sim.kernel,
                                         near)

    def reach(self, sim):
        """grad C's radius (m)."""
        use = "gradient" if self.operator == "pressure-gradient" else "number_density"
        return sim.settings.radii[use]

    def surface_normal(self, sim):
        """Unit sum_j w r_ij over every neighbour within the gradient's radius (zero where the
        sum is): it points into the fluid, across the surface."""
        position = sim.state.position
        offset = np.empty_like(position)
        specialise(vector_pair_sum, sim.kernel.weight, coefficient=the_weight,
                   component=along_pair)(
            position, np.empty(0), sim.neighbors.indptr, sim.neighbors.indices, sim.fluid,
            sim.all_particles, sim.settings.radii["gradient"], 1.0, offset)
        size = np.linalg.norm(offset, axis=1)
        return np.divide(offset, size[:, None], out=np.zeros_like(offset),
                         where=size[:, None] > 0.0)

    def apply(self, sim):
        state, s = sim.state, sim.settings
        shift = self.displacement(sim)
        dim = state.position.shape[1]
        velocity_gradient = np.empty((state.count, dim * dim))
        specialise(vector_pair_sum, sim.kernel.weight, coefficient=inverse_square_weight,
                   component=difference_dyad)(
            state.position, state.velocity, sim.neighbors.indptr, sim.neighbors.indices,
            sim.fluid, sim.fluid, s.radii["gradient"], dim / sim.n0["gradient"],
            velocity_gradient)
        state.velocity += np.einsum("nab,nb->na", velocity_gradient.reshape(-1, dim, dim), shift)
        state.position += shift
