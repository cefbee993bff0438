"""Particle layouts on the regular lattice of spacing l0: tanks (wall + dummy layers) and blocks.

Lattice points sit at cell centres, ((i + 1/2) l0, (j + 1/2) l0), in a frame whose origin is the
inner bottom-left corner of the tank, so fluid never overlaps a wall and the wall surface is
half a spacing outside the outermost fluid particles.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import CaseError
from ..core.state import DUMMY, FLUID, WALL


#: more cells than this along one side is a unit slip (mm given as m), not a case to lay out
MAX_CELLS_PER_SIDE = 1_000_000


def cell_count(length: float, spacing: float, path: str) -> int:
    """The number of lattice cells in ``length``; refuses lengths that are no multiple of l0."""
    ratio = length / spacing
    if not np.isfinite(ratio) or abs(ratio) > MAX_CELLS_PER_SIDE:
        raise CaseError(path, f"{length!r} m is {ratio:.3g} spacings l0 = {spacing!r} m; more "
                              f"than {MAX_CELLS_PER_SIDE:,} along one side is refused")
    count = int(round(ratio))
    if count < 1 or abs(count * spacing - length) > 1e-6 * spacing:
        raise CaseError(path, f"{length!r} m is not a whole number of spacings l0 = {spacing!r} m "
                              f"(nearest: {max(count, 1) * spacing:.6g} m)")
    return count


def tank(width: float, height: float, spacing: float, wall_layers: int, dummy_layers: int,
         roof: bool = False, path: str = "geometry.tank",
         reach: float = np.inf, blocked: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Positions and kinds of the wall and dummy particles of a rectangular 2-D tank.

    The inner region is [0, width] x [0, height]; without a roof the side walls stop at ``height``.
    Beyond the first, a wall layer's particle is a wall particle only where the nearest fluid
    lattice site lies within ``reach`` spacings (the gradient's radius): the corners of the
    inner layers lie farther out (2 sqrt(2) l0 for the second) and, as pressure unknowns
    coupled to no fluid, turned wet and dry as the corner fluid moved by a hair, which shifted
    the whole pressure field by 165 Pa a step (docs/theory.md). ``blocked``: positions of
    solid particles inside the tank (baffle plates), whose cells no fluid can take: behind a
    plate's root the second layer is 2 sqrt(2) l0 from the nearest cell fluid can reach, and as
    a wall particle it turned wet and dry every step and moved P1 by 365 Pa.
    """
    nx = cell_count(width, spacing, f"{path}.width")
    ny = cell_count(height, spacing, f"{path}.height")
    layers = wall_layers + dummy_layers
    i = np.arange(-layers, nx + layers)
    j = np.arange(-layers, ny + (layers if roof else 0))
    ii, jj = np.meshgrid(i, j, indexing="ij")
    depth = np.maximum.reduce([-ii, ii - nx + 1, -jj] + ([jj - ny + 1] if roof else []))
    outside = depth >= 1
    ii, jj, depth = ii[outside], jj[outside], depth[outside]
    position = np.column_stack([(ii + 0.5) * spacing, (jj + 0.5) * spacing])
    nearest = np.hypot(ii - np.clip(ii, 0, nx - 1), jj - np.clip(jj, 0, ny - 1))
    if blocked is not None and len(blocked) and np.isfinite(reach):
        from scipy.spatial import cKDTree

        cells = np.floor(np.asarray(blocked) / spacing).astype(np.int64)
        free = np.ones((nx, ny), dtype=np.bool_)
        inside = (cells[:, 0] >= 0) & (cells[:, 0] < nx) & (cells[:, 1] >= 0) & (cells[:, 1] < ny)
        free[cells[inside, 0], cells[inside, 1]] = False
        sites = np.argwhere(free).astype(np.float64)
        if sites.size:
            nearest, _ = cKDTree(sites).query(np.column_stack([ii, jj]).astype(np.float64))
    wall = (depth <= wall_layers) & ((depth == 1) | (nearest < reach))
    kind = np.where(wall, WALL, DUMMY).astype(np.int8)
    return position, kind


def fluid_block(origin, size, spacing: float, path: str) -> np.ndarray:
    """Fluid particles filling the rectangle [origin, origin + size] (origin on the lattice)."""
    counts = [cell_count(length, spacing, f"{path}.size[{d}]") for d, length in enumerate(size)]
    for d, corner in enumerate(origin):
        steps = round(corner / spacing)
        if abs(steps * spacing - corner) > 1e-6 * spacing:
            raise CaseError(f"{path}.origin[{d}]",
                            f"{corner!r} m is not on the lattice of spacing {spacing!r} m")
    axes = [origin[d] + (np.arange(counts[d]) + 0.5) * spacing for d in range(len(size))]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([g.ravel() for g in grid])


def assemble(parts: list[tuple]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Positions, kinds, faces and face offsets of the parts together; a part of
    (positions, kinds) belongs to no face."""
    def faces(part):
        count = len(part[0])
        return part[2:] if len(part) == 4 else (np.zeros(count, np.int8), np.zeros(count))

    positions = np.concatenate([part[0] for part in parts])
    kinds = np.concatenate([part[1] for part in parts]).astype(np.int8)
    face = np.concatenate([faces(part)[0] for part in parts]).astype(np.int8)
    offset = np.concatenate([faces(part)[1] for part in parts]).astype(np.float64)
    return positions, kinds, face, offset


def fluid_kinds(count: int) -> np.ndarray:
    return np.full(count, FLUID, dtype=np.int8)


def baffle_rows(centre_height: float, layers: int, spacing: float) -> int:
    """The first lattice row of a plate of ``layers`` rows whose mid-plane is nearest the height.

    Rows sit at (j + 1/2) l0, so a plate of rows j0 .. j0 + layers - 1 has its mid-plane at
    (j0 + layers/2) l0; the nearest placement is within l0/2 of the requested height.
    """
    return int(np.floor(centre_height / spacing - 0.5 * layers + 0.5))


def baffles(width: float, spacing: float, centre_height: float, reach: float, layers: int,
            wall_layers: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Two symmetric horizontal plates, one on each side wall: positions, kinds, faces and
    face offsets of their wall and dummy particles.

    Each plate spans x in [0, reach] (left) and [width - reach, width] (right) and ``layers``
    lattice rows around ``centre_height``. The rows and the tip column within ``wall_layers`` of
    a face the fluid touches are wall particles (they carry pressure), the core is dummy.

    Away from the tip a particle belongs to the face it lies within ``wall_layers`` of: face
    +1 (top) or -1 (bottom) (+2 / -2 for a twin, below), and ``offset`` is its height above
    the plate's mid-plane. The
    simulation hides a faced particle from the fluid on the plate's other side and from the
    other face's particles (core/faces.py), so a plate passes no pressure through it. A row
    within ``wall_layers`` of both faces (the core of a three-row plate when the gradient
    needs two carrying layers) is laid out twice, once per face at the same place, so the
    fluid on each side sees a full neighbourhood of its own face's pressures. The tip columns
    belong to no face: the pressure is one around the tip.
    """
    nx = cell_count(width, spacing, "geometry.tank.width")
    columns = int(round(reach / spacing))
    first = baffle_rows(centre_height, layers, spacing)
    i = np.arange(columns)
    j = np.arange(layers)
    ii, jj = np.meshgrid(i, j, indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    # depth below the nearest exposed face: bottom, top, tip (the root joins the tank wall)
    depth = np.minimum.reduce([jj + 1, layers - jj, columns - ii])
    kind = np.where(depth <= wall_layers, WALL, DUMMY).astype(np.int8)
    tip = columns - ii <= wall_layers
    top = ~tip & (layers - jj <= wall_layers)
    bottom = ~tip & (jj + 1 <= wall_layers)
    twice = top & bottom  # laid out once more, for the bottom face
    face = np.where(twice, 2, np.where(top, 1, np.where(bottom, -1, 0))).astype(np.int8)
    ii = np.concatenate([ii, ii[twice]])
    jj = np.concatenate([jj, jj[twice]])
    kind = np.concatenate([kind, kind[twice]])
    face = np.concatenate([face, np.full(int(twice.sum()), -2, dtype=np.int8)])
    offset = (jj + 0.5 - 0.5 * layers) * spacing
    rows = (first + jj + 0.5) * spacing
    left = np.column_stack([(ii + 0.5) * spacing, rows])
    right = np.column_stack([(nx - 0.5 - ii) * spacing, rows])
    return (np.concatenate([left, right]), np.concatenate([kind, kind]),
            np.concatenate([face, face]), np.concatenate([offset, offset]))


def without_overlap(fluid: np.ndarray, solid: np.ndarray, spacing: float) -> np.ndarray:
    """The fluid points that do not share a lattice cell with any solid particle."""
    def keys(points):
        cells = np.floor(points / spacing).astype(np.int64) + (1 << 20)
        return cells[:, 0] + (cells[:, 1] << 21)

    return fluid[~np.isin(keys(fluid), keys(solid))]
