"""The collision of a fluid particle with a wall of particles: with ``wall_normal = "pair"``
each wall particle within reach takes out the approach along its own direction, so moving
along a wall past a wall particle is a collision; with ``"surface"`` the particle collides
once, along the wall's normal, against the wall's velocity, with the given restitution. With
``wall_colliders = "free-surface"`` only particles on the free surface at the step before
collide with walls; with ``"surface-and-close"`` the rest do too, within the fluid pairs'
reach. Where the projection's pressure does not hold water off the walls, every fluid particle
collides."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.core.interfaces import CollisionInputs
from particleflow.core.state import FLUID, WALL
from particleflow.testing import REGISTRY, find_neighbors

L0 = 0.01


def _wall_and_one(offset, velocity, wall_velocity=(0.0, 0.0)):
    """Three rows of wall particles below z = 0 (spacing l0, rows at z = 0, -l0, -2 l0) and one
    fluid particle at ``offset`` (in l0) above the middle of the top row."""
    xs = np.arange(-6, 7) * L0
    wall = np.array([(x, -row * L0) for row in range(3) for x in xs])
    points = np.vstack([wall, np.asarray(offset) * L0])
    speeds = np.vstack([np.tile(wall_velocity, (len(wall), 1)), velocity]).astype(float)
    kind = np.array([WALL] * len(wall) + [FLUID], dtype=np.int8)
    return points, speeds, kind


def _collide(wall_normal, points, speeds, kind, restitution=0.2, colliders="all",
             surface=None, pressure_holds_walls=True):
    model = REGISTRY.create("collision", {"type": "koshizuka", "wall_normal": wall_normal,
                                          "restitution": restitution,
                                          "wall_colliders": colliders})
    model.apply(CollisionInputs(points, speeds, kind, find_neighbors(points, 2.1 * L0), 1e-4,
                                L0, surface, pressure_holds_walls))
    return speeds[-1]


def test_moving_along_the_wall_past_a_wall_particle_is_a_collision_only_for_the_pair_normal():
    # 0.77 l0 above the wall row, 0.2 l0 short of a wall particle, rising along it at 0.8 m/s
    # (the 8 mm case's P3 strike: docs/validation.md)
    case = ([0.2, 0.77], [-0.8, 0.0])
    pair = _collide("pair", *_wall_and_one(*case))
    assert pair[1] > 0.1  # kicked off the wall by the oblique pair
    surface = _collide("surface", *_wall_and_one(*case))
    assert np.allclose(surface, [-0.8, 0.0], atol=0.05)  # the wall's normal is z: no approach
    assert abs(surface[1]) < 0.1 * abs(pair[1])


@pytest.mark.parametrize("restitution", [0.0, 0.2, 1.0])
def test_a_particle_moving_into_the_wall_leaves_with_its_normal_speed_times_e(restitution):
    # centred over a wall particle: approaching at 0.5 m/s relative to a wall moving at 0.1
    points, speeds, kind = _wall_and_one([0.0, 0.7], [0.3, -0.4], wall_velocity=(0.0, 0.1))
    after = _collide("surface", points, speeds, kind, restitution)
    assert after[0] == pytest.approx(0.3)  # the tangential part is kept
    assert after[1] - 0.1 == pytest.approx(restitution * 0.5, abs=1e-12)


def test_a_particle_leaving_the_wall_or_beyond_reach_is_left_alone():
    for offset, velocity in (([0.1, 0.7], [0.2, 0.3]), ([0.1, 0.9], [0.2, -0.3])):
        points, speeds, kind = _wall_and_one(offset, velocity)
        assert np.array_equal(_collide("surface", points, speeds, kind), velocity)


@pytest.mark.parametrize("wall_normal", ["pair", "surface"])
def test_with_free_surface_colliders_only_surface_particles_collide_with_a_wall(wall_normal):
    points, speeds, kind = _wall_and_one([0.0, 0.7], [0.0, -0.4])
    below = np.zeros(len(kind), dtype=bool)
    untouched = _collide(wall_normal, points, speeds.copy(), kind, colliders="free-surface",
                         surface=below)
    assert np.array_equal(untouched, [0.0, -0.4])  # left to the pressure: no kick
    on_surface = below.copy()
    on_surface[-1] = True
    kicked = _collide(wall_normal, points, speeds.copy(), kind, colliders="free-surface",
                      surface=on_surface)
    assert np.allclose(kicked, _collide(wall_normal, points, speeds.copy(), kind))
    assert kicked[1] == pytest.approx(0.2 * 0.4)  # e times the normal approach, as with "all"


def test_fluid_pairs_collide_whatever_the_wall_colliders():
    points = np.array([[0.0, 0.0], [0.3 * L0, 0.0]])
    speeds = np.array([[1.0, 0.0], [-1.0, 0.0]])
    kind = np.full(2, FLUID, dtype=np.int8)
    model = REGISTRY.create("collision", {"type": "koshizuka", "wall_colliders": "free-surface"})
    model.apply(CollisionInputs(points, speeds, kind, find_neighbors(points, 2.1 * L0), 1e-4, L0,
                                np.zeros(2, dtype=bool)))
    assert speeds[0, 0] - speeds[1, 0] < 2.0  # the pair's approach was taken out


def test_free_surface_colliders_refuse_to_guess_a_missing_surface_mask():
    points, speeds, kind = _wall_and_one([0.0, 0.7], [0.0, -0.4])
    with pytest.raises(ValueError, match="free-surface mask"):
        _collide("surface", points, speeds, kind, colliders="free-surface")


@pytest.mark.parametrize("wall_normal", ["pair", "surface"])
def test_surface_and_close_colliders_reach_below_the_surface_only_as_far_as_fluid_pairs(
        wall_normal):
    below = np.zeros(40, dtype=bool)  # 39 wall particles and the fluid one, none on the surface
    for height, kicked in ((0.7, False), (0.45, True)):
        points, speeds, kind = _wall_and_one([0.0, height], [0.0, -0.4])
        after = _collide(wall_normal, points, speeds.copy(), kind,
                         colliders="surface-and-close", surface=below)
        assert (after[1] > 0.0) == kicked, height  # within 0.5 l0 it leaves the wall
    on_surface = below.copy()
    on_surface[-1] = True
    points, speeds, kind = _wall_and_one([0.0, 0.7], [0.0, -0.4])
    after = _collide(wall_normal, points, speeds.copy(), kind, colliders="surface-and-close",
                     surface=on_surface)
    assert after[1] == pytest.approx(0.2 * 0.4)  # a surface particle: the whole 0.8 l0


@pytest.mark.parametrize("colliders", ["free-surface", "surface-and-close"])
def test_below_the_surface_every_particle_collides_where_the_pressure_does_not_hold_it(
        colliders):
    # the Laplacian PPE's pressure alternates: its run blew up when particles below the
    # surface were left to it (docs/validation.md, "The Laplacian run's blow-up, traced")
    assert not REGISTRY.create("projection", {"type": "laplacian"}).holds_water_off_walls
    assert REGISTRY.create("projection", {"type": "exact"}).holds_water_off_walls
    below = np.zeros(40, dtype=bool)
    points, speeds, kind = _wall_and_one([0.0, 0.7], [0.0, -0.4])
    left = _collide("pair", points, speeds.copy(), kind, colliders=colliders, surface=below)
    assert np.array_equal(left, [0.0, -0.4])
    held = _collide("pair", points, speeds.copy(), kind, colliders=colliders, surface=below,
                    pressure_holds_walls=False)
    assert np.array_equal(held, _collide("pair", points, speeds.copy(), kind))
    assert held[1] == pytest.approx(0.2 * 0.4)
