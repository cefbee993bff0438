"""The tank's walls as mirror images of the fluid in the pressure operators (free slip)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ...core.errors import CaseError
from ...core.images import ImagePairs
from ...core.state import FLUID, WALL
from .wall_dummy import WallDummyBoundary


class MirrorBoundary(WallDummyBoundary):
    """The pressure sees the tank's flat walls through mirror images of the fluid, not
    through wall particles: a fluid particle k within reach of a wall has an image across it
    (and across both walls of a corner) with P_m = P_k + rho (g - a) . (r_m - r_k), the
    Neumann condition of the moving wall, and the velocity R (u_k - u_w) + u_w. The images
    move with the fluid, so a column sliding along the wall keeps its neighbourhood: with
    pressure-carrying wall particles the pair sums of eq. 4 leaned along the wall with the
    slide and held the water next to the wall to the rows' positions (docs/validation.md).

    The wall and dummy layers stay for everything else (number density, surface test,
    viscosity, collisions); they carry no pressure in the PPE. After each solve the wall
    layers show the images' pressure (a Shepard average of the images near them), which is
    what the pressure probes and the snapshots read at the wall.

    Needs the exact projection (whose rows take the image pairs) and a rectangular tank
    without baffle plates (the plates' tips are convex corners, which images cannot mirror)."""

    name = "mirror"
    reference = ("mirror (ghost) particles for a wall's Neumann condition: Takeda, Miyama & "
                 "Sekine 1994; in MPS: free-slip images after Harada et al. 2008's smooth wall")
    params = {}
    pressure_layers = 0  # as many displayed layers as the gradient's radius reaches
    needs_images = True

    def __init__(self, **values):
        super().__init__(**values)
        self._planes = None
        self._images = None  # (step key, ImagePairs)
        self._points = None  # the images: (source, position, head)

    def configure(self, geometry: dict, spacing: float) -> None:
        """Take the tank's walls: x = 0 and x = width, y = 0, y = height with a roof."""
        tank = geometry["tank"]
        if tank.get("baffles"):
            raise CaseError("components.boundary.type",
                            "'mirror' walls are the tank's flat walls only; a tank with baffle "
                            "plates needs particle walls ('wall-dummy')")
        # (axis, position, inward sign) in the tank frame
        planes = [(0, 0.0, 1.0), (0, float(tank["width"]), -1.0), (1, 0.0, 1.0)]
        if tank["roof"]:
            planes.append((1, float(tank["height"]), -1.0))
        self._planes = planes

    def carries_pressure(self, kind):
        return kind == FLUID

    # a wall particle with no fluid in reach is dry (it shows P = 0); none is a PPE row
    dry_test = "no-fluid"

    def waterline(self, inputs):
        return None

    def images(self, sim) -> ImagePairs:
        """This step's image pairs within the larger of the gradient's and the Laplacian's
        radii (built once per step at the positions the pressure stage sees)."""
        key = (sim.state.step, id(sim.neighbors))
        if self._images is not None and self._images[0] == key:
            return self._images[1]
        if self._planes is None:
            raise CaseError("components.boundary.type",
                            "'mirror' walls were not given the tank (configure() not called)")
        pairs = self._build(sim)
        self._images = (key, pairs)
        return pairs

    def _build(self, sim) -> ImagePairs:
        state, s = sim.state, sim.settings
        dim = state.dimensions
        reach = max(s.radii["gradient"], s.radii["laplacian"])
        t = state.time + s.dt
        shift, rotation = sim.motion.frame(t, dim)
        fluid = np.flatnonzero(sim.fluid)
        local = (state.position[fluid] - shift) @ rotation
        sources, points, reflections = [], [], []
        near = []
        for axis, where, inward in self._planes:
            distance = inward * (local[:, axis] - where)
            close = (distance > 0.0) & (distance < reach)
            near.append((axis, where, close))
            image = local[close].copy()
            image[:, axis] = 2.0 * where - image[:, axis]
            turn = np.eye(dim)
            turn[axis, axis] = -1.0
            sources.append(fluid[close])
            points.append(image)
            reflections.append(np.broadcast_to(turn, (image.shape[0], dim, dim)))
        for a, (axis_a, where_a, close_a) in enumerate(near):
            for axis_b, where_b, close_b in near[a + 1:]:
                if axis_a == axis_b:
                    continue
                both = close_a & close_b
                image = local[both].copy()
                image[:, axis_a] = 2.0 * where_a - image[:, axis_a]
                image[:, axis_b] = 2.0 * where_b - image[:, axis_b]
                sources.append(fluid[both])
                points.append(image)
                reflections.append(np.broadcast_to(-np.eye(dim), (image.shape[0], dim, dim)))
        source = np.concatenate(sources)
        image_local = np.concatenate(points)
        turn_local = np.concatenate(reflections)
        image_world = image_local @ rotation.T + shift
        if source.size == 0:
            empty = np.zeros((0, dim))
            self._points = (source, image_world, np.zeros(0))
            return ImagePairs(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), empty,
                              np.zeros(0), np.zeros((0, dim, dim)), empty, reach)
        # the fluid within reach of a wall is the only fluid within reach of an image
        candidates = np.flatnonzero(np.logical_or.reduce([close for _, _, close in near]))
        found = cKDTree(image_world).sparse_distance_matrix(
            cKDTree(state.position[fluid[candidates]]), reach, output_type="coo_matrix")
        # a distance of 0 is no pair (a particle on the wall is its own image)
        keep = found.data > 1e-9 * sim.settings.spacing
        owner = fluid[candidates[found.col[keep]]]
        image_of = found.row[keep]
        order = np.lexsort((image_of, owner))
        owner, image_of = owner[order], image_of[order]
        offset = image_world[image_of] - state.position[owner]
        # the wall between a source and its image: where its velocity and acceleration are
        middle = 0.5 * (local[np.searchsorted(fluid, source)] + image_local)
        wall_velocity, wall_acceleration = self._wall_motion(sim, t, middle)
        across = image_world - state.position[source]
        head = s.density * np.einsum("ed,ed->e", s.gravity - wall_acceleration, across)
        world_turn = np.einsum("ab,ebc,dc->ead", rotation, turn_local, rotation)
        self._points = (source, image_world, head)
        return ImagePairs(owner, source[image_of], offset, head[image_of],
                          world_turn[image_of], wall_velocity[image_of], reach)

    def _wall_motion(self, sim, t: float, points: np.ndarray):
        """The tank's velocity and acceleration (world frame) at tank-frame ``points``: the
        rigid field read off the motion at three points, the acceleration by a central
        difference over 1e-4 s."""
        dim = points.shape[1]
        corners = np.vstack([np.zeros(dim), np.eye(dim)])

        def field(time):
            _, velocity = sim.motion.rigid_transform(time, corners)
            return velocity[0] + points @ (velocity[1:] - velocity[0])

        delta = 1e-4
        before = max(t - delta, 0.0)
        return field(t), (field(t + delta) - field(before)) / (t + delta - before)

    def pressure_points(self, sim):
        """The images and their pressures, P_k + h (at the positions of this step's PPE)."""
        self.images(sim)
        source, position, head = self._points
        return position, sim.state.pressure[source] + head

    def show_pressure(self, sim) -> None:
        """The wall particles' pressure for the snapshots: the linear-weight average (radius
        2.1 l0, as the pressure probe's) of the fluid and the images near each, which is
        exact for a pressure linear across the wall (hydrostatic) to the depth the images
        reach; 0 where neither is near."""
        state = sim.state
        walls = np.flatnonzero(state.kind == WALL)
        if walls.size == 0:
            return
        images, pressure = self.pressure_points(sim)
        fluid = np.flatnonzero(sim.fluid)
        position = np.concatenate([state.position[fluid], images])
        pressure = np.concatenate([state.pressure[fluid], pressure])
        radius = 2.1 * sim.settings.spacing
        found = cKDTree(position).sparse_distance_matrix(cKDTree(state.position[walls]), radius,
                                                         output_type="coo_matrix")
        weight = 1.0 - found.data / radius
        total = np.bincount(found.col, weights=weight, minlength=walls.size)
        value = np.bincount(found.col, weights=weight * pressure[found.row],
                            minlength=walls.size)
        state.pressure[walls] = np.where(total > 0.0, value / np.where(total > 0, total, 1),
                                         0.0)
