"""Dynamic stabilisation (after Tsuruta, Khayyer & Gotoh 2013): pairs that come closer than a
set distance are pushed apart, pairwise and momentum-conserving, by the velocity that restores
that distance in one step."""

import numba as nb
import numpy as np

from ...core.interfaces import Collision
from ...core.params import Param
from ...core.specialise import specialise
from ...core.state import FLUID
from ...core.templates import approach_update


@nb.njit(cache=True, inline="always")
def restoring_speed(approach, r, limit, share, parameter, dt):
    """share (d - r)/dt: the pair velocity that restores the distance d in one step."""
    return share * (limit - r) / dt


class DynamicStabilisation(Collision):
    """Every approaching pair closer than ``distance_ratio`` l0 gets the pair velocity
    (d - r_ij)/dt along r_ij that would restore the distance d in one step, shared equally by
    two fluid particles (so momentum is conserved) and taken wholly by the fluid particle at a
    wall. Tsuruta et al. write it as a pressure-gradient term of a pair pressure sized to do
    this; applied here in the collision stage, before the pressure (the PPE then sees it), not
    after it as they do. Separating pairs are left alone, so it adds no energy to them."""

    name = "dynamic-stabilisation"
    reference = "Tsuruta, Khayyer & Gotoh, Comput. Fluids 82 (2013) 158-164 (DS)"
    params = {"distance_ratio": Param(0.9, "pairs closer than this times l0 are pushed apart",
                                      low=0.0, low_open=True, high=1.0)}

    def apply(self, inputs):
        distance = self.distance_ratio * inputs.spacing
        specialise(approach_update, speed=restoring_speed)(
            inputs.position, inputs.velocity, inputs.kind == FLUID,
            np.full(inputs.kind.size, distance), inputs.neighbors.indptr,
            inputs.neighbors.indices, distance, 0.0, inputs.dt)
