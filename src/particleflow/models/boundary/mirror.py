"""The tank's walls as mirror images in the pressure operators (free slip); baffle plates
stay walls of pressure-carrying particles."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ...core.errors import CaseError
from ...core.params import Param
from ...core.images import ImagePairs, image_pairs_search, reflected_images
from ...core.state import FLUID, WALL
from .wall_dummy import WallDummyBoundary


class MirrorBoundary(WallDummyBoundary):
    """The pressure sees the tank's flat walls through mirror images, not through wall
    particles: a pressure carrier k within reach of a wall has an image across it (and across
    both walls of a corner) with P_m = P_k + rho (g - a) . (r_m - r_k), the Neumann condition
    of the moving wall, and the velocity R (u_k - u_w) + u_w. The images move with the fluid,
    so a column sliding along the wall keeps its neighbourhood: with pressure-carrying wall
    particles the pair sums of eq. 4 leaned along the wall with the slide and held the water
    next to the wall to the rows' positions (docs/validation.md).

    The tank's wall and dummy layers stay for everything else (number density, surface test,
    viscosity, collisions); they carry no pressure in the PPE, and before each snapshot show
    the average of the fluid's and the images' pressure near them. The probes
    read the images themselves. Baffle plates keep their particles as wall-dummy has them
    (pressure unknowns, dry without fluid in reach, the waterline's extrapolated pressure),
    and where a plate meets a side wall its particles have images too (the plate continued
    through the wall: the joint is a concave corner), seen through the plates' faces as the
    particles are (core/faces.py). With ``plate_core = "extrapolated"`` (the package default,
    DEFAULTS in models/__init__.py) a plate's core, the carrying particles no fluid stands
    beside, takes its faces' pressure plus the head between instead of being unknowns, whose
    level the increment blend lets drift (docs/theory.md, "A plate's core and the increment
    blend").

    Needs the exact projection (whose rows take the image pairs)."""

    name = "mirror"
    reference = ("mirror (ghost) particles for a wall's Neumann condition: Takeda, Miyama & "
                 "Sekine 1994; in MPS: free-slip images after Harada et al. 2008's smooth wall")
    # the plates' particles at the waterline (n below dry_ratio n0 with fluid in reach); the
    # plates' carrying layers (and the tank's layers that show the images' pressure)
    params = {"dry_ratio": WallDummyBoundary.params["dry_ratio"],
              # the plates' waterline soft (measured best for them: docs/validation.md,
              # "Where the baffled tanks' noise is made"); the tank's walls have none here
              "waterline_test": replace(WallDummyBoundary.params["waterline_test"],
                                        default="soft"),
              "waterline_weight": WallDummyBoundary.params["waterline_weight"],
              "pressure_layers": WallDummyBoundary.params["pressure_layers"],
              "plate_core": Param("unknown", "the pressure of a plate's core (carrying "
                                             "particles with no fluid lattice site beside "
                                             "them): 'unknown' (PPE unknowns) or 'extrapolated' "
                                             "(their face neighbours' plus the head between)",
                                  kind=str, choices=("unknown", "extrapolated"))}
    dry_test = "waterline"  # for the plates' particles, as wall-dummy's
    needs_images = True

    def __init__(self, **values):
        super().__init__(**values)
        self._planes = None  # the walls' (axes, positions, inward signs, tops) as arrays
        self._extent = None  # the tank's inner (width, height)
        self._plates = None  # the baffle plates' particles, by index
        self._images = None  # (step key, ImagePairs)
        self._points = None  # the images: (source, position, head)
        self._spacing = None
        self._core = None  # (core particles, their sources, each source's share), by index

    def configure(self, geometry: dict, spacing: float) -> None:
        """Take the tank's walls: x = 0 and x = width, y = 0, y = height with a roof."""
        tank = geometry["tank"]
        # (axis, position, inward sign) in the tank frame
        planes = [(0, 0.0, 1.0), (0, float(tank["width"]), -1.0), (1, 0.0, 1.0)]
        if tank["roof"]:
            planes.append((1, float(tank["height"]), -1.0))
        axes, wheres, inwards = zip(*planes)
        # an open tank's side walls end at its height: water above them is not held in
        top = np.inf if tank["roof"] else float(tank["height"])
        tops = [top if axis == 0 else np.inf for axis in axes]
        self._planes = (np.array(axes, dtype=np.int64), np.array(wheres), np.array(inwards),
                        np.array(tops))
        self._extent = (float(tank["width"]), float(tank["height"]))
        self._spacing = float(spacing)

    def carries_pressure(self, kind):
        return kind == FLUID

    def carriers(self, state):
        """The fluid and the baffle plates' wall particles (the solids laid out inside the
        tank); the tank's own walls carry none."""
        if self._extent is None:
            return self.carries_pressure(state.kind)
        width, height = self._extent
        reference = state.reference_position
        inside = ((reference[:, 0] > 0.0) & (reference[:, 0] < width)
                  & (reference[:, 1] > 0.0) & (reference[:, 1] < height))
        self._plates = (state.kind == WALL) & inside
        self._images = self._points = None  # indexed by particle: stale once particles go
        self._core = plate_core(reference, state.face, self._plates, self._spacing, width)
        return (state.kind == FLUID) | self._plates

    def pressure_extrapolation(self, sim, dirichlet):
        """With ``plate_core = "extrapolated"``: (T, h) over the pressure rows, T the identity
        but on the plates' core rows, which take the mean of their sources' pressures plus the
        head rho (g - a) . (r_core - r_source); a Dirichlet source (dry, P = 0) adds its head
        only. None otherwise, or without a core."""
        if self.plate_core != "extrapolated" or self._core is None or not self._core[0].size:
            return None
        state, s = sim.state, sim.settings
        core, source, share = self._core
        rows, row_of = sim.pressure_particles, sim.pressure_row
        acceleration = sim.motion.acceleration(state.time + s.dt,
                                               state.reference_position[core])
        across = state.position[core] - state.position[source]
        head = share * s.density * np.einsum("ed,ed->e", s.gravity - acceleration, across)
        h = np.bincount(row_of[core], weights=head, minlength=rows.size)
        extrapolated = np.zeros(rows.size, dtype=np.bool_)
        extrapolated[row_of[core]] = True
        own = np.flatnonzero(~extrapolated)
        live = ~dirichlet[source]
        T = sp.csr_matrix(
            (np.concatenate([np.ones(own.size), share[live]]),
             (np.concatenate([own, row_of[core[live]]]),
              np.concatenate([own, row_of[source[live]]]))), shape=(rows.size, rows.size))
        return T, h

    def dry(self, inputs):
        dry = super().dry(inputs)
        return dry if self._plates is None else dry & self._plates

    def waterline_share(self, inputs):
        if self._plates is not None and not self._plates.any():
            return None  # no plates: no waterline, and no pass over the pairs for it
        found = super().waterline_share(inputs)
        if found is None or self._plates is None:
            return found
        return np.where(self._plates, found, 0.0)

    def waterline(self, inputs):
        found = super().waterline(inputs)
        if found is None or self._plates is None:
            return None
        return found & self._plates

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
        carriers = np.flatnonzero(sim.carries)
        local = (state.position[carriers] - shift) @ rotation
        axes, wheres, inwards, tops = self._planes
        source_slot, image_local, group_of, image_of_slot, near = reflected_images(
            np.ascontiguousarray(local), axes, wheres, inwards, reach, tops)
        source = carriers[source_slot]
        # each group's reflection in the world frame: one wall's, or a corner's (-I)
        turns = []
        for axis in axes:
            turn = np.eye(dim)
            turn[axis, axis] = -1.0
            turns.append(rotation @ turn @ rotation.T)
        corners = image_of_slot.shape[0] - axes.size
        group_turn = np.array(turns + [-np.eye(dim)] * corners)
        image_world = image_local @ rotation.T + shift
        # the wall between a source and its image: where its velocity and acceleration are
        middle = 0.5 * (local[source_slot] + image_local)
        _, wall_velocity = sim.motion.rigid_transform(t, middle)
        wall_acceleration = sim.motion.acceleration(t, middle)
        across = image_world - state.position[source]
        head = s.density * np.einsum("ed,ed->e", s.gravity - wall_acceleration, across)
        self._points = (source, image_world, head)
        if source.size == 0:
            empty = np.zeros((0, dim))
            return ImagePairs(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), empty,
                              np.zeros(0), np.zeros((0, dim, dim)), empty)
        # a carrier within reach of an image is within reach of the wall: the sources' set
        candidates = np.flatnonzero(near)
        slot_of = np.full(state.count, -1, dtype=np.int64)
        slot_of[carriers] = np.arange(carriers.size)
        neighbors = sim.neighbors
        if neighbors is None:  # a probe read before the first step's search (a fresh start)
            from ...core.neighbors import find_neighbors

            neighbors = find_neighbors(state.position, s.search_radius)
        # a distance of 0 is no pair (a particle on the wall is its own image)
        owner, image_of = image_pairs_search(
            state.position, image_world, image_of_slot, carriers, slot_of, candidates,
            neighbors.indptr, neighbors.indices, reach, 1e-9 * s.spacing)
        keep = self._seen(sim, owner, source[image_of], image_world[image_of])
        owner, image_of = owner[keep], image_of[keep]
        offset = image_world[image_of] - state.position[owner]
        return ImagePairs(owner, source[image_of], offset, head[image_of],
                          group_turn[group_of[image_of]], wall_velocity[image_of])

    @staticmethod
    def _seen(sim, owner, source, image):
        """Whether each (owner, image) pair is seen through the plates' faces, by the rule of
        core/faces.py with the image in its source's place (it keeps the source's face and
        its height above the plate's mid-plane: the walls it is mirrored in are vertical
        where the plates are)."""
        state = sim.state
        face = state.face
        if not face.any():
            return np.ones(owner.size, dtype=np.bool_)
        owner_face, image_face = face[owner], face[source]
        seen = np.ones(owner.size, dtype=np.bool_)
        both = (owner_face != 0) & (image_face != 0)
        seen[both] = (owner_face[both] > 0) == (image_face[both] > 0)
        normal = sim.plate_normal(state.time + sim.settings.dt)
        # one faced, the other fluid: on the faced one's side of the mid-plane
        image_faced = (image_face != 0) & (owner_face == 0) & (state.kind[owner] == FLUID)
        height = state.face_offset[source] + (state.position[owner] - image) @ normal
        seen[image_faced] = (height[image_faced] >= 0.0) == (image_face[image_faced] > 0)
        owner_faced = (owner_face != 0) & (image_face == 0) & (state.kind[source] == FLUID)
        height = state.face_offset[owner] + (image - state.position[owner]) @ normal
        seen[owner_faced] = (height[owner_faced] >= 0.0) == (owner_face[owner_faced] > 0)
        return seen

    def pressure_points(self, sim):
        """The images as ``(positions, pressures, faces, face offsets)``: P_k + h at the
        positions of the last PPE (the probes read after the step: its images, not new ones
        for the corrected positions, a displacement of dt times the correction's velocity),
        with their sources' faces."""
        if self._points is None:
            self.images(sim)
        source, position, head = self._points
        state = sim.state
        return (position, state.pressure[source] + head, state.face[source],
                state.face_offset[source])

    def show_pressure(self, sim) -> None:
        """The tank's wall particles' pressure for the snapshots (the run writes it before each
        snapshot; nothing in the step reads it): the linear-weight average
        (radius 2.1 l0, as the pressure probe's) of the carriers and the images near each,
        exact for a pressure linear across the wall (hydrostatic) to the depth the images
        reach; 0 where neither is near."""
        state = sim.state
        walls = np.flatnonzero((state.kind == WALL) & ~sim.carries)
        if walls.size == 0:
            return
        images, pressure, _, _ = self.pressure_points(sim)
        if sim.settings.clamp_negative_pressure:  # an image of a surface particle may read < 0
            pressure = np.maximum(pressure, 0.0)
        carriers = np.flatnonzero(sim.carries)
        position = np.concatenate([state.position[carriers], images])
        pressure = np.concatenate([state.pressure[carriers], pressure])
        radius = 2.1 * sim.settings.spacing
        found = cKDTree(position).sparse_distance_matrix(cKDTree(state.position[walls]), radius,
                                                         output_type="coo_matrix")
        weight = 1.0 - found.data / radius
        total = np.bincount(found.col, weights=weight, minlength=walls.size)
        value = np.bincount(found.col, weights=weight * pressure[found.row],
                            minlength=walls.size)
        state.pressure[walls] = np.where(total > 0.0, value / np.where(total > 0, total, 1),
                                         0.0)


def plate_core(reference, face, plates, spacing, width):
    """The plates' core: carrying plate particles whose lattice sites at one spacing are
    all plate or beyond the side walls (no fluid can stand beside them), each with its sources,
    the non-core plate particles at those sites on its own face (face +-2, a middle row laid
    out for one face, takes the +-1 row of that face; a tip particle, face 0, the face-0
    ones), every source a share of 1 / their count. Returns (core, source, share), one entry
    per (core, source) pair, indices by particle; empty without plates."""
    empty = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0))
    members = np.flatnonzero(plates)
    if members.size == 0 or spacing is None:
        return empty
    at = reference[members]
    tree = cKDTree(at)
    steps = spacing * np.vstack([np.eye(at.shape[1]), -np.eye(at.shape[1])])
    tolerance = 0.1 * spacing
    beside = [tree.query_ball_point(at + step, tolerance) for step in steps]
    outside = [(at[:, 0] + step[0] <= 0.0) | (at[:, 0] + step[0] >= width) for step in steps]
    is_core = np.ones(members.size, dtype=np.bool_)
    for found, out in zip(beside, outside):
        is_core &= np.array([len(f) > 0 for f in found]) | out
    own_face = {2: 1, -2: -1, 0: 0}
    pairs = []
    for a in np.flatnonzero(is_core):
        wanted = own_face.get(int(face[members[a]]))
        sources = sorted({members[b] for found in beside for b in found[a]
                          if not is_core[b] and int(face[members[b]]) == wanted})
        pairs += [(members[a], b, 1.0 / len(sources)) for b in sources]
    if not pairs:
        return empty
    core, source, share = zip(*pairs)
    return (np.array(core, dtype=np.int64), np.array(source, dtype=np.int64),
            np.array(share))
