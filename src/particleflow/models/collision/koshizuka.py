"""Inelastic collision of too-close pairs (Koshizuka et al. 1998; as in MPS-Basic)."""

import numba as nb

from ...core.interfaces import Collision
from ...core.params import Param
from ...core.specialise import specialise
from ...core.state import FLUID
from ...core.templates import approach_update


@nb.njit(cache=True, inline="always")
def inelastic_speed(approach, r, limit, share, restitution, dt):
    """(1 + e) share approach: the pair's approach speed taken out, e of it given back."""
    return (1.0 + restitution) * share * approach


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

    def apply(self, inputs):
        fluid_distance = self.distance_ratio * inputs.spacing
        wall_distance = self.wall_distance_ratio * inputs.spacing
        # the shortest kept lists that hold every pair this close (the same pairs in the same
        # order: core/neighbors.py, Neighbors.within)
        neighbors = inputs.neighbors.within(max(fluid_distance, wall_distance), inputs.position)
        specialise(approach_update, speed=inelastic_speed)(
            inputs.position, inputs.velocity, inputs.kind == FLUID, neighbors.indptr,
            neighbors.indices, fluid_distance, wall_distance, self.restitution, inputs.dt)
