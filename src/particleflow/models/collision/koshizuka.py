"""Inelastic collision of too-close pairs (Koshizuka et al. 1998; as in MPS-Basic)."""

import numba as nb
import numpy as np

from ...core.interfaces import Collision
from ...core.params import Param
from ...core.specialise import specialise
from ...core.state import FLUID
from ...core.templates import approach_update


@nb.njit(cache=True, inline="always")
def inelastic_speed(approach, r, limit, share, restitution, dt):
    """(1 + e) share approach: the pair's approach speed taken out, e of it given back."""
    return (1.0 + restitution) * share * approach


@nb.njit(cache=True, inline="always")
def _distance2(position, i, j):
    total = 0.0
    for d in range(position.shape[1]):
        total += (position[j, d] - position[i, d]) ** 2
    return total


@nb.njit(cache=True, parallel=True)
def wall_surface_collision(position, velocity, fluid, wall_reach, indptr, indices,
                           normal_radius, restitution, dt):
    """Each fluid particle i within ``wall_reach[i]`` of a wall particle (0: none), moving
    towards the wall:
    its velocity relative to the wall along the wall's normal reversed with ``restitution``,
    once. The normal is that of the wall particles round it, sum_j w_j (r_j - r_i) / r_ij over
    the non-fluid j within ``normal_radius`` (w_j = 1 - r_ij / normal_radius), and the wall's
    velocity their w-weighted mean: on a flat wall the rows' pair directions cancel along it,
    so a particle moving along the wall does not collide with the wall particle it passes. Reads
    the velocities from before the update; positions move by dt times the change."""
    n, dim = position.shape
    new_velocity = velocity.copy()
    moving = np.flatnonzero(wall_reach > 0.0)
    reach2 = normal_radius * normal_radius
    for t in nb.prange(moving.size):
        i = moving[t]
        limit2 = wall_reach[i] * wall_reach[i]
        close = False
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not fluid[j] and 0.0 < _distance2(position, i, j) < limit2:
                close = True
                break
        if not close:  # most particles: no wall in reach, nothing allocated
            continue
        normal = np.zeros(dim)
        wall_velocity = np.zeros(dim)
        weight = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if fluid[j]:
                continue
            r2 = _distance2(position, i, j)
            if r2 >= reach2 or r2 == 0.0:
                continue
            r = np.sqrt(r2)
            w = 1.0 - r / normal_radius
            weight += w
            for d in range(dim):
                normal[d] += w * (position[j, d] - position[i, d]) / r
                wall_velocity[d] += w * velocity[j, d]
        length = 0.0
        for d in range(dim):
            length += normal[d] ** 2
        length = np.sqrt(length)
        if length == 0.0:
            continue
        approach = 0.0
        for d in range(dim):
            approach += (velocity[i, d] - wall_velocity[d] / weight) * normal[d] / length
        if approach <= 0.0:
            continue
        for d in range(dim):
            new_velocity[i, d] -= (1.0 + restitution) * approach * normal[d] / length
    for t in nb.prange(moving.size):
        i = moving[t]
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

    ``wall_normal`` says along what a fluid-wall pair collides. ``"pair"`` (the default, as
    above): along each pair's own direction, so a particle rising along a wall at 0.8 m/s that
    passes 0.2 l0 below a wall particle 0.79 l0 away "approaches" it at 0.3 m/s and is kicked
    off the wall by 0.34 m/s in one step, a divergence the next solve answers with suction at
    it and a dip of the whole field, then a rebound (a single-step P3 strike of +1 kPa at 8 mm,
    docs/validation.md, "P3's single-step strikes"). ``"surface"``: once per particle, along the
    normal of the wall particles within ``normal_ratio`` l0 and against their mean velocity
    (:func:`wall_surface_collision`), so that moving along a wall is no collision.

    ``wall_colliders`` says which fluid particles collide with walls. ``"all"`` (the model's
    default; the paper preset's).
    ``"free-surface"``: only those on the free surface at the step before. The collision was
    added for them: at P = 0 nothing but the collision holds them off a wall. A particle below
    the surface is pushed off by the pressure, which its approach raises in this step's solve.
    Kicking it as well takes out that approach before the solve, and its rebound is an
    expansion the solve answers with suction, clamped to zero. Its pressure and its
    neighbours' drop for one step, then rebound (docs/validation.md, "What the narrow plate's
    P2 steps are"). Fluid pairs collide either way. Not the default: at coarse spacings the
    pressure does not always stop a particle below the surface, and water went through a
    wall's corner (docs/validation.md, "Why it is not the default"). ``"surface-and-close"``:
    those on the free surface within ``wall_distance_ratio`` l0, the rest only within
    ``distance_ratio`` l0, the reach at which two fluid particles collide (the package
    default: models/__init__.py, DEFAULTS). Either choice leaves the particles below the
    surface to the pressure, so with a projection whose pressure does not hold them off a wall
    (``Projection.holds_water_off_walls``: the Laplacian PPE, whose run blew up with
    "surface-and-close", docs/validation.md, "The Laplacian run's blow-up, traced") every
    fluid particle collides, as with ``"all"``.
    """

    name = "koshizuka"
    reference = "Koshizuka, Nobe & Oka 1998; Lee et al. 2011"
    params = {
        "distance_ratio": Param(0.5, "pairs closer than this times l0 collide", low=0.0,
                                low_open=True, high=1.0),
        "wall_distance_ratio": Param(0.8, "fluid-wall pairs closer than this times l0 collide",
                                     low=0.0, low_open=True, high=1.0),
        "restitution": Param(0.2, "coefficient of restitution", low=0.0, high=1.0),
        "wall_normal": Param("pair", "along what a fluid-wall pair collides: each pair's "
                             "direction, or once per particle along the normal of the wall "
                             "particles round it", kind=str, choices=("pair", "surface"),
                             absent="pair"),  # runs before the option collided by pairs
        "normal_ratio": Param(1.5, "with wall_normal = surface: the wall particles within this "
                              "times l0 give the normal", low=1.0, high=3.0, absent=1.5),
        "wall_colliders": Param("all", "which fluid particles collide with walls: all, "
                                "only those on the free surface at the step before, or "
                                "those and the rest within distance_ratio l0", kind=str,
                                choices=("all", "free-surface", "surface-and-close"),
                                absent="all"),  # runs before the option: all of them
    }

    def apply(self, inputs):
        fluid_distance = self.distance_ratio * inputs.spacing
        wall_distance = self.wall_distance_ratio * inputs.spacing
        # the shortest kept lists that hold every pair this close (the same pairs in the same
        # order: core/neighbors.py, Neighbors.within)
        fluid = inputs.kind == FLUID
        wall_reach = np.where(fluid, wall_distance, 0.0)
        # a projection whose pressure does not hold water off the walls (the alternating
        # Laplacian PPE) leaves that to the collision: every fluid particle collides then
        if self.wall_colliders != "all" and inputs.pressure_holds_walls:
            if inputs.surface is None:
                raise ValueError(f"wall_colliders = {self.wall_colliders!r} needs the "
                                 "free-surface mask of the step before (CollisionInputs.surface)")
            below = fluid & ~inputs.surface
            close = self.wall_colliders == "surface-and-close"
            wall_reach[below] = fluid_distance if close else 0.0
        pairs = self.wall_normal == "pair"
        # with the surface normal the walls collide below, so the pair loop reaches no wall pair
        # (a wall distance of zero); fluid pairs are the same either way
        neighbors = inputs.neighbors.within(max(fluid_distance, wall_distance) if pairs
                                            else fluid_distance, inputs.position)
        specialise(approach_update, speed=inelastic_speed)(
            inputs.position, inputs.velocity, fluid,
            wall_reach if pairs else np.zeros_like(wall_reach), neighbors.indptr,
            neighbors.indices, fluid_distance, self.restitution, inputs.dt)
        if pairs:
            return
        normal_radius = self.normal_ratio * inputs.spacing
        neighbors = inputs.neighbors.within(normal_radius, inputs.position)
        wall_surface_collision(inputs.position, inputs.velocity, fluid, wall_reach,
                               neighbors.indptr, neighbors.indices, normal_radius,
                               self.restitution, inputs.dt)
