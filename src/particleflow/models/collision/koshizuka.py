"""Inelastic collision of too-close pairs (Koshizuka et al. 1998; as in MPS-Basic)."""

import numba as nb
import numpy as np

from ...core.interfaces import Collision
from ...core.params import Param
from ...core.state import FLUID
from ...core.loops import squared_distance


@nb.njit(cache=True, parallel=True)
def collision_loop(position, velocity, kind, indptr, indices, distance, wall_distance, restitution,
                   dt):
    n, dim = position.shape
    fluid2 = distance * distance
    wall2 = wall_distance * wall_distance
    new_velocity = velocity.copy()
    for i in nb.prange(n):
        if kind[i] != FLUID:
            continue
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            r2 = squared_distance(position, i, j)
            limit2 = fluid2 if kind[j] == FLUID else wall2
            if r2 >= limit2 or r2 == 0.0:
                continue
            r = np.sqrt(r2)
            approach = 0.0
            for d in range(dim):
                approach += (velocity[i, d] - velocity[j, d]) * (position[j, d] - position[i, d]) / r
            if approach <= 0.0:
                continue
            # equal masses share the impulse; a wall does not move, so i takes all of it
            share = 0.5 if kind[j] == FLUID else 1.0
            impulse = (1.0 + restitution) * share * approach
            for d in range(dim):
                new_velocity[i, d] -= impulse * (position[j, d] - position[i, d]) / r
    for i in nb.prange(n):
        if kind[i] != FLUID:
            continue
        for d in range(dim):
            position[i, d] += dt * (new_velocity[i, d] - velocity[i, d])
            velocity[i, d] = new_velocity[i, d]


class KoshizukaCollision(Collision):
    """Pairs closer than ``distance_ratio`` l0 that approach each other lose the approach speed
    (restitution e): fluid pairs share the impulse, a wall takes none.

    Fluid-wall pairs use the larger ``wall_distance_ratio`` (default 0.8): a free-surface
    particle at a wall has P = 0 and the wall particles near the surface are Dirichlet too, so
    no pressure holds it back, and at 0.5 l0 it slipped into the floor in a dam break (measured:
    at t = 0.40 s with l0 = a/10). No point of the wall region lies farther than l0/sqrt(2) from
    a wall or dummy particle, so 0.8 l0 catches a particle anywhere in it; at 0.6 l0 one still
    slid down between two floor particles (t = 0.45 s). Still water never comes that close:
    its run is the same to the last bit at 0.6 and 0.8.
    """

    name = "koshizuka"
    reference = "Koshizuka, Nobe & Oka 1998; Lee et al. 2011"
    params = {
        "distance_ratio": Param(0.5, "pairs closer than this times l0 collide", low=0.0,
                                low_open=True, high=1.0),
        "wall_distance_ratio": Param(0.8, "fluid-wall pairs closer than this times l0 collide",
                                     low=0.0, low_open=True, high=1.0),
        "restitution": Param(0.2, "coefficient of restitution", low=0.0, high=1.0),
    }

    def apply(self, position, velocity, kind, neighbors, dt, spacing):
        collision_loop(position, velocity, kind, neighbors.indptr, neighbors.indices,
                       self.distance_ratio * spacing, self.wall_distance_ratio * spacing,
                       self.restitution, dt)
